"""Evaluation in a world with a reality gap: seeded, recorded in the JSON, named under the table; old records read
as nominal."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from planlearn.terrain.control.evaluate import _result, evaluate, format_table, world_of
from planlearn.terrain.control.policies import ActionSequence, drive_run
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.sources import FieldSource, sources_from_files
from planlearn.terrain.world.stepfield import StepField
from planlearn.viz.terrain_plots import check_evaluation

GAP = WorldPhysics(friction_scale=0.8, mass_scale=1.15, actuation_noise=0.05, seed=3)
CONTROLLERS = ("always-forward",)  # no search, no sensing: the test stays quick


@pytest.fixture(scope="module")
def sources(tmp_path_factory: pytest.TempPathFactory, toy_fields) -> list[FieldSource]:
    return sources_from_files(toy_fields(tmp_path_factory.mktemp("fields"), 2))


def _runs(result: dict[str, Any]) -> list[dict[str, Any]]:
    """Every run of the record without its wall time (the one thing a rerun may change)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for f in result["fields"] for r in f["controllers"].values()]


def test_a_gap_is_seeded_recorded_and_changes_the_runs(sources: list[FieldSource]) -> None:
    gap = evaluate(sources, None, CONTROLLERS, workers=1, world=GAP)
    again = evaluate(sources, None, CONTROLLERS, workers=1, world=GAP)
    nominal = evaluate(sources, None, CONTROLLERS, workers=1)
    assert _runs(gap) == _runs(again), "the same seed gives the same evaluation"
    assert gap["world"] == GAP.to_json() and world_of(gap) == GAP
    assert nominal["world"] == NOMINAL_WORLD.to_json() and world_of(nominal).nominal
    paths = [[r["path"] for r in f["controllers"].values()] for f in (*gap["fields"], *nominal["fields"])]
    assert paths[: len(sources)] != paths[len(sources) :], "the world's physics changed what the rover did"
    other_seed = evaluate(
        sources, None, ("always-forward",), workers=1, world=WorldPhysics(actuation_noise=0.05, seed=4)
    )
    same_seed = evaluate(
        sources, None, ("always-forward",), workers=1, world=WorldPhysics(actuation_noise=0.05, seed=3)
    )
    assert _runs(other_seed) != _runs(same_seed)
    check_evaluation(gap, "gap.json")  # the figures' reader takes the new record


def test_the_table_says_when_a_gap_is_on() -> None:
    summary = {"tree": {"fields": 2, "successes": 1, "success_rate": 0.5, "failures": {"stuck": 1},
                        "mean_actions": 4.0, "mean_actions_success": 3.0}}  # fmt: skip
    assert "Reality gap" not in format_table(summary) and format_table(summary) == format_table(summary, NOMINAL_WORLD)
    line = format_table(summary, GAP).splitlines()[-1]
    assert line.startswith("Reality gap: world friction × 0.8, rover mass × 1.15, actuation noise 5%")
    assert line.endswith("the planners' model is nominal.")


def test_old_records_read_as_nominal(evaluation_json: Callable[[str], dict[str, Any]]) -> None:
    record = evaluation_json("toy0")  # format /1, from before the reality gap
    assert "world" not in record and world_of(record) == NOMINAL_WORLD
    check_evaluation(record, "old.json")


def test_a_path_used_up_before_the_run_ended_is_a_failure_named_so() -> None:
    run = drive_run(Rover(StepField(np.full((3, 6), 0.05))), ActionSequence(["forward"]))
    out = _result(run, 0.1, {})
    assert out["outcome"] == "failure" and out["reason"] == "path-ended" and "1 planned actions" in out["detail"]
