"""Fixtures the test packages share: the default gait problem, toy step fields, a small fitted tree, an
evaluation record in the JSON form ``terrain evaluate`` writes, and a working directory for MuJoCo's warnings."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from planlearn.gait.learning.experiment import GaitConfig, GaitProblem, problem
from planlearn.terrain.learning.features import feature_names
from planlearn.terrain.learning.learners import SklearnTreeLearner
from planlearn.terrain.learning.trees import TreeModel
from planlearn.terrain.world.stepfield import StepField, write_csv

DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def gait_problem() -> GaitProblem:
    return problem(GaitConfig())


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA


@pytest.fixture
def mujoco_log_here(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """For a test that makes MuJoCo warn (a NaN state): MuJoCo appends the warning to MUJOCO_LOG.TXT in the working
    directory, so the test runs in its own temporary one instead of leaving the file in the checkout."""
    monkeypatch.chdir(tmp_path)
    return tmp_path / "MUJOCO_LOG.TXT"


def _toy_fields(directory: Path, n: int) -> list[str]:
    """Short fields (3 rows): a post or two to steer round, so paths are not all straight."""
    paths = []
    for i in range(n):
        heights = np.full((3, 12), 0.05)
        heights[1, (2 + 3 * i) % 12] = 0.10
        path = directory / f"toy{i}.csv"
        write_csv(StepField(heights), path)
        paths.append(str(path))
    return paths


@pytest.fixture(scope="session")
def toy_fields() -> Callable[[Path, int], list[str]]:
    """``toy_fields(directory, n)``: the CSV paths of n short toy fields written into ``directory``."""
    return _toy_fields


@pytest.fixture(scope="session")
def small_tree() -> TreeModel:
    """A fitted tree on synthetic examples with the real feature names (a few levels, several actions)."""
    names = feature_names()
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, len(names)))
    X[rng.random(X.shape) < 0.05] = np.nan
    y = np.where(X[:, 0] > 0.3, "forward", np.where(X[:, 1] > 0, "forward-left", "spin-right")).astype("<U16")
    y[(X[:, 2] > 0.5) & (y == "forward")] = "back"
    y[(X[:, 3] > 0.0) & (y == "spin-right")] = "forward-right"
    y[(X[:, 4] > 0.5) & (y == "forward-left")] = "spin-left"
    return SklearnTreeLearner(min_samples_leaf=5).fit(X, y, names).model_


def _source(field_id: str) -> dict[str, Any]:
    """Where a field of the fixture comes from: a CSV by its path, else a generated id (``random-s7``)."""
    if field_id.endswith(".csv"):
        return {"csv": field_id, "post_width_m": 0.1}
    pattern, _, seed = field_id.rpartition("-s")
    return {"pattern": pattern, "seed": int(seed)}


def _evaluation(field_id: str) -> dict[str, Any]:
    """The JSON form evaluate writes, with the per-controller ``path`` the plots read."""
    run = {"detail": "", "wall_s": 0.1}
    return {
        "format": "planlearn.terrain.evaluation/2",
        "controllers": ["tree", "instructor"],
        "fields": [
            {
                "field": field_id,
                "source": _source(field_id),
                "controllers": {
                    "tree": run
                    | {
                        "outcome": "failure",
                        "reason": "stuck",
                        "actions": 3,
                        "distance_m": 0.4,
                        "path": [[-0.6, 0.0, 0.0], [-0.3, 0.02, 0.1], [0.0, 0.05, 0.2], [0.1, 0.1, 0.4]],
                    },
                    "instructor": run
                    | {
                        "outcome": "success",
                        "reason": "success",
                        "actions": 2,
                        "distance_m": 2.1,
                        "path": [[-0.6, 0.0, 0.0], [0.5, -0.1, -0.1], [1.6, 0.0, 0.0]],
                    },
                },
            }
        ],
        "summary": {
            "tree": {
                "fields": 1,
                "successes": 0,
                "success_rate": 0.0,
                "failures": {"stuck": 1},
                "mean_actions": 3.0,
                "mean_actions_success": None,
                "mean_distance_m": 0.4,
            },
            "instructor": {
                "fields": 1,
                "successes": 1,
                "success_rate": 1.0,
                "failures": {},
                "mean_actions": 2.0,
                "mean_actions_success": 2.0,
                "mean_distance_m": 2.1,
            },
        },
        "wall_time_s": 1.0,
    }


@pytest.fixture(scope="session")
def evaluation_json() -> Callable[[str], dict[str, Any]]:
    """``evaluation_json(field_id)``: an evaluation record of one field, with recorded paths."""
    return _evaluation
