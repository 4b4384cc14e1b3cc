"""The two real solvers behind the gait system, and the translation of literals into their languages.

* z3 (real arithmetic): :func:`z3_literal` for the planner's entailment checks, :func:`unsat_core` for a minimal
  set of conflicting constraints when a plan is infeasible.
* HiGHS (its own ``highspy`` bindings): :func:`lp_row` turns a literal into a row of ``a @ x <= b`` (or ``== b``), and
  :class:`BoundsPropagator` keeps exact LP bounds on every variable as constraints arrive state by state.

Strict inequalities ``e > 0`` become ``e >= margin`` in an LP, and in z3 when a margin is given, so both solvers
decide the same closed system.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import highspy
import numpy as np
import z3
from highspy._core import _Highs  # the bare binding: highspy.Highs prints a banner when built

from planlearn.errors import PlanlearnError
from planlearn.gait.language.expr import LinearExpr, Literal, Term

PARAMETER_KINDS = ("global", "set", "rate")  # learned; "sensor" and "init" variables are existential


@dataclass(frozen=True)
class Interval:
    lower: float
    upper: float

    def __str__(self) -> str:
        return f"[{self.lower + 0.0:.6g}, {self.upper + 0.0:.6g}]"  # + 0.0: no "-0"


@dataclass(frozen=True)
class Variable:
    """A solver variable; ``kind`` is global, set, rate (learned parameters), sensor or init."""

    name: str
    kind: str
    lower: float
    upper: float
    origin: str


# ---- z3 --------------------------------------------------------------------------------------------------------
def z3_expr(expr: LinearExpr, var: Callable[[Term], z3.ArithRef]) -> z3.ArithRef:
    """The z3 real-arithmetic term for ``expr``; ``var`` gives each term's z3 variable."""
    parts = [z3.Q(c.numerator, c.denominator) * var(t) for t, c in expr.terms]
    return z3.Sum([*parts, z3.Q(expr.constant.numerator, expr.constant.denominator)])


def z3_literal(lit: Literal, var: Callable[[Term], z3.ArithRef], margin: float | None = None) -> z3.BoolRef:
    """``lit`` as a z3 constraint; with ``margin`` a strict ``e > 0`` becomes ``e >= margin`` (as in the LP)."""
    e = z3_expr(lit.expr, var)
    if lit.op == "=":
        return e == 0
    if lit.op == ">=":
        return e >= 0
    return e > 0 if margin is None else e >= z3.RealVal(repr(margin))


# What z3 answers when SIGINT arrives during a check: its arithmetic solver says "canceled", its SAT core the other.
_INTERRUPTED = ("canceled", "interrupted from keyboard")


def check(solver: z3.Solver, *assumptions: z3.BoolRef) -> z3.CheckSatResult:
    """``solver.check(*assumptions)``, sat or unsat. z3 takes a Ctrl-C that arrives while it solves (it answers
    "unknown", canceled): that is the user's interrupt, raised as one; any other unknown is an error (linear real
    arithmetic is decidable, so it should not happen)."""
    result = solver.check(*assumptions)
    if result == z3.unknown:
        reason = solver.reason_unknown()
        if reason in _INTERRUPTED:
            raise KeyboardInterrupt
        raise PlanlearnError(f"z3 could not decide a query: {reason}")
    return result


def unsat_core(literals: Sequence[Literal], variables: Sequence[Variable], margin: float) -> list[int]:
    """Indices of a minimal subset of ``literals`` that is infeasible with every variable's global bounds (all
    of them if z3 finds the whole set satisfiable)."""
    real = {v.name: z3.Real(v.name) for v in variables}
    solver = z3.Solver()
    for v in variables:
        x = real[v.name]
        solver.add(x >= z3.RealVal(repr(v.lower)), x <= z3.RealVal(repr(v.upper)))
    flags = [z3.Bool(f"row{i}") for i in range(len(literals))]
    for flag, lit in zip(flags, literals, strict=True):
        solver.add(z3.Implies(flag, z3_literal(lit, lambda t: real[t.functor], margin)))
    if check(solver, *flags) != z3.unsat:  # pragma: no cover - the LP said infeasible
        return list(range(len(literals)))
    core = [f for f in flags if any(z3.eq(f, g) for g in solver.unsat_core())]
    for f in list(core):  # deletion pass: z3's core need not be minimal
        trial = [g for g in core if not z3.eq(g, f)]
        if check(solver, *trial) == z3.unsat:
            core = trial
    index = {str(f): i for i, f in enumerate(flags)}
    return [index[str(f)] for f in core]


# ---- linear programming ----------------------------------------------------------------------------------------
def lp_row(lit: Literal, column: Mapping[str, int], n: int, margin: float) -> tuple[np.ndarray, float, bool]:
    """``(a, b, is_equality)`` with ``a @ x <= b`` (or ``== b``) for a literal over variable terms."""
    a = np.zeros(n)
    for t, c in lit.expr.terms:
        a[column[t.functor]] = float(c)
    const = float(lit.expr.constant)
    if lit.op == "=":
        return a, -const, True
    # e = a·x + const >= m  ⇔  -a·x <= const - m
    return -a, const - (margin if lit.strict else 0.0), False


class InfeasibleError(PlanlearnError):
    """The constraints added so far have no solution within the variables' bounds."""


class BoundsPropagator:
    """Adds constraints a batch at a time and keeps exact LP bounds (HiGHS) on every variable seen so far.

    Variables that no constraint links are independent, so only the connected components a batch touches are
    re-solved (over their own rows): the bounds are the same as re-solving everything. A literal already in force
    is not added twice.
    """

    def __init__(self, variables: Sequence[Variable], margin: float) -> None:
        self.var = {v.name: v for v in variables}
        self.margin = margin
        self.rows: list[Literal] = []
        self._seen_rows: set[Literal] = set()
        self.parent: dict[str, str] = {}
        self.bounds: dict[str, Interval] = {}

    def _find(self, name: str) -> str:
        while self.parent[name] != name:
            self.parent[name] = self.parent[self.parent[name]]
            name = self.parent[name]
        return name

    def add(self, new_vars: Sequence[str], literals: Sequence[Literal]) -> Mapping[str, Interval]:
        """Declare ``new_vars``, add the literals not yet in force, re-solve what they touch; the bounds after.
        Raises :class:`InfeasibleError` when the system has become infeasible."""
        for name in new_vars:
            v = self.var[name]
            self.parent[name] = name
            self.bounds[name] = Interval(v.lower, v.upper)
        touched: set[str] = set()
        for lit in literals:
            if lit in self._seen_rows:
                continue  # the same constraint over the same variables, already in force
            self._seen_rows.add(lit)
            self.rows.append(lit)
            names = [t.functor for t in lit.symbols]
            for other in names[1:]:
                self.parent[self._find(other)] = self._find(names[0])
            touched.add(names[0])
        for root in {self._find(n) for n in touched}:
            self._solve_component(root)
        return self.snapshot()

    def snapshot(self) -> Mapping[str, Interval]:
        return dict(self.bounds)  # a copy: later batches must not change this one's bounds

    def declared(self) -> list[Variable]:
        return [self.var[n] for n in self.parent]

    def _solve_component(self, root: str) -> None:
        names = [n for n in self.parent if self._find(n) == root]
        column = {n: i for i, n in enumerate(names)}
        rows = [lit for lit in self.rows if self._find(next(iter(lit.symbols)).functor) == root]
        ub: list[tuple[np.ndarray, float]] = []
        eq: list[tuple[np.ndarray, float]] = []
        for lit in rows:
            a, b, is_eq = lp_row(lit, column, len(names), self.margin)
            (eq if is_eq else ub).append((a, b))
        lp = _lp_model([(self.var[n].lower, self.var[n].upper) for n in names], ub, eq)
        for i, name in enumerate(names):
            lo_hi = []
            for sign in (1.0, -1.0):
                cost = np.zeros(len(names))
                cost[i] = sign
                lp.changeColsCost(len(names), np.arange(len(names), dtype=np.int32), cost)
                lp.run()
                status = lp.getModelStatus()
                if status == highspy.HighsModelStatus.kInfeasible:
                    raise InfeasibleError(f"the constraints on {name} are infeasible")
                if status != highspy.HighsModelStatus.kOptimal:  # pragma: no cover - bounded by the global bounds
                    raise PlanlearnError(f"the LP solver failed on {name}: {lp.modelStatusToString(status)}")
                lo_hi.append(sign * lp.getInfo().objective_function_value)
            self.bounds[name] = Interval(lo_hi[0], lo_hi[1])


def _lp_model(bounds: Sequence[tuple[float, float]], ub: Sequence[tuple[np.ndarray, float]],
              eq: Sequence[tuple[np.ndarray, float]]) -> _Highs:  # fmt: skip
    """One HiGHS model of a component's rows, re-solved for each variable's minimum and maximum: only the objective
    changes, so each solve starts from the last basis (many times faster than a fresh ``linprog`` per bound, and the
    same bounds to within rounding)."""
    lp = _Highs()
    lp.setOptionValue("output_flag", False)
    lp.addVars(len(bounds), np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds]))
    rows = [(a, -np.inf, b) for a, b in ub] + [(a, b, b) for a, b in eq]
    if rows:
        starts: list[int] = []
        index: list[int] = []
        value: list[float] = []
        for a, _, _ in rows:
            starts.append(len(index))
            nonzero = np.flatnonzero(a)
            index.extend(nonzero)
            value.extend(a[nonzero])
        lp.addRows(len(rows), np.array([r[1] for r in rows]), np.array([r[2] for r in rows]), len(index),
                   np.array(starts, dtype=np.int32), np.array(index, dtype=np.int32), np.array(value))  # fmt: skip
    return lp
