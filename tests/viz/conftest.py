"""What the report's tests share: a run directory with one result of each kind."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Experiment
from planlearn.io import atomic_write_json
from planlearn.terrain.learning.trees import save_model

DATA = Path(__file__).resolve().parents[1] / "data" / "fields"


def attempt_record(seed: int, success: bool, distances: list[float]) -> dict:
    return {
        "seed": seed,
        "success": success,
        "trials": len(distances),
        "best_distance_m": max(distances),
        "best_params": {"eps": 5.0, "theta(Hip.y, Left)": 0.28},
        "distances_m": distances,
        "mass_scale": 1.0,
        "friction_scale": 1.0,
        "wall_time_s": 1.25,
        "restarts": 0,
    }


@pytest.fixture
def run_dir(tmp_path: Path, small_tree, evaluation_json) -> Path:
    run = tmp_path / "run"
    run.mkdir()
    attempts = [attempt_record(0, True, [0.01, 0.2, 0.5123]), attempt_record(1, False, [0.01, 0.0371])]
    Experiment(GaitConfig(), 0, tuple(Attempt.from_record(a) for a in attempts)).save(run / "gait.json")
    atomic_write_json(
        run / "attempt.json", attempt_record(7, True, [0.3, 0.6789])
    )  # a record of before formats had names
    shutil.copy(DATA / "random_seed0.csv", run / "field.csv")
    atomic_write_json(run / "eval.json", evaluation_json("field.csv") | {"model": "model.json"})
    save_model(small_tree, run / "model.json")
    (run / "notes.json").write_text(json.dumps({"anything": "else", "value": 12345}))
    (run / "broken.json").write_text("{not json")
    return run
