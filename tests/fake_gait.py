"""A cheap stand-in for a gait attempt's space and trial: the tests of the learners' and the comparison's
bookkeeping run it instead of the plan controller on the biped (no physics, milliseconds per attempt)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import cast

import numpy as np

from planlearn.gait.learning.compare import TrialSetup
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.problem import GaitProblem
from planlearn.gait.planning.parameter_space import ParameterSpace

GOAL = np.array([0.5, 0.3, 0.1])


class Ball:
    """Feasible region: the unit ball inside the box [-1, 1]^3 (about half of the box, like the constrained space)."""

    lower = np.array([-1.0, -1.0, -1.0])
    upper = np.array([1.0, 1.0, 1.0])

    def is_feasible(self, x: np.ndarray) -> bool:
        return bool(np.all(x >= self.lower) and np.all(x <= self.upper) and x @ x <= 1.0)

    def sample_feasible(self, rng: np.random.Generator) -> np.ndarray:
        while True:
            x = rng.uniform(self.lower, self.upper)
            if x @ x <= 1.0:
                return x

    def to_assignment(self, x: np.ndarray) -> dict[str, float]:
        return {f"p{i}": float(v) for i, v in enumerate(x)}


def peak(target: float = 0.9, goal: np.ndarray = GOAL):
    """A trial that "walks" 1 − the distance to ``goal``; success at ``target``."""

    def evaluate(x: np.ndarray) -> TrialOutcome:
        d = float(1.0 - np.linalg.norm(np.asarray(x) - goal))
        return TrialOutcome(d, d >= target, "target" if d >= target else "fall")

    return evaluate


# Given as the problem where the stand-in trial runs, so that nothing is planned (it needs no plan).
NO_PROBLEM = cast(GaitProblem, SimpleNamespace())


def fake_setup(space_name: str, seed: int, gait: GaitConfig, gait_problem: GaitProblem | None = None) -> TrialSetup:
    """``compare.trial_setup``'s stand-in: the ball for every space (the box a little harder to solve)."""
    del seed, gait, gait_problem
    return TrialSetup(Ball(), peak(0.9 if space_name == "constrained" else 0.97), (1.0, 1.0))


def polytope(g: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> ParameterSpace:
    """A space whose free parameters are all its parameters, feasible where ``g x <= h`` within the bounds."""
    k = len(lower)
    names = tuple(f"p{i}" for i in range(k))
    g = np.r_[g, np.eye(k), -np.eye(k)]
    h = np.r_[h, upper, -lower]
    return ParameterSpace(
        names, names, lower, upper, lower, upper, np.eye(k), np.zeros(k), names,
        g, h, np.zeros((0, k)), np.zeros(0), g, h, param_bounds=np.c_[lower, upper],
    )  # fmt: skip
