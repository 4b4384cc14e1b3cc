"""The learner's search space: free parameters, an affine map to all parameters, exact feasibility.

Equalities in the plan (θ_Ankle = θ_Knee − θ_Hip) make some parameters functions of others. Gaussian
elimination (exact, over rationals) pivots on existential variables first (sensors, initial values) and
otherwise on the *latest* parameter, so the dependent one is the one set last; the parameters left are
free and learned. The inequalities, after substitution, are projected onto the free parameters by
Fourier–Motzkin elimination of the remaining existential variables, which makes :meth:`is_feasible` one
vectorised matrix test. (If the projection would grow too large, the residual existential variables are
kept and each candidate that passes the cheap test gets a HiGHS feasibility LP instead.)"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from scipy.optimize import linprog

from planlearn.errors import PlanlearnError
from planlearn.gait.language.expr import LinearExpr, Literal, Term
from planlearn.gait.planning.solvers import PARAMETER_KINDS, Interval, Variable, lp_row

MAX_PROJECTED_ROWS = 5000
_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class ParameterSpace:
    """The learner's space: the free parameters, an affine map to every plan parameter, exact membership.

    ``A_ub x <= b_ub``, ``A_eq x = b_eq`` is the whole system over ``columns`` (parameters, then sensor and
    initial-value variables), for reference; ``G x <= h`` its projection (plus ``residual`` columns, bounded by
    ``residual_bounds``, only when the projection was abandoned); ``param_bounds`` each of ``names``' global bounds.

    Attributes:
        names: every plan parameter, dependent ones and globals such as ``eps`` included.
        free: the free (learned) parameters, the space's axes.
        lower: each free parameter's least feasible value (the LP bounds).
        upper: each free parameter's greatest feasible value.
        joint_lower: each free parameter's global lower bound (its joint's range).
        joint_upper: each free parameter's global upper bound.
        map_matrix: the affine map to every parameter: ``names``' values are ``map_matrix @ x + map_offset``.
        G: the system's exact projection onto the free parameters: ``x`` is feasible when ``G x <= h``.
        dependent: each dependent parameter as a linear expression of the free ones."""

    names: tuple[str, ...]
    free: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    map_matrix: np.ndarray
    map_offset: np.ndarray
    columns: tuple[str, ...]
    A_ub: np.ndarray
    b_ub: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    G: np.ndarray
    h: np.ndarray
    param_bounds: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # global bounds of names
    residual: tuple[str, ...] = ()
    residual_bounds: tuple[tuple[float, float], ...] = ()
    dependent: Mapping[str, LinearExpr] = field(default_factory=dict)
    pinned: Mapping[str, LinearExpr] = field(default_factory=dict)

    @property
    def dimension(self) -> int:
        """How many free parameters the learner searches."""
        return len(self.free)

    def to_assignment(self, x: np.ndarray) -> dict[str, float]:
        """Every plan parameter's value at a point of the space.

        Args:
            x: the free parameters' values, in ``free`` order.

        Returns:
            Every parameter's value by name, dependent ones and globals such as ``eps`` included."""
        values = self.map_matrix @ np.asarray(x, dtype=float) + self.map_offset
        return {n: float(v) for n, v in zip(self.names, values, strict=True)}

    def from_assignment(self, assignment: Mapping[str, float]) -> np.ndarray:
        """The point of the space an assignment holds.

        Args:
            assignment: parameter values by name (at least the free ones).

        Returns:
            The free parameters' values, in ``free`` order."""
        return np.array([assignment[n] for n in self.free], dtype=float)

    def dependent_expressions(self) -> dict[str, str]:
        """The dependent parameters as text.

        Returns:
            Each dependent parameter's expression in the free ones, by name."""
        return {n: str(e) for n, e in self.dependent.items()}

    def pinned_values(self) -> Mapping[str, LinearExpr]:
        """The existential variables (initial values) the equalities fix.

        Returns:
            Each one's expression in the free parameters, by name."""
        return self.pinned

    @property
    def is_box(self) -> bool:
        """Whether the feasible set is its bounds' box (every inequality bounds one free parameter)."""
        return not self.residual and bool(np.all(np.count_nonzero(self.G, axis=1) <= 1))

    def is_feasible(self, x: np.ndarray) -> bool | np.ndarray:
        """The exact membership test.

        Args:
            x: one point (the free parameters' values) or a batch of them, one per row.

        Returns:
            Whether the point satisfies every constraint (a bool), or each row does (a bool array)."""
        pts = np.atleast_2d(np.asarray(x, dtype=float))
        ok = np.all(pts @ self.G[:, : self.dimension].T <= self.h + _TOL * (1 + np.abs(self.h)), axis=1)
        if self.residual:
            ok = ok & np.array([bool(o) and self._residual_feasible(p) for o, p in zip(ok, pts, strict=True)])
        return bool(ok[0]) if np.ndim(x) == 1 else ok

    def _residual_feasible(self, point: np.ndarray) -> bool:
        g_res = self.G[:, self.dimension :]
        rhs = self.h - self.G[:, : self.dimension] @ point
        res = linprog(
            np.zeros(len(self.residual)), A_ub=g_res, b_ub=rhs + _TOL, bounds=list(self.residual_bounds), method="highs"
        )
        return res.status == 0

    def sample_feasible(self, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
        """Uniform samples of the feasible set: rejection in the LP box, or hit-and-run when acceptance is tiny (a
        ``PlanlearnError`` when the space is too thin for either).

        Args:
            rng: the random generator.
            n: how many points; None: one.

        Returns:
            One point, or ``n`` points one per row."""
        want = 1 if n is None else n
        found: list[np.ndarray] = []
        drawn = 0
        while len(found) < want and drawn < 50_000:
            batch = rng.uniform(self.lower, self.upper, size=(512, self.dimension))
            drawn += len(batch)
            found.extend(batch[self.is_feasible(batch)])
            if drawn >= 5_000 and len(found) < 1e-3 * drawn:
                break  # acceptance too small for rejection
        if len(found) < want:
            found = list(self._hit_and_run(rng, want))
        out = np.array(found[:want])
        return out[0] if n is None else out

    def _hit_and_run(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.residual:
            raise PlanlearnError("the constrained space is too thin to sample (and has no exact projection)")
        g, h = self.G, self.h
        norms = np.linalg.norm(g, axis=1)
        d = self.dimension
        # Chebyshev centre: the deepest interior point, a start away from every face.
        res = linprog(
            np.r_[np.zeros(d), -1.0],
            A_ub=np.c_[g, norms],
            b_ub=h,
            bounds=[*zip(self.lower, self.upper, strict=True), (0, None)],
            method="highs",
        )
        if res.status != 0:
            raise PlanlearnError("cannot find an interior point of the constrained parameter space")
        x = res.x[:d]
        out = []
        burn, thin = 50 * d, 5 * d
        for step in range(burn + thin * n):
            direction = rng.standard_normal(d)
            direction /= np.linalg.norm(direction)
            gd, slack = g @ direction, h - g @ x
            with np.errstate(divide="ignore"):
                t = slack / gd
            hi = np.min(t[gd > 1e-12], initial=np.inf)
            lo = np.max(t[gd < -1e-12], initial=-np.inf)
            x = x + rng.uniform(lo, hi) * direction
            if step >= burn and (step - burn) % thin == thin - 1:
                out.append(x.copy())
        return np.array(out)

    def volume_fraction(self, n_samples: int, rng: np.random.Generator) -> tuple[float, float]:
        """The share of the joint-limit box of the free parameters that is feasible, with its standard error.

        Sampled in the LP box, scaled by its exact ratio to the joint-limit box (far more precise than sampling that).

        Args:
            n_samples: points drawn.
            rng: the random generator.

        Returns:
            The fraction and its standard error."""
        width, joint = self.upper - self.lower, self.joint_upper - self.joint_lower
        ratio = float(np.prod(np.where(joint > 0, width / np.where(joint > 0, joint, 1), 1.0)))
        hits = 0
        for start in range(0, n_samples, 100_000):
            m = min(100_000, n_samples - start)
            hits += int(np.sum(self.is_feasible(rng.uniform(self.lower, self.upper, size=(m, self.dimension)))))
        p = hits / n_samples
        return ratio * p, ratio * float(np.sqrt(p * (1 - p) / n_samples))

    def box_space(self) -> ParameterSpace:
        """The unconstrained ablation: every plan parameter independent within its global bounds.

        Returns:
            The box space of every plan parameter."""
        k = len(self.names)
        jl, ju = self.param_bounds[:, 0].copy(), self.param_bounds[:, 1].copy()
        g, h = np.r_[np.eye(k), -np.eye(k)], np.r_[ju, -jl]
        return ParameterSpace(
            self.names,
            self.names,
            jl,
            ju,
            jl,
            ju,
            np.eye(k),
            np.zeros(k),
            self.names,
            g,
            h,
            np.zeros((0, k)),
            np.zeros(0),
            g,
            h,
            param_bounds=self.param_bounds,
        )


def _sorted_vars(variables: tuple[Variable, ...]) -> tuple[list[Variable], list[Variable]]:
    params = [v for v in variables if v.kind in PARAMETER_KINDS]
    return params, [v for v in variables if v.kind not in PARAMETER_KINDS]


def _eliminate_equalities(
    eqs: list[Literal], order: dict[str, int], aux: set[str], ties: Collection[Literal]
) -> dict[Term, LinearExpr]:
    """Solve the equalities for one variable each; returns {variable: expression in the others}.

    The pivot is an existential variable if there is one, else the latest parameter, except in a prefix
    tie (prefix parameter = loop parameter), where the prefix's one becomes the dependent one."""
    subst: dict[Term, LinearExpr] = {}
    for lit in eqs:
        e = lit.expr.substitute(subst)
        if e.is_constant:
            if e.constant != 0:  # pragma: no cover - the LP reports infeasibility first
                raise PlanlearnError("the plan's equalities are inconsistent")
            continue
        names = [t for t, _ in e.terms]
        pool = [t for t in names if t.functor in aux] or names
        latest = max if lit not in ties else min
        pivot = latest(pool, key=lambda t: order[t.functor])
        coef = e.coefficients[pivot]
        value = (e - LinearExpr.var(pivot) * coef) * (-1 / coef)
        subst = {t: v.substitute({pivot: value}) for t, v in subst.items()}
        subst[pivot] = value
    return subst


def _fm_eliminate(g: np.ndarray, h: np.ndarray, col: int) -> tuple[np.ndarray, np.ndarray]:
    """Fourier–Motzkin: remove column ``col`` from ``g x <= h`` (exact over the reals)."""
    pos, neg = g[:, col] > _TOL, g[:, col] < -_TOL
    zero = ~(pos | neg)
    rows, rhs = [g[zero]], [h[zero]]
    for i in np.flatnonzero(pos):
        for j in np.flatnonzero(neg):
            a, b = -g[j, col], g[i, col]
            rows.append((a * g[i] + b * g[j])[None, :])
            rhs.append(np.array([a * h[i] + b * h[j]]))
    g2, h2 = np.vstack(rows), np.concatenate(rhs)
    g2[:, col] = 0.0
    return _dedupe(g2, h2)


def _dedupe(g: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    scale = np.max(np.abs(g), axis=1)
    trivial = scale <= _TOL
    if np.any(h[trivial] < -1e-7):
        raise PlanlearnError("the projected constraints are infeasible")
    g, h, scale = g[~trivial], h[~trivial], scale[~trivial]
    g, h = g / scale[:, None], h / scale
    # Of rows with the same left-hand side only the tightest matters.
    keys = np.round(g, 10)
    order = np.lexsort((h, *keys.T[::-1]))
    g, h, keys = g[order], h[order], keys[order]
    first = np.r_[True, np.any(keys[1:] != keys[:-1], axis=1)]
    return g[first], h[first]


def build_space(
    variables: tuple[Variable, ...],
    rows: list[Literal],
    margin: float,
    bounds: Mapping[str, Interval],
    ties: Collection[Literal] = (),
) -> ParameterSpace:
    """The parameter space of a solved plan (rows over variable terms, bounds from the LP)."""
    params, aux = _sorted_vars(variables)
    columns = [v.name for v in params + aux]
    order = {name: i for i, name in enumerate(columns)}
    aux_names = {v.name for v in aux}
    subst = _eliminate_equalities([lit for lit in rows if lit.op == "="], order, aux_names, ties)
    dependent = {t.functor: e for t, e in subst.items() if t.functor not in aux_names}
    free = [v.name for v in params if v.name not in dependent]
    residual = [v.name for v in aux if Term(v.name) not in subst]
    index = {name: i for i, name in enumerate(free + residual)}

    inequalities = [(lit.expr, lit.strict) for lit in rows if lit.op != "="]
    for v in variables:
        x = LinearExpr.var(Term(v.name))
        inequalities += [(x - Fraction(repr(v.lower)), False), (Fraction(repr(v.upper)) - x, False)]
    g = np.zeros((len(inequalities), len(index)))
    h = np.zeros(len(inequalities))
    for r, (expr, strict) in enumerate(inequalities):
        e = expr.substitute(subst)  # e >= margin (strict) or e >= 0  ⇔  -coef·x <= const - margin
        for t, c in e.terms:
            g[r, index[t.functor]] = -float(c)
        h[r] = float(e.constant) - (margin if strict else 0.0)
    g, h = _dedupe(g, h)
    done = []
    for name in sorted(residual, key=lambda n: _fm_cost(g, index[n])):
        g2, h2 = _fm_eliminate(g, h, index[name])
        if len(g2) > MAX_PROJECTED_ROWS:
            break
        g, h = g2, h2
        done.append(name)
    keep = [index[n] for n in free] + [index[n] for n in residual if n not in done]
    left = tuple(n for n in residual if n not in done)
    g = g[:, keep]
    a_ub, b_ub, a_eq, b_eq = _full_system(variables, rows, columns, margin)
    return ParameterSpace(
        names=tuple(v.name for v in params),
        free=tuple(free),
        lower=np.array([bounds[n].lower for n in free]),
        upper=np.array([bounds[n].upper for n in free]),
        joint_lower=np.array([v.lower for v in params if v.name in free]),
        joint_upper=np.array([v.upper for v in params if v.name in free]),
        map_matrix=_map_matrix(params, free, dependent),
        map_offset=np.array([float(dependent[v.name].constant) if v.name in dependent else 0.0 for v in params]),
        columns=tuple(columns),
        A_ub=a_ub,
        b_ub=b_ub,
        A_eq=a_eq,
        b_eq=b_eq,
        G=g,
        h=h,
        param_bounds=np.array([[v.lower, v.upper] for v in params]).reshape(-1, 2),
        residual=left,
        residual_bounds=tuple((bounds[n].lower, bounds[n].upper) for n in left),
        dependent=dependent,
        pinned={
            t.functor: e
            for t, e in subst.items()
            if t.functor in aux_names and not any(s.functor in aux_names for s in e.symbols)
        },
    )


def _fm_cost(g: np.ndarray, col: int) -> int:
    return int(np.sum(g[:, col] > _TOL)) * int(np.sum(g[:, col] < -_TOL))


def _map_matrix(params: list[Variable], free: list[str], dependent: Mapping[str, LinearExpr]) -> np.ndarray:
    col = {n: i for i, n in enumerate(free)}
    m = np.zeros((len(params), len(free)))
    for r, v in enumerate(params):
        if v.name in col:
            m[r, col[v.name]] = 1.0
        else:
            for t, c in dependent[v.name].terms:
                m[r, col[t.functor]] = float(c)
    return m


def _full_system(
    variables: tuple[Variable, ...], rows: list[Literal], columns: list[str], margin: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The whole system as dense LP matrices over ``columns``, global bounds appended as rows."""
    index = {n: i for i, n in enumerate(columns)}
    ub: list[tuple[np.ndarray, float]] = []
    eq: list[tuple[np.ndarray, float]] = []
    for lit in rows:
        a, b, is_eq = lp_row(lit, index, len(columns), margin)
        (eq if is_eq else ub).append((a, b))
    by_name = {v.name: v for v in variables}
    eye = np.eye(len(columns))
    ub += [(eye[i], by_name[n].upper) for i, n in enumerate(columns)]
    ub += [(-eye[i], -by_name[n].lower) for i, n in enumerate(columns)]
    a_ub = np.array([a for a, _ in ub]).reshape(-1, len(columns))
    a_eq = np.array([a for a, _ in eq]).reshape(-1, len(columns))
    return a_ub, np.array([b for _, b in ub]), a_eq, np.array([b for _, b in eq])
