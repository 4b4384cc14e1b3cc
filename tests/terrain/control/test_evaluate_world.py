"""Evaluation in a world with a reality gap: seeded, recorded in the JSON, named under the table."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.terrain.control.controllers import AlwaysForward
from planlearn.terrain.control.evaluate import evaluate, run_controller
from planlearn.terrain.control.evaluation import ControllerSummary, Evaluation, format_table
from planlearn.terrain.control.policies import ActionSequence
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.sources import FieldSource, sources_from_files
from planlearn.terrain.world.stepfield import StepField

GAP = WorldPhysics(friction_scale=0.8, mass_scale=1.15, actuation_noise=0.05, seed=3)


@pytest.fixture(scope="module")
def sources(tmp_path_factory: pytest.TempPathFactory, toy_fields) -> list[FieldSource]:
    return sources_from_files(toy_fields(tmp_path_factory.mktemp("fields"), 2))


def _runs(result: Evaluation) -> list[tuple[object, ...]]:
    """Every run of the evaluation without its wall time (the one thing a rerun may change)."""
    return [(r.reason, r.actions, r.path, r.action_sequence) for f in result.fields for r in f.runs.values()]


def test_a_gap_is_seeded_recorded_and_changes_the_runs(sources: list[FieldSource]) -> None:
    forward = [AlwaysForward()]  # no search, no sensing: the test stays quick
    gap = evaluate(sources, forward, workers=1, world=GAP)
    again = evaluate(sources, forward, workers=1, world=GAP)
    nominal = evaluate(sources, forward, workers=1)
    assert _runs(gap) == _runs(again), "the same seed gives the same evaluation"
    assert gap.world == GAP and gap.to_json()["world"] == GAP.to_json()
    assert nominal.world.nominal and Evaluation.from_json(gap.to_json()).world == GAP
    assert _runs(gap) != _runs(nominal), "the world's physics changed what the rover did"
    other_seed = evaluate(sources, forward, workers=1, world=WorldPhysics(actuation_noise=0.05, seed=4))
    same_seed = evaluate(sources, forward, workers=1, world=WorldPhysics(actuation_noise=0.05, seed=3))
    assert _runs(other_seed) != _runs(same_seed)


def test_the_table_says_when_a_gap_is_on() -> None:
    summary = {"tree": ControllerSummary(2, 1, {"stuck": 1}, 4.0, 3.0, 0.5)}
    assert "Reality gap" not in format_table(summary) and format_table(summary) == format_table(summary, NOMINAL_WORLD)
    line = format_table(summary, GAP).splitlines()[-1]
    assert line.startswith("Reality gap: world friction × 0.8, rover mass × 1.15, actuation noise 5%")
    assert line.endswith("the planners' model is nominal.")


class _Fixed(AlwaysForward):
    """A fixed path of one action: used up before the run ends."""

    name = "fixed"

    def reset(self, rover: Rover, field_id: str) -> None:
        self._path = ActionSequence(["forward"])

    def act(self, rover: Rover) -> str:
        return self._path(rover)


def test_a_path_used_up_before_the_run_ended_is_a_failure_named_so() -> None:
    run = run_controller(_Fixed(), Rover(StepField(np.full((3, 6), 0.05)))).run
    assert not run.success and run.reason == "path-ended" and "1 planned actions" in run.detail
