"""The experiment file's helpers: the best attempt (what ``--init-from`` starts from)."""

from __future__ import annotations

import pytest

from planlearn.gait.learning.results import best_attempt


def _rec(seed: int, success: bool, trials: int, best: float) -> dict:
    return {"seed": seed, "success": success, "trials": trials, "best_distance_m": best}


def test_the_best_attempt_is_the_success_in_fewest_trials_else_the_longest_walk() -> None:
    runs = [_rec(0, False, 150, 0.45), _rec(1, True, 30, 0.52), _rec(2, True, 4, 0.50), _rec(3, True, 9, 0.61)]
    assert best_attempt(runs)["seed"] == 2
    assert best_attempt([_rec(0, False, 150, 0.2), _rec(1, False, 150, 0.4)])["seed"] == 1
    with pytest.raises(ValueError, match="no attempts"):
        best_attempt([])
