"""Gait figures are written beside the JSON and are real PNG images; another kind of JSON is one clear error."""

from __future__ import annotations

import pytest

from planlearn.errors import InputError
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Experiment
from planlearn.viz.gait_plots import write_experiment_plots


def _attempt(seed: int, success: bool, distances: list[float]) -> dict:
    return {"seed": seed, "success": success, "trials": len(distances), "best_distance_m": max(distances),
            "best_params": {"eps": 5.0}, "distances_m": distances, "mass_scale": 1.0, "friction_scale": 1.0,
            "wall_time_s": 1.0}  # fmt: skip


ATTEMPTS = [_attempt(0, True, [0.0, 0.2, 0.51]), _attempt(1, False, [0.05, 0.01])]


def test_experiment_plots_are_pngs(tmp_path) -> None:
    experiment = Experiment(GaitConfig(), 0, tuple(Attempt.from_record(a) for a in ATTEMPTS))
    figures = write_experiment_plots(tmp_path / "out.json", experiment)
    assert [f.name for f in figures] == ["out.curves.png", "out.trials.png"]
    for f in figures:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000
    again = write_experiment_plots(tmp_path / "raw.json", experiment.to_json())  # the file's JSON draws the same
    assert [f.name for f in again] == ["raw.curves.png", "raw.trials.png"]


@pytest.mark.parametrize(
    ("result", "match"),
    [
        ({"format": "planlearn.terrain.evaluation/2", "fields": []}, r"out\.json: not a gait experiment JSON"),
        ({"attempts": []}, r'out\.json: not a gait experiment JSON \(expected "config" and "attempts"'),
        ([1, 2], r"out\.json: not a gait experiment JSON"),
        ({"config": {}, "attempts": [{k: v for k, v in ATTEMPTS[0].items() if k != "distances_m"}]},
         r'out\.json: not a gait experiment JSON: attempts\[0\]: missing "distances_m"'),
        ({"config": {}, "attempts": [ATTEMPTS[0] | {"success": "yes"}]},
         r"out\.json: not a gait experiment JSON: attempts\[0\]\.success: expected true or false, got \"yes\""),
        ({"config": {"target_m": "far"}, "attempts": []},
         r"out\.json: not a gait experiment JSON: config\.target_m: expected a number"),
    ],
)  # fmt: skip
def test_the_wrong_kind_of_json_is_refused(tmp_path, result: object, match: str) -> None:
    with pytest.raises(InputError, match=match):
        write_experiment_plots(tmp_path / "out.json", result)  # type: ignore[arg-type]
    assert not list(tmp_path.iterdir())
