"""An evaluation file is believed only as planlearn writes it: numbers in range, consistent, each field once."""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import pytest

from planlearn.formats import FormatError
from planlearn.terrain.control.evaluation import Evaluation


def _first_run(record: dict[str, Any]) -> dict[str, Any]:
    return next(iter(record["fields"][0]["controllers"].values()))


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda r: _first_run(r).update(actions=10**12), "actions: expected at most 100000"),
        (lambda r: _first_run(r).update(distance_m=1e308), "distance_m: expected -1000 to 1000 m"),
        (lambda r: _first_run(r).update(wall_s=-1.0), "wall_s: expected 0 to 1e7 s"),
        (lambda r: _first_run(r).update(actions=5, action_sequence=["forward"] * 3), "but action_sequence has 3"),
        (lambda r: r["fields"].append(copy.deepcopy(r["fields"][0])), "is there twice"),
    ],
)  # fmt: skip
def test_a_hand_edited_evaluation_is_refused_naming_what(
    evaluation_json: Callable[[str], dict[str, Any]], edit: Callable[[dict[str, Any]], None], expected: str
) -> None:
    record = evaluation_json("f.csv")
    Evaluation.from_json(copy.deepcopy(record))  # as written: read back
    edit(record)
    with pytest.raises(FormatError, match=expected):
        Evaluation.from_json(record)
