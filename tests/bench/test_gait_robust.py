"""The robustness section: every learner on every robot, and transfer from the nominal best (no physics here:
the experiments are replaced by recorded summaries; the section's own job is the tables and the commands)."""

from __future__ import annotations

import dataclasses
from typing import Any

from fake_gait import NO_PROBLEM
from planlearn.bench import gait_robust, registry
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.comparison import CellAttempt, Comparison
from planlearn.gait.learning.experiment import Experiment
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER


def _attempt(seed: int, trials: int, params: dict[str, float] | None = None, success: bool = True) -> Attempt:
    return Attempt(seed=seed, success=success, trials=trials, best_distance_m=0.6, best_params=params or {"a": 0.5},
                   distances_m=(0.6,) * trials, mass_scale=1.0, friction_scale=1.0, wall_time_s=1.0)  # fmt: skip


# nominal: 3/3 in 6, 2 and 4 trials (mean 4.0, median 4), the best seed 1001's; perturbed: 2/3 in 4 and 4
NOMINAL = (_attempt(1000, 6), _attempt(1001, 2, {"a": 0.25}), _attempt(1002, 4))
PERTURBED = (_attempt(1000, 4), _attempt(1001, 4), _attempt(1002, 150, success=False))
EXPERIMENT = (_attempt(0, 9), _attempt(1, 6), _attempt(2, 12))  # 3/3, mean 9.0, median 9, max 12


def test_the_section_runs_each_robot_and_transfers_from_the_nominal_best(monkeypatch, tmp_path) -> None:
    monkeypatch.setattr(gait_robust, "learners", lambda: ("hill-climb", "tpe"))
    monkeypatch.setattr(gait_robust, "problem", lambda config: NO_PROBLEM)
    compared: list[Any] = []

    def fake_comparison(attempts, seed, config, workers, path, progress, gait_problem):
        compared.append(config.gait)
        attempts = NOMINAL if config.gait.mass_scale == 1.0 else PERTURBED
        cells = {f"{o}/constrained": tuple(CellAttempt(dataclasses.replace(a, learner=o), "constrained", 7, 0)
                                           for a in attempts) for o in config.optimizers}  # fmt: skip
        return Comparison(config.shared(), 150, cells)

    experiments: list[Any] = []

    def fake_experiment(attempts, seed, config, workers, path, progress, gait_problem):
        experiments.append(config)
        return Experiment(config, seed, EXPERIMENT)

    monkeypatch.setattr(gait_robust, "run_comparison", fake_comparison)
    monkeypatch.setattr(gait_robust, "run_experiment", fake_experiment)
    text = gait_robust.bench_gait_robust(tmp_path, workers=1, attempts=3)
    assert [(c.mass_scale, c.friction_scale, c.realism.enabled) for c in compared] == [
        (1.0, 1.0, False), (1.2, 0.7, False), (1.0, 1.0, True), (1.2, 0.7, True)]  # fmt: skip
    assert "| hill-climb | 3/3, 4.0 (4) | 2/3, 4.0 (4) | 3/3, 4.0 (4) | 2/3, 4.0 (4) |" in text
    # per learner only the run from the nominal best is new: on the perturbed robot, from seed 1001's parameters
    assert [(c.optimizer, c.mass_scale, c.start) for c in experiments[:2]] == [
        ("hill-climb", 1.2, (("a", 0.25),)), ("tpe", 1.2, (("a", 0.25),))]  # fmt: skip
    # then the default learner on more seeds, nominal and perturbed, from scratch
    assert [(c.optimizer, c.mass_scale, c.start) for c in experiments[2:]] == [
        (DEFAULT_OPTIMIZER, 1.0, None), (DEFAULT_OPTIMIZER, 1.2, None)]  # fmt: skip
    assert f"### The default learner ({DEFAULT_OPTIMIZER}) on 30 more seeds (5000–5029)" in text
    assert "| mass ×1.2, friction ×0.7 | 3/3 | 9.0 | 9 | 12 |" in text
    assert "| tpe | seed 1001 (2) | 2/3, 4.0 (4) | 3/3, 9.0 (9) |" in text  # scratch: the perturbed comparison's
    assert "--robot-noise ax12" in text and "--init-from nominal-tpe.json" in text
    assert "gait-robust" in registry.SECTIONS
