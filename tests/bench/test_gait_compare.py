"""The ``gait-compare`` section: in the registry, Markdown naming its command, resumable in its work directory."""

from __future__ import annotations

from pathlib import Path

import pytest

from fake_gait import fake_setup
from planlearn.bench import gait_compare, registry


def test_the_section_is_registered_and_reports_every_cell(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    assert "gait-compare" in registry.SECTIONS
    monkeypatch.setattr("planlearn.gait.compare.trial_setup", fake_setup)
    monkeypatch.setattr(gait_compare, "compared_optimizers", lambda: ("hill-climb", "random"))
    text = gait_compare.bench_gait_compare(tmp_path / "work", workers=1, attempts=2, max_trials=5)
    assert text.startswith("## Gait: the learners compared")
    command = "`.venv/bin/planlearn gait compare --optimizers hill-climb random --spaces constrained symmetric box"
    assert command in text and "--attempts 2 --seed 0 --max-trials 5" in text
    assert all(f"| {o} | {s} |" in text for o in ("hill-climb", "random") for s in ("constrained", "symmetric", "box"))
    assert (tmp_path / "work" / "compare.json").exists() and (tmp_path / "work" / "compare.compare.png").exists()
