"""The robustness section: every learner on every robot, and transfer from the nominal best (no physics here:
the experiments are replaced by recorded summaries; the section's own job is the tables and the commands)."""

from __future__ import annotations

from typing import Any

from planlearn.bench import gait_robust, registry
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER


def _summary(successes: int, mean: float | None) -> dict[str, Any]:
    return {"attempts": 3, "successes": successes, "mean": mean, "median": mean, "max": 12}


def test_the_section_runs_each_robot_and_transfers_from_the_nominal_best(monkeypatch, tmp_path) -> None:
    monkeypatch.setattr(gait_robust, "learners", lambda: ("hill-climb", "tpe"))
    compared: list[Any] = []
    best = {"seed": 1001, "success": True, "trials": 2, "best_distance_m": 0.6, "best_params": {"a": 0.25}}
    worse = {"seed": 1000, "success": True, "trials": 7, "best_distance_m": 0.7, "best_params": {"a": 0.5}}

    def fake_comparison(attempts, seed, config, workers, path, progress):
        compared.append(config.gait)
        ok = 3 if config.gait.mass_scale == 1.0 else 2
        cells = {f"{o}/constrained": [worse, best] for o in config.optimizers}
        return {"cells": cells, "summary": {c: _summary(ok, 4.0) for c in cells}}

    experiments: list[Any] = []

    def fake_experiment(attempts, seed, config, workers, path, progress):
        experiments.append(config)
        return {"attempts": [], "summary": _summary(3, 9.0)}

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
