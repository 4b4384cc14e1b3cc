"""The optimiser registry on a toy landscape whose answer is known: the one trial protocol, feasibility, seeds."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from fake_gait import Ball, peak, polytope
from planlearn.errors import MissingDependencyError, OptionError
from planlearn.gait.learning import optimizers
from planlearn.gait.learning.hillclimb import HillClimbConfig, hill_climb
from planlearn.gait.learning.optimizers import (
    CENTRED_STARTUP,
    OPTIMIZERS,
    SearchSettings,
    centred_points,
    check_optimizers,
    run_optimizer,
)

RUNNABLE = ("hill-climb", "random", "cma-es", "tpe", "tpe-centred")  # gp needs torch (tested below)


class CountingBall(Ball):
    def __init__(self) -> None:
        self.evaluated: list[np.ndarray] = []


def _run(name: str, seed: int, max_trials: int = 120, target: float = 0.85):
    space = CountingBall()
    evaluate = peak(target)

    def counted(x: np.ndarray):
        space.evaluated.append(np.asarray(x))
        return evaluate(x)

    return space, run_optimizer(name, space, counted, seed, SearchSettings(max_trials=max_trials))


@pytest.mark.parametrize("name", RUNNABLE)
def test_every_learner_follows_the_trial_protocol(name: str) -> None:
    space, res = _run(name, seed=1, target=0.7)  # a ball of radius 0.3: 2.7 % of the region, random finds it too
    assert res.success and res.best_distance_m >= 0.7, f"{name} should find a broad peak in 120 trials"
    # one evaluation per trial, stopped at the first success, every trial feasible
    assert res.trials == len(res.history) == len(space.evaluated)
    assert [t.index for t in res.history] == list(range(1, res.trials + 1))
    assert res.history[-1].outcome.success and not any(t.outcome.success for t in res.history[:-1])
    assert all(space.is_feasible(x) for x in space.evaluated)
    best = [t.best_distance_m for t in res.history]
    assert best == sorted(best)


@pytest.mark.parametrize("name", RUNNABLE)
def test_same_seed_same_attempt_another_seed_another(name: str) -> None:
    a, b, c = (_run(name, seed, max_trials=25, target=2.0)[1] for seed in (4, 4, 5))
    assert a.history == b.history
    assert a.history != c.history
    assert not a.success and a.trials == 25, "an unreachable target spends the whole budget"


def test_the_registry_hill_climber_is_the_papers_algorithm() -> None:
    config = HillClimbConfig(max_trials=40, noise_frac=0.05)
    direct = hill_climb(Ball(), peak(0.95), np.random.default_rng([3, 0]), config)
    registered = run_optimizer("hill-climb", Ball(), peak(0.95), 3, SearchSettings(max_trials=40, hill=config))
    assert registered == direct
    # random search starts where the hill climber starts (the same generator), then draws independently
    rand = run_optimizer("random", Ball(), peak(0.95), 3, SearchSettings(max_trials=2))
    assert rand.history[0].params == direct.history[0].params
    assert rand.history[1].params != direct.history[1].params


@pytest.mark.parametrize("name", RUNNABLE)
def test_every_learner_starts_where_it_is_told_and_goes_on_learning(name: str) -> None:
    # a start near the peak (a transferred gait): its first trial is the start, exactly, and the start helps
    start = (0.45, 0.25, 0.1)
    told = run_optimizer(name, Ball(), peak(0.97), 2, SearchSettings(max_trials=60, start=start))
    assert told.history[0].params == start
    assert len({t.params for t in told.history}) == told.trials, "it goes on proposing new points"
    cold = run_optimizer(name, Ball(), peak(0.97), 2, SearchSettings(max_trials=60))
    assert told.history[0].outcome.distance_m > cold.history[0].outcome.distance_m


@pytest.mark.parametrize("start", [(2.0, 0.0, 0.0), (0.1, 0.1)])
def test_a_start_outside_the_space_is_refused_before_any_trial(start: tuple[float, ...]) -> None:
    def never(x: np.ndarray):
        raise AssertionError("no trial may run")

    with pytest.raises(OptionError, match="not a feasible point"):
        run_optimizer("random", Ball(), never, 0, SearchSettings(start=start))


@pytest.mark.parametrize("name", ["cma-es", "tpe"])
def test_library_candidates_outside_the_region_are_redrawn_not_trials(name: str) -> None:
    # a thin shell of the box is infeasible for CMA-ES and TPE: they must re-draw, never run a trial there
    space, res = _run(name, seed=2, max_trials=40, target=2.0)
    assert sum(t.redraws for t in res.history) > 0
    assert all(space.is_feasible(x) for x in space.evaluated)


def test_a_learner_stuck_outside_the_region_falls_back_to_a_uniform_point(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(optimizers, "MAX_REDRAWS", 1)

    class Corner(Ball):  # only a small ball at a corner is feasible: most library draws miss it
        centre = np.array([0.9, 0.9, 0.9])

        def is_feasible(self, x: np.ndarray) -> bool:
            return bool(np.linalg.norm(np.asarray(x) - self.centre) <= 0.1)

        def sample_feasible(self, rng: np.random.Generator) -> np.ndarray:
            return self.centre + rng.uniform(-0.05, 0.05, 3)

    space = Corner()
    res = run_optimizer("cma-es", space, peak(2.0), 0, SearchSettings(max_trials=12))
    assert all(space.is_feasible(np.array(t.params)) for t in res.history)
    assert any(t.redraws == 1 for t in res.history), "the fallback is recorded as MAX_REDRAWS redraws"


def test_unknown_or_uninstallable_learners_are_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    assert set(RUNNABLE) | {"gp"} == set(OPTIMIZERS)
    with pytest.raises(OptionError, match="unknown optimiser nope; known: hill-climb, random"):
        check_optimizers(["random", "nope"])
    real = optimizers.importlib.util.find_spec
    monkeypatch.setattr(
        optimizers.importlib.util, "find_spec", lambda name, *a: None if name == "torch" else real(name, *a)
    )
    with pytest.raises(MissingDependencyError, match=r"the gp optimiser needs torch.*pip install"):
        run_optimizer("gp", Ball(), peak(), 0, SearchSettings(max_trials=2))


@pytest.mark.skipif(importlib.util.find_spec("torch") is None, reason="the gp learner needs torch (pip install torch)")
def test_the_gp_learner_searches_a_polytope_in_its_cube_and_rejects_nothing() -> None:
    # the box [-1, 1]^3 cut by x + y + z <= 1: the peak (sum 0.9) is inside, near the cut
    space = polytope(np.ones((1, 3)), np.array([1.0]), -np.ones(3), np.ones(3))
    start = (0.0, 0.0, 0.0)
    res = run_optimizer("gp", space, peak(0.8), 3, SearchSettings(max_trials=40, start=start))
    assert res.history[0].params == start
    assert res.success, "a GP finds a broad peak in 40 trials"
    assert all(space.is_feasible(np.array(t.params)) for t in res.history)
    assert sum(t.redraws for t in res.history) == 0
    again = run_optimizer("gp", space, peak(0.8), 3, SearchSettings(max_trials=40, start=start))
    assert again.history == res.history


def test_centred_points_start_at_the_centroid_then_stay_in_the_shrunk_space() -> None:
    # the triangle x, y >= 0, x + y <= 1 (in the box [0, 1]^2): its centroid is (1/3, 1/3)
    space = polytope(np.ones((1, 2)), np.array([1.0]), np.zeros(2), np.ones(2))
    points = centred_points(space, np.random.default_rng(0), k=40, shrink=0.5)
    c = points[0]
    assert np.allclose(c, [1 / 3, 1 / 3], atol=0.02)
    rest = np.array(points[1:])
    assert all(space.is_feasible(x) for x in rest)
    # the triangle shrunk by 0.5 about c: x, y >= c / 2, x + y <= (c_x + c_y) / 2 + 1 / 2
    assert np.all(rest >= c / 2 - 1e-12) and np.all(rest.sum(axis=1) <= c.sum() / 2 + 0.5 + 1e-12)
    assert rest[:, 0].max() - rest[:, 0].min() > 0.3, "spread over the shrunk triangle, not piled at its centre"


def test_the_centred_learner_asks_the_centre_first_then_near_it_then_anywhere() -> None:
    space, res = _run("tpe-centred", seed=3, max_trials=30, target=2.0)
    norms = [float(np.linalg.norm(x)) for x in space.evaluated]
    assert norms[0] < 0.06, "the ball's centroid is its centre"
    assert max(norms[1:CENTRED_STARTUP]) <= 0.3 + 0.06, "the startup lies in the ball shrunk by 0.3"
    assert max(norms[CENTRED_STARTUP:]) > 0.4, "then TPE searches the whole space"
    again = _run("tpe-centred", seed=3, max_trials=30, target=2.0)[1]
    assert again.history == res.history


def test_the_centred_learner_centres_on_a_start_point_when_given_one() -> None:
    start = np.array([0.45, 0.25, 0.1])  # a transferred gait: its neighbours are searched first
    res = run_optimizer("tpe-centred", Ball(), peak(2.0), 3, SearchSettings(max_trials=12, start=tuple(start)))
    points = np.array([t.params for t in res.history])
    assert np.array_equal(points[0], start)
    reach = 0.3 * (1.0 + np.linalg.norm(start))  # shrunk by 0.3 about the start, within the unit ball
    assert np.all(np.linalg.norm(points[1:CENTRED_STARTUP] - start, axis=1) <= reach + 1e-9)
