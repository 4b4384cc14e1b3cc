"""Algorithm 2 of the paper: best-first hill climbing by Gaussian perturbation inside the constraints.

What the paper leaves open is made explicit here: a trial budget per attempt, noise scaled to each
parameter's bound width, and candidates that violate the constraints are re-drawn without counting a
trial. ``restart_after`` is our optional remedy for the
local maxima the paper reports (off by default, so the default run is the paper's algorithm).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.errors import PlanlearnError


class SearchSpace(Protocol):
    """What the learner needs of a parameter space (constrained, or the ablation's joint-limit box)."""

    @property
    def lower(self) -> np.ndarray: ...
    @property
    def upper(self) -> np.ndarray: ...
    def is_feasible(self, x: np.ndarray) -> bool | np.ndarray: ...  # bool for one point (what is passed here)
    def sample_feasible(self, rng: np.random.Generator) -> np.ndarray: ...


@dataclass(frozen=True)
class TrialOutcome:
    """What one execution of the plan on the robot gave."""

    distance_m: float
    success: bool
    reason: str  # "target", "fall", "time limit", "physics: ..."
    sim_time_s: float = 0.0


@dataclass(frozen=True)
class Trial:
    index: int  # 1-based trial number within the attempt
    params: tuple[float, ...]
    outcome: TrialOutcome
    best_distance_m: float  # best distance so far, this trial included
    redraws: int  # constraint-violating candidates re-drawn before this trial (not trials)


@dataclass(frozen=True)
class HillClimbConfig:
    """The trial budget of an attempt, and the paper's hill climber's own settings."""

    max_trials: int = knob(150, low=1, high=1_000_000)
    """Trials an attempt may spend before it gives up (every learner's budget)."""
    noise_frac: float = knob(0.1, above=0.0, high=10.0)
    """The hill climber's Gaussian step: each parameter's standard deviation as a fraction of its bound width."""
    max_redraws: int = knob(100_000, low=1, high=10**9)
    """Candidates outside the constraints re-drawn before one is tried (more means the space around the best is
    nearly empty)."""
    restart_after: int | None = knob(None, low=1, high=1_000_000)
    """Trials without improvement before the hill climber starts afresh from a random point (None: never, the
    paper's algorithm)."""

    def __post_init__(self) -> None:
        check_knobs(self)


@dataclass(frozen=True)
class ClimbResult:
    success: bool
    trials: int
    best_distance_m: float
    best_params: tuple[float, ...]
    history: tuple[Trial, ...] = field(repr=False)
    restarts: int = 0


class TrialLog:
    """An attempt's trials as they run: the history, the best point and distance so far, the ``on_trial`` callback
    — the bookkeeping every learner shares (the hill climber here, the ask/tell learners of ``gait.optimizers``)."""

    def __init__(self, on_trial: Callable[[Trial], None] | None = None) -> None:
        self.on_trial = on_trial
        self.history: list[Trial] = []
        self.best: np.ndarray | None = None
        self.best_distance = -np.inf

    def add(self, x: np.ndarray, outcome: TrialOutcome, redraws: int) -> Trial:
        """Record one trial at ``x`` (``redraws``: infeasible candidates re-drawn before it)."""
        if outcome.distance_m > self.best_distance:
            self.best, self.best_distance = x, outcome.distance_m
        trial = Trial(len(self.history) + 1, tuple(map(float, x)), outcome, float(self.best_distance), redraws)
        self.history.append(trial)
        if self.on_trial is not None:
            self.on_trial(trial)
        return trial

    def result(self, restarts: int = 0) -> ClimbResult:
        """The attempt's result: a success at its last trial, else the best point of the budget spent."""
        last = self.history[-1] if self.history else None
        if last is not None and last.outcome.success:
            return ClimbResult(True, last.index, float(self.best_distance), last.params, tuple(self.history), restarts)
        params = () if self.best is None else tuple(map(float, self.best))
        return ClimbResult(False, len(self.history), float(self.best_distance), params, tuple(self.history), restarts)


def _perturb(
    space: SearchSpace, best: np.ndarray, sigma: np.ndarray, rng: np.random.Generator, max_redraws: int
) -> tuple[np.ndarray, int]:
    for redraw in range(max_redraws):
        candidate = best + rng.normal(0.0, 1.0, size=best.shape) * sigma
        if space.is_feasible(candidate):
            return candidate, redraw
    raise PlanlearnError(f"no feasible candidate near the best point after {max_redraws} draws")


def hill_climb(
    space: SearchSpace,
    evaluate: Callable[[np.ndarray], TrialOutcome],
    rng: np.random.Generator,
    config: HillClimbConfig = HillClimbConfig(),
    on_trial: Callable[[Trial], None] | None = None,
    start: np.ndarray | None = None,
) -> ClimbResult:
    """The paper's Algorithm 2: trials until one succeeds or the budget is spent, each new candidate the best point
    so far plus Gaussian noise, candidates outside the constraints re-drawn (they are not trials).

    Args:
        space: the parameter space (its bounds, its membership test, its sampler).
        evaluate: one trial at a point: its outcome (distance walked, success).
        rng: the attempt's random stream.
        config: the budget, the noise and the restarts.
        on_trial: called after every trial.
        start: the first trial's point (e.g. the best learned on another robot); None: a uniform feasible point.

    Returns:
        The best point found, its distance, whether it succeeded, and every trial.
    """
    sigma = config.noise_frac * (np.asarray(space.upper) - np.asarray(space.lower))
    candidate, redraws = (space.sample_feasible(rng) if start is None else np.asarray(start, dtype=float)), 0
    # The climb perturbs the best of the current climb; a restart begins a new climb, while the
    # attempt keeps reporting the best point of all its climbs.
    climb_best: np.ndarray | None = None
    climb_distance = 0.0
    since_improvement, restarts = 0, 0
    log = TrialLog(on_trial)
    for _ in range(config.max_trials):
        outcome = evaluate(candidate)
        if climb_best is None or outcome.distance_m > climb_distance:
            climb_best, climb_distance, since_improvement = candidate, outcome.distance_m, 0
        else:
            since_improvement += 1
        log.add(candidate, outcome, redraws)
        if outcome.success:
            break
        if config.restart_after is not None and since_improvement >= config.restart_after:
            candidate, redraws = space.sample_feasible(rng), 0
            climb_best, since_improvement, restarts = None, 0, restarts + 1
            continue
        candidate, redraws = _perturb(space, climb_best, sigma, rng, config.max_redraws)
    return log.result(restarts)
