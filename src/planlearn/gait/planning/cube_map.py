"""The constrained space as a unit cube: every point of ``[0, 1]^d`` names one feasible point, and back.

A learner that knows only boxes (a Gaussian process over a box, say) can then search the plan-constrained polytope
without ever proposing an infeasible point: coordinate ``k`` of the cube picks ``x_k`` between the least and the
greatest value the polytope allows once ``x_1 … x_{k-1}`` are fixed (two small HiGHS LPs, the later coordinates
and any residual variables free). This is the sequential (Knothe–Rosenblatt-like) map: continuous, onto, and one to
one on the interior, so a model over the cube is a model over the polytope. Rejection in the bounding box would
instead show a model-based learner points it may not have, and a model told nothing about them proposes them again.

``margin`` keeps each coordinate that fraction of its range inside its interval, so a proposal on the cube's face is
near the polytope's face but not on it (where the plan's strict inequalities hold only by their margin).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from planlearn.errors import PlanlearnError
from planlearn.gait.planning.parameter_space import ParameterSpace

DEFAULT_MARGIN = 1e-3


class CubeMap:
    """The map between the unit cube and a :class:`ParameterSpace`'s feasible set."""

    def __init__(self, space: ParameterSpace, margin: float = DEFAULT_MARGIN) -> None:
        if not 0.0 <= margin < 0.5:
            raise ValueError(f"margin must be in [0, 0.5), got {margin}")
        self.space, self.margin = space, margin
        self.dimension = space.dimension
        self._g = np.asarray(space.G, float)
        self._h = np.asarray(space.h, float)
        free_bounds = list(zip(np.asarray(space.lower, float), np.asarray(space.upper, float), strict=True))
        self._bounds = free_bounds + [tuple(b) for b in space.residual_bounds]

    def interval(self, prefix: np.ndarray) -> tuple[float, float]:
        """The least and greatest feasible value of the next coordinate once ``prefix`` is fixed."""
        k = len(prefix)
        rhs = self._h - self._g[:, :k] @ prefix
        rest = self._g[:, k:]
        c = np.zeros(rest.shape[1])
        ends = []
        for sign in (1.0, -1.0):
            c[0] = sign
            res = linprog(c, A_ub=rest, b_ub=rhs, bounds=self._bounds[k:], method="highs")
            if res.status != 0:
                raise PlanlearnError(f"no feasible value for free parameter {k + 1} ({self.space.free[k]})")
            ends.append(float(res.x[0]))
        lo, hi = ends
        return lo, max(lo, hi)

    def point(self, u: np.ndarray) -> np.ndarray:
        """The feasible point that cube point ``u`` names."""
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        if u.shape != (self.dimension,):
            raise ValueError(f"a cube point has {self.dimension} coordinates, got shape {u.shape}")
        x = np.zeros(self.dimension)
        for k in range(self.dimension):
            lo, hi = self.interval(x[:k])
            x[k] = lo + (self.margin + (1.0 - 2.0 * self.margin) * u[k]) * (hi - lo)
        return x

    def cube(self, x: np.ndarray) -> np.ndarray:
        """The cube point of feasible point ``x`` (``point(cube(x)) == x`` within the margin's squeeze)."""
        x = np.asarray(x, float)
        if x.shape != (self.dimension,):
            raise ValueError(f"a point of this space has {self.dimension} coordinates, got shape {x.shape}")
        u = np.zeros(self.dimension)
        for k in range(self.dimension):
            lo, hi = self.interval(x[:k])
            t = 0.5 if hi - lo <= 0 else (x[k] - lo) / (hi - lo)
            u[k] = (t - self.margin) / (1.0 - 2.0 * self.margin)
        return np.clip(u, 0.0, 1.0)
