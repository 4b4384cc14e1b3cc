"""Constraint solving over a looping plan (§4.2): from qualitative states to bounds on parameters.

Every ``set`` of every action instance gets its own parameter (``3:LiftLeg(Right,Left).theta(Knee.x,
Right)``), every ``rate`` line a rate parameter per set command it names; global parameters (``eps``) are
shared; each state has its own sensor variables (``Force(Left)@4``, existential, not learned) and the
initial state's quantities are ``init.`` variables fixed by the initial literals. In state k a quantity
stands for the parameter of the last instance that set it (frame axiom). The loop repeats with the same
parameters, so the system covers prefix + loop + loop again: the second pass maps quantities not yet set
in it to the first pass's parameters, which is where the wrap-around constraints come from.

The system is solved state by state as the paper does with ECLiPSe, but with linear programming (HiGHS):
after adding state k, every variable seen so far gets its exact min and max. Strict inequalities ``e > 0``
become ``e >= margin``. An infeasible plan raises a :class:`PlanlearnError` listing a minimal unsat core.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import TYPE_CHECKING

from planlearn.errors import PlanlearnError
from planlearn.gait.language.expr import LinearExpr, Literal, Term
from planlearn.gait.planning.parameter_space import ParameterSpace, build_space
from planlearn.gait.planning.solvers import (
    PARAMETER_KINDS,
    BoundsPropagator,
    InfeasibleError,
    Interval,
    Variable,
    unsat_core,
)

if TYPE_CHECKING:
    from planlearn.gait.language.domain import Domain
    from planlearn.gait.planning.planner import GroundAction, LoopPlan


@dataclass(frozen=True)
class Constraint:
    """One literal of one state, rewritten over solver variables, with where it came from."""

    literal: Literal
    state: int
    source: str

    def __str__(self) -> str:
        return f"{self.literal}    [{self.source}]"


@dataclass(frozen=True)
class StateConstraints:
    """Unrolled state ``index`` (``plan_state`` in the plan) and the bounds after propagating it."""

    index: int
    plan_state: int
    phase: str  # "initial", "prefix", "loop" (first pass) or "repeat" (second pass)
    after: str  # the action instance that led here ("" for the initial state)
    constraints: tuple[Constraint, ...]
    bounds: Mapping[str, Interval] = field(compare=False)

    @property
    def title(self) -> str:
        head = f"state {self.index} (= plan state s{self.plan_state}"
        return head + (f", after {self.after}, {self.phase})" if self.after else ", initial)")


@dataclass(frozen=True)
class StepInfo:
    """What the plan controller needs for one action instance at one position of the unrolled plan.

    ``precondition`` is the action's precondition rewritten over sensor terms (``Force(Right)``), global
    parameters (``eps``) and parameter variables (the value each quantity holds at that point), so it can
    be evaluated against measured sensors with :meth:`gate_holds`. ``phase`` "repeat" applies to every
    loop pass after the first.
    """

    position: int
    phase: str
    action: GroundAction
    precondition: tuple[Literal, ...]
    sensor_terms: frozenset[Term]

    @property
    def sensor_gates(self) -> tuple[Literal, ...]:
        """The precondition literals that mention a sensor: the conditions to wait for at run time."""
        return tuple(lit for lit in self.precondition if lit.symbols & self.sensor_terms)

    def gate_holds(
        self, sensors: Mapping[Term | str, float], assignment: Mapping[str, float], tolerance: float = 0.0
    ) -> bool:
        """Do the measured ``sensors`` (keyed by term or its name, "Force(Left)") satisfy the gates?"""
        named = {**assignment, **{str(k): float(v) for k, v in sensors.items()}}
        return all(lit.holds({t: named[str(t)] for t in lit.symbols}, tolerance) for lit in self.sensor_gates)


@dataclass(frozen=True, eq=False)
class PlanConstraints:
    """The plan's constraint system, its state-by-state bounds and the learner's parameter space (``solve_plan``)."""

    domain_path: str
    """The domain file."""
    plan: LoopPlan
    """The looping plan the system is of."""
    margin: float
    """How far a strict inequality ``e > 0`` is kept from equality (``e >= margin``)."""
    variables: tuple[Variable, ...]
    """Every solver variable: parameters, sensors, initial quantities."""
    states: tuple[StateConstraints, ...]
    """Each unrolled state's constraints and the bounds after adding it."""
    final_bounds: Mapping[str, Interval]
    """Every variable's bounds once all the states are added, by name."""
    space: ParameterSpace
    """The learner's space: the free parameters, the dependent ones, the membership test."""
    steps: tuple[StepInfo, ...]
    """What the plan controller needs for each action instance of the unrolled plan."""

    @property
    def parameters(self) -> tuple[Variable, ...]:
        """The plan's parameters (the ``set`` and ``rate`` parameters and the global ones), in order."""
        return tuple(v for v in self.variables if v.kind in PARAMETER_KINDS)

    def steps_for(self, phase: str) -> tuple[StepInfo, ...]:
        """The steps of one part of the unrolled plan.

        Args:
            phase: ``"prefix"``, ``"loop"`` (the first pass) or ``"repeat"`` (later passes).

        Returns:
            Its steps, in order.
        """
        return tuple(s for s in self.steps if s.phase == phase)

    def format(self) -> str:
        """The system as text (``planlearn gait plan`` prints it after the plan).

        Returns:
            Each state's constraints and bounds, then every parameter's final bounds, free or dependent.
        """
        lines = [f"Constraints of the plan for {self.domain_path} (strict inequalities: margin {self.margin:g})"]
        for st in self.states:
            lines.append(st.title)
            lines += [f"    {c}" for c in st.constraints]
            names = sorted({t.functor for c in st.constraints for t in c.literal.symbols})
            lines += [f"      {n} in {st.bounds[n]}" for n in names]
        lines.append(f"Parameter bounds ({len(self.space.free)} free, learned):")
        dependent = self.space.dependent_expressions()
        for v in self.parameters:
            note = "free" if v.name in self.space.free else f"= {dependent[v.name]}"
            lines.append(f"  {v.name} in {self.final_bounds[v.name]}  ({note})")
        return "\n".join(lines)


def solve_plan(
    domain: Domain, plan: LoopPlan, margin: float = 1e-3, tie_prefix: bool = False, symmetric: bool = False
) -> PlanConstraints:
    """Build the plan's constraint system and solve it state by state (see the module docstring).

    Args:
        domain: the action domain.
        plan: a looping plan of it (``find_loop_plan``).
        margin: strict inequalities ``e > 0`` become ``e >= margin``.
        tie_prefix: the prefix, when it is the loop's tail (the run-up into the loop), reuses the parameters of
            its twin instances in the loop: fewer parameters to learn, one step shape throughout.
        symmetric: a loop instance whose mirror image (every two-member type's constants swapped, e.g.
            LiftLeg(Left,Right) for LiftLeg(Right,Left)) comes earlier in the loop reuses its parameters: the robot
            is bilaterally symmetric, so a left step and a right step are one step shape.

    Returns:
        The system, its bounds and the learner's parameter space.

    Raises:
        PlanlearnError: the constraints are infeasible, listing a minimal set of conflicting ones.
    """
    system = _System(domain, plan, tie_prefix, symmetric)
    propagator = BoundsPropagator(system.variables, margin)
    origin: dict[Literal, Constraint] = {}  # the first constraint behind each row, for an infeasibility report
    states = []
    for state, new_variables in zip(system.states, system.new_variables, strict=True):
        for c in state.constraints:
            if c.literal.truth is False:  # pragma: no cover - mappings never make a literal constant
                raise PlanlearnError(f"{domain.path}: state {c.state} requires {c.source}, which is false")
            origin.setdefault(c.literal, c)
        try:
            bounds = propagator.add(new_variables, [c.literal for c in state.constraints])
        except InfeasibleError:
            raise _infeasible(domain.path, propagator, origin, margin, state.index) from None
        except PlanlearnError as exc:  # pragma: no cover - the LP is bounded by the global bounds
            raise PlanlearnError(f"{domain.path}: {exc}") from None
        states.append(replace(state, bounds=bounds))
    final = propagator.snapshot()
    space = build_space(system.variables, propagator.rows, margin, final, system.ties)
    steps = system.steps(space.pinned_values())
    return PlanConstraints(domain.path, plan, margin, system.variables, tuple(states), final, space, steps)


def _infeasible(
    path: str, propagator: BoundsPropagator, origin: Mapping[Literal, Constraint], margin: float, state: int
) -> PlanlearnError:
    rows = propagator.rows
    core = [origin[rows[i]] for i in unsat_core(rows, propagator.declared(), margin)]
    listed = "\n".join(f"  state {c.state}: {c}" for c in core)
    return PlanlearnError(
        f"{path}: the plan's constraints become infeasible at state {state} "
        f"(strict inequalities with margin {margin:g}); these conflict:\n{listed}"
    )


class _System:
    """The unrolled system: prefix, loop, loop again; one quantity→variable mapping per state."""

    def __init__(self, domain: Domain, plan: LoopPlan, tie_prefix: bool = False, symmetric: bool = False) -> None:
        self.domain, self.plan = domain, plan
        self._vars: dict[str, Variable] = {}
        self._new: list[str] = []
        self.twins: dict[int, GroundAction]
        self.ties: set[Literal]
        self.twins, self.ties = self._twins(plan) if tie_prefix else {}, set()
        self.mirrors = self._mirrors(domain, plan) if symmetric else {}
        self.unrolled = [(a, "prefix") for a in plan.prefix] + [(a, "loop") for a in plan.loop]
        self.unrolled += [(a, "repeat") for a in plan.loop]
        self.mappings: list[dict[Term, LinearExpr]] = [{}]
        self.new_variables: list[tuple[str, ...]] = []
        self.states = [self._state(0, self.mappings[0], [])]
        for k, (action, _) in enumerate(self.unrolled, start=1):
            mapping = dict(self.mappings[-1])
            extra = self._apply_sets(action, mapping, k)  # the repeat reuses the same variables
            self.mappings.append(mapping)
            self.states.append(self._state(k, mapping, extra))

    @property
    def variables(self) -> tuple[Variable, ...]:
        return tuple(self._vars.values())

    def _variable(self, name: str, kind: str, bounds: tuple[Fraction | float, Fraction | float], origin: str) -> Term:
        if name not in self._vars:
            self._vars[name] = Variable(name, kind, float(bounds[0]), float(bounds[1]), origin)
            self._new.append(name)
        return Term(name)

    def _apply_sets(self, action: GroundAction, mapping: dict[Term, LinearExpr], k: int) -> list[Constraint]:
        extra = []
        for cmd in action.sets:
            bounds = self.domain.quantity_bounds(cmd.quantity)
            self._variable(cmd.variable, "set", bounds, f"{action.label} sets {cmd.quantity}")
            if cmd.rate_variable is not None:
                rate = self.domain.rate
                assert rate is not None  # the parser requires a rate bound for rate lines
                self._variable(cmd.rate_variable, "rate", (rate.lower, rate.upper), f"{action.label} rate")
            mapping[cmd.target] = cmd.value
            if cmd.value != LinearExpr.var(Term(cmd.variable)):  # an alias: the target has limits too
                lo, hi = self.domain.quantity_bounds(cmd.target)
                for lit in (
                    Literal(cmd.value - LinearExpr.const(lo), ">="),
                    Literal(LinearExpr.const(hi) - cmd.value, ">="),
                ):
                    extra.append(Constraint(lit, k, f"joint limit of {cmd.target}"))
        for lit in action.rate_constraints:
            extra.append(Constraint(lit, k, f"rate constraint of {action.label}"))
        twin = self.twins.get(action.index)
        if twin is not None:
            extra += self._ties(twin, action, k)
        mirror = self.mirrors.get(action.index)
        if mirror is not None and k <= len(self.plan.actions):  # once: the repeat reuses the variables
            extra += self._ties(action, mirror, k, why="symmetry")
        return extra

    @staticmethod
    def _mirrors(domain: Domain, plan: LoopPlan) -> dict[int, GroundAction]:
        """Loop instance index -> the earlier loop instance that is its mirror image."""
        swap: dict[str, str] = {}
        for t in domain.types:
            if len(t.members) == 2:
                swap[t.members[0]], swap[t.members[1]] = t.members[1], t.members[0]
        seen: dict[str, GroundAction] = {}
        out: dict[int, GroundAction] = {}
        for a in plan.loop:
            mirrored = f"{a.name}({','.join(swap.get(x, x) for x in a.args)})"
            if mirrored in seen and mirrored != a.signature:
                out[a.index] = seen[mirrored]
            seen.setdefault(a.signature, a)
        return out

    def _ties(self, twin: GroundAction, action: GroundAction, k: int, why: str = "prefix") -> list[Constraint]:
        out = []
        for mine, theirs in zip(action.sets, twin.sets, strict=True):
            for a, b in ((mine.variable, theirs.variable), (mine.rate_variable, theirs.rate_variable)):
                if a is not None and b is not None:
                    tie = Literal(LinearExpr.var(Term(b)) - LinearExpr.var(Term(a)), "=")
                    self.ties.add(tie)  # the earlier variable becomes the dependent one (parameter_space)
                    out.append(Constraint(tie, k, f"{why} tie: {twin.label} reuses {action.label}'s parameters"))
        return out

    @staticmethod
    def _twins(plan: LoopPlan) -> dict[int, GroundAction]:
        """Loop instance index -> the prefix instance that is its twin (the prefix must be the loop's tail)."""
        n = len(plan.prefix)
        tail = plan.loop[len(plan.loop) - n :] if n <= len(plan.loop) else ()
        if [a.signature for a in plan.prefix] != [a.signature for a in tail]:
            raise PlanlearnError(f"{plan.domain_path}: cannot tie the prefix: it is not the tail of the loop")
        return {loop.index: pre for pre, loop in zip(plan.prefix, tail, strict=True)}

    def _quantity(self, term: Term, mapping: Mapping[Term, LinearExpr]) -> LinearExpr:
        if term in mapping:
            return mapping[term]
        bounds = self.domain.quantity_bounds(term)
        return LinearExpr.var(self._variable(f"init.{term}", "init", bounds, f"initial value of {term}"))

    def rewrite(self, lit: Literal, mapping: Mapping[Term, LinearExpr], state: int | None) -> Literal:
        """``lit`` over variables; sensors become ``Force(..)@state`` (kept as sensor terms if None)."""

        def image(term: Term) -> LinearExpr | Term:
            kind = self.domain.kind_of(term)
            if kind == "quantity":
                return self._quantity(term, mapping)
            bounds = self.domain.quantity_bounds(term)
            if kind == "parameter":
                return self._variable(str(term), "global", bounds, "global parameter")
            if state is None:
                return term
            return self._variable(f"{term}@{state}", "sensor", bounds, f"{term} in state {state}")

        return lit.map_terms(image)

    def _origin(self, lit: Literal, k: int) -> str:
        for j in range(k, 0, -1):
            action, phase = self.unrolled[j - 1]
            if lit in action.add:
                line = next((a.add_location.line for a in self.domain.actions if a.name == action.name), 0)
                where = f" (line {line})" if line else ""
                return f"{lit}, added by {action.label}{where}" + (" (repeat)" if phase == "repeat" else "")
        line = self.domain.initial_location.line
        return f"{lit}, initial state" + (f" (line {line})" if line else "")

    def _state(self, k: int, mapping: dict[Term, LinearExpr], extra: list[Constraint]) -> StateConstraints:
        n, start = len(self.plan.actions), self.plan.loop_start
        plan_state = k if k <= n else start + (k - n)
        constraints = [
            Constraint(self.rewrite(lit, mapping, k), k, self._origin(lit, k))
            for lit in self.plan.states[plan_state].literals
        ]
        constraints += extra
        constraints = [c for c in constraints if c.literal.truth is not True]
        self.new_variables.append(tuple(self._new))  # created for this state, for the propagator
        self._new = []
        action, phase = self.unrolled[k - 1] if k else (None, "initial")
        after = action.label if action is not None else ""
        return StateConstraints(k, plan_state, phase, after, tuple(constraints), {})

    def steps(self, pinned: Mapping[str, LinearExpr]) -> tuple[StepInfo, ...]:
        sensors = frozenset(t for t in self.domain.canonical_terms if self.domain.kind_of(t) == "sensor")
        out = []
        for j, (action, phase) in enumerate(self.unrolled, start=1):
            known = {Term(k): v for k, v in pinned.items()}
            rewritten = (self.rewrite(lit, self.mappings[j - 1], None).substitute(known) for lit in action.pre)
            pre = tuple(lit for lit in rewritten if lit.truth is not True)  # e.g. init.theta >= 0 with init = 0
            out.append(StepInfo(j, phase, action, pre, sensors))
        return tuple(out)
