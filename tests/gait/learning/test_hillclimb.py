"""Algorithm 2 on toy landscapes where the answer is known."""

import numpy as np
import pytest

from planlearn.gait.learning.hillclimb import HillClimbConfig, TrialOutcome, hill_climb


class Disc:
    """Feasible region: the unit disc inside the box [-1, 1]^2."""

    lower = np.array([-1.0, -1.0])
    upper = np.array([1.0, 1.0])

    def __init__(self) -> None:
        self.checked: list[np.ndarray] = []

    def is_feasible(self, x: np.ndarray) -> bool:
        self.checked.append(x)
        return bool(np.all(x >= self.lower) and np.all(x <= self.upper) and x @ x <= 1.0)

    def sample_feasible(self, rng: np.random.Generator) -> np.ndarray:
        while True:
            x = rng.uniform(self.lower, self.upper)
            if x @ x <= 1.0:
                return x


def peak(goal: np.ndarray, target: float = 0.95):
    def evaluate(x: np.ndarray) -> TrialOutcome:
        d = float(1.0 - np.linalg.norm(x - goal))
        return TrialOutcome(d, d >= target, "target" if d >= target else "fall")

    return evaluate


def test_climbs_to_the_target_and_counts_only_trials() -> None:
    space = Disc()
    res = hill_climb(space, peak(np.array([0.6, 0.6])), np.random.default_rng(1), HillClimbConfig(max_trials=500))
    assert res.success and res.best_distance_m >= 0.95
    assert res.trials == len(res.history)
    # every evaluated point respected the constraints; rejected draws were not trials
    assert all(np.hypot(*t.params) <= 1.0 for t in res.history)
    assert len(space.checked) >= res.trials - 1
    # the best-so-far curve never goes down
    best = [t.best_distance_m for t in res.history]
    assert best == sorted(best)


def test_same_seed_same_attempt() -> None:
    a = hill_climb(Disc(), peak(np.array([0.2, -0.5])), np.random.default_rng(7))
    b = hill_climb(Disc(), peak(np.array([0.2, -0.5])), np.random.default_rng(7))
    assert a.trials == b.trials and a.best_params == b.best_params
    c = hill_climb(Disc(), peak(np.array([0.2, -0.5])), np.random.default_rng(8))
    assert c.history[0].params != a.history[0].params


def test_budget_ends_an_unreachable_attempt() -> None:
    res = hill_climb(
        Disc(),
        peak(np.array([0.0, 0.0]), target=2.0),
        np.random.default_rng(0),
        HillClimbConfig(max_trials=30),
    )
    assert not res.success and res.trials == 30
    assert res.best_distance_m == pytest.approx(max(t.outcome.distance_m for t in res.history))


def test_restarts_escape_a_local_maximum() -> None:
    # A broad low peak and a narrow high one: restarts find the high one more often.
    def evaluate(x: np.ndarray) -> TrialOutcome:
        low = 0.5 - np.linalg.norm(x - np.array([-0.5, 0.0]))
        high = 1.0 - 8 * np.linalg.norm(x - np.array([0.6, 0.0]))
        d = float(max(low, high))
        return TrialOutcome(d, d >= 0.9, "")

    cfg = HillClimbConfig(max_trials=400, noise_frac=0.02, restart_after=15)
    wins = sum(hill_climb(Disc(), evaluate, np.random.default_rng(s), cfg).success for s in range(10))
    plain = HillClimbConfig(max_trials=400, noise_frac=0.02)
    plain_wins = sum(hill_climb(Disc(), evaluate, np.random.default_rng(s), plain).success for s in range(10))
    assert wins > plain_wins
