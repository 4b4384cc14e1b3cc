"""The ``gait-compare`` section: in the registry, Markdown naming its command, resumable in its work directory."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from fake_gait import NO_PROBLEM, fake_setup
from planlearn.bench import gait_compare, registry
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.comparison import CellAttempt, Comparison


def test_the_section_is_registered_and_reports_every_cell(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    assert "gait-compare" in registry.SECTIONS
    monkeypatch.setattr("planlearn.gait.learning.compare.trial_setup", fake_setup)
    monkeypatch.setattr("planlearn.gait.learning.compare.problem", lambda config: NO_PROBLEM)  # nothing to plan
    monkeypatch.setattr(gait_compare, "compared_optimizers", lambda: ("hill-climb", "random"))
    text = gait_compare.bench_gait_compare(tmp_path / "work", workers=1, attempts=2, max_trials=5)
    assert text.startswith("## Gait: the learners compared")
    command = "`.venv/bin/planlearn gait compare --optimizers hill-climb random --spaces constrained symmetric box"
    assert command in text and "--attempts 2 --seed 0 --max-trials 5" in text
    assert all(f"| {o} | {s} |" in text for o in ("hill-climb", "random") for s in ("constrained", "symmetric", "box"))
    assert (tmp_path / "work" / "compare.json").exists() and (tmp_path / "work" / "compare.compare.png").exists()


def test_the_gp_runs_every_space_in_the_one_comparison(monkeypatch, tmp_path) -> None:
    # no GP fitting here (torch is optional): the comparison is replaced, the section's own job is the table
    def cell(optimizer: str, space: str, success: bool) -> tuple[CellAttempt, ...]:
        attempt = Attempt(seed=0, success=success, trials=3 if success else 5, best_distance_m=0.5, best_params={},
                          distances_m=(0.5,), mass_scale=1.0, friction_scale=1.0, wall_time_s=0.5,
                          learner=optimizer)  # fmt: skip
        return (CellAttempt(attempt, space, 7, 0), CellAttempt(dataclasses.replace(attempt, seed=1), space, 7, 0))

    asked = []

    def fake_comparison(attempts, seed, config, workers, json_path, progress):
        asked.append((config.optimizers, config.spaces))
        cells = {f"{o}/{s}": cell(o, s, f"{o}/{s}" != "gp/box") for o in config.optimizers for s in config.spaces}
        return Comparison(config.shared(), 5, cells, wall_time_s=1.0, attempts_run=2)

    monkeypatch.setattr(gait_compare, "compared_optimizers", lambda: ("random", "gp"))
    monkeypatch.setattr("planlearn.gait.learning.config.check_optimizers", lambda names: None)  # gp, no torch
    monkeypatch.setattr(gait_compare, "run_comparison", fake_comparison)
    monkeypatch.setattr(gait_compare, "write_comparison_plot", lambda path, result: tmp_path / "figure.png")
    text = gait_compare.bench_gait_compare(tmp_path / "work", workers=1, attempts=2, max_trials=5)
    # one comparison: every learner, the GP too, on every space
    assert asked == [(("random", "gp"), ("constrained", "symmetric", "box"))]
    assert "| gp | constrained | 7 | 2/2 |" in text and "| gp | box | 7 | 0/2 |" in text
    assert "--optimizers random gp --spaces constrained symmetric box --attempts 2" in text
    assert "GP fitting" in text
