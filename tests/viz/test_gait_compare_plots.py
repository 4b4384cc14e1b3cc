"""``gait compare``'s figure: the success curve's arithmetic, a PNG per comparison, another JSON refused."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.comparison import CellAttempt, CompareConfig, Comparison
from planlearn.viz.gait_compare_plots import plot_comparison, success_curve, write_comparison_plot


def _rec(success: bool, trials: int) -> Attempt:
    return Attempt(seed=0, success=success, trials=trials, best_distance_m=0.5, best_params={},
                   distances_m=(0.5,) * trials, mass_scale=1.0, friction_scale=1.0, wall_time_s=1.0,
                   learner="tpe")  # fmt: skip


def test_the_success_curve_is_the_share_succeeded_within_t_trials() -> None:
    curve = success_curve([_rec(True, 2), _rec(True, 4), _rec(False, 5), _rec(True, 2)], 5)
    assert np.allclose(curve, [0, 0.5, 0.5, 0.75, 0.75])
    assert np.allclose(success_curve([], 3), 0)


def test_the_figure_is_written_beside_the_json(tmp_path: Path) -> None:
    cells = {"tpe/constrained": [_rec(True, 3), _rec(False, 10)], "random/box": [_rec(False, 10)]}
    records = {c: tuple(CellAttempt(a, c.split("/")[1], 7, 0) for a in rs) for c, rs in cells.items()}
    comparison = Comparison(CompareConfig(max_trials=10).shared(), 10, records, seed=0, attempts=2)
    out = write_comparison_plot(tmp_path / "run.json", comparison)
    assert out == tmp_path / "run.compare.png" and out.read_bytes()[:4] == b"\x89PNG"
    assert write_comparison_plot(tmp_path / "raw.json", comparison.to_json()).exists()  # the file's JSON, the same
    assert plot_comparison({}, 5, tmp_path / "empty.png").exists()


def test_another_json_is_refused() -> None:
    with pytest.raises(InputError, match="not a gait comparison"):
        write_comparison_plot("exp.json", {"config": {}, "attempts": []})
