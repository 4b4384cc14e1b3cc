"""Gait figures are written beside the JSON and are real PNG images."""

from __future__ import annotations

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
