"""Gait figures are written beside the JSON and are real PNG images; another kind of JSON is one clear error."""

from __future__ import annotations

import pytest

from planlearn.errors import InputError
from planlearn.viz.gait_plots import write_experiment_plots


def test_experiment_plots_are_pngs(tmp_path) -> None:
    attempts = [
        {"seed": 0, "success": True, "trials": 3, "distances_m": [0.0, 0.2, 0.51]},
        {"seed": 1, "success": False, "trials": 2, "distances_m": [0.05, 0.01]},
    ]
    figures = write_experiment_plots(tmp_path / "out.json", {"attempts": attempts, "config": {"target_m": 0.5}})
    assert [f.name for f in figures] == ["out.curves.png", "out.trials.png"]
    for f in figures:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000


@pytest.mark.parametrize(
    ("result", "match"),
    [
        ({"format": "planlearn.terrain.evaluation/2", "fields": []}, r"out\.json: not a gait experiment JSON"),
        ({"attempts": []}, r'out\.json: not a gait experiment JSON \(expected "config" and "attempts"'),
        ([1, 2], r"out\.json: not a gait experiment JSON"),
        ({"config": {}, "attempts": [{"seed": 0, "success": True, "trials": 2}]},
         r'out\.json: attempts\[0\]: missing "distances_m"'),
        ({"config": {}, "attempts": [{"seed": 0, "success": "yes", "trials": 2, "distances_m": []}]},
         r"out\.json: attempts\[0\]\.success: expected true or false, got \"yes\""),
        ({"config": {"target_m": "far"}, "attempts": []}, r"out\.json: config\.target_m: expected a number"),
    ],
)  # fmt: skip
def test_the_wrong_kind_of_json_is_refused(tmp_path, result: object, match: str) -> None:
    with pytest.raises(InputError, match=match):
        write_experiment_plots(tmp_path / "out.json", result)  # type: ignore[arg-type]
    assert not list(tmp_path.iterdir())
