"""Grounding, the state semantics of §4 and the search for a looping plan (§4.1).

A state is a set of ground literals (kept in the order they were added, compared as a set). An action
applies when the state *entails* its precondition — state ∧ bounds ∧ ¬pre is unsatisfiable over the
reals (z3) — and its add list is satisfiable with the global bounds. "delete: conflicting" drops every old
literal about a quantity the implementation sets (the set gives it a new value, which the old literal
did not describe), and keeps any other old literal only if it is jointly satisfiable with the add list
and the literals kept so far, newest first. Literals refer to the current value of each quantity, so
joints an action does not set keep their literals (frame axiom). The search is :func:`planlearn.search.find_loop`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, replace

import z3
from z3 import ArithRef  # in Reasoner's body, the name z3 is its method

from planlearn.errors import InputError, PlanlearnError
from planlearn.gait.language.domain import ActionSchema, Domain
from planlearn.gait.language.expr import HashOnce, LinearExpr, Literal, Term, rate_of
from planlearn.gait.planning.solvers import check, z3_literal
from planlearn.search import find_loop


@dataclass(frozen=True)
class SetCommand:
    """``set q``: drive joint quantity ``q`` to the value of parameter ``variable`` (at ``rate_variable``).

    ``target`` is the canonical quantity the command drives and ``value`` its value as an expression in
    the parameter (``-p`` when ``q`` is an alias such as theta(Hip.y, Right) = -theta(Hip.y, Left)).
    Before instantiation ``variable`` is empty and ``value`` is written over ``quantity`` itself.
    """

    quantity: Term
    target: Term
    value: LinearExpr
    variable: str = ""
    rate_variable: str | None = None

    def target_value(self, assignment: Mapping[str, float]) -> float:
        """The commanded value of ``target`` given the parameter values."""
        return self.value.evaluate({Term(self.variable): assignment[self.variable]})


@dataclass(frozen=True)
class GroundAction(HashOnce):
    """An action with constants for its parameters; ``index`` > 0 once it is an instance in a plan."""

    name: str
    args: tuple[str, ...]
    forward: bool
    pre: tuple[Literal, ...]
    add: tuple[Literal, ...]
    sets: tuple[SetCommand, ...]
    rate_constraints: tuple[Literal, ...]  # over rate(q) terms, over rate variables once instantiated
    index: int = 0

    def __hash__(self) -> int:
        return self._hash_once(self.name, self.args, self.forward, self.pre, self.add, self.sets,
                               self.rate_constraints, self.index)  # fmt: skip

    @property
    def signature(self) -> str:
        return f"{self.name}({','.join(self.args)})"

    @property
    def label(self) -> str:
        return f"{self.index}:{self.signature}" if self.index else self.signature

    @property
    def precondition(self) -> tuple[Literal, ...]:
        return self.pre

    def instantiate(self, index: int) -> GroundAction:
        """This action as the ``index``-th instance of a plan, with its own parameter variables."""
        prefix = f"{index}:{self.signature}"
        rated = {t.rated for lit in self.rate_constraints for t in lit.symbols}
        sets, rate_map = [], {}
        for cmd in self.sets:
            var = Term(f"{prefix}.{cmd.quantity}")
            rate_var = f"{prefix}.rate({cmd.quantity})" if cmd.quantity in rated else None
            if rate_var is not None:
                rate_map[rate_of(cmd.quantity)] = LinearExpr.var(Term(rate_var))
            value = cmd.value.substitute({cmd.quantity: LinearExpr.var(var)})
            sets.append(replace(cmd, value=value, variable=var.functor, rate_variable=rate_var))
        rates = tuple(lit.substitute(rate_map) for lit in self.rate_constraints)
        return replace(self, sets=tuple(sets), rate_constraints=rates, index=index)


@dataclass(frozen=True)
class State:
    """A set of ground literals; ``literals`` keeps insertion order (oldest first) for the delete rule."""

    literals: tuple[Literal, ...] = field(compare=False)
    key: frozenset[Literal] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "key", frozenset(self.literals))

    def format(self) -> str:
        return "; ".join(sorted(str(lit) for lit in self.literals)) or "(no literals)"


@dataclass(frozen=True)
class LoopPlan:
    """A looping plan: a run-up ``prefix``, then a ``loop`` that returns to the state it started in, and repeats.

    ``states[k]`` holds after the k-th action and ``states[-1] == states[len(prefix)]``.
    """

    domain_name: str
    """The domain's name."""
    domain_path: str
    """The domain file the plan was found in."""
    prefix: tuple[GroundAction, ...]
    """The actions before the loop."""
    loop: tuple[GroundAction, ...]
    """The loop's actions (at least one moves the robot forward)."""
    states: tuple[State, ...]
    """The initial state and the state after each action."""

    @property
    def actions(self) -> tuple[GroundAction, ...]:
        """The prefix and then the loop's actions."""
        return self.prefix + self.loop

    @property
    def loop_start(self) -> int:
        """The index of the loop's first action (and of the state it starts and ends in)."""
        return len(self.prefix)

    def format(self) -> str:
        """The plan as text (``planlearn gait plan``).

        Returns:
            One line per action, each followed by the state after it, and a line where the loop starts.
        """
        lines = [
            f"Loop plan for domain {self.domain_name} ({self.domain_path}): "
            f"{len(self.prefix)} prefix + {len(self.loop)} loop actions",
            f"  s0: {self.states[0].format()}",
        ]
        for k, action in enumerate(self.actions, start=1):
            if k == self.loop_start + 1:
                lines.append(f"  -- loop: repeats from s{self.loop_start} --")
            flag = "  [forward]" if action.forward else ""
            lines.append(f"{k:3d}. {action.signature}{flag}")
            lines.append(f"  s{k}: {self.states[k].format()}")
        lines.append(f"  s{len(self.actions)} = s{self.loop_start}: the loop closes")
        return "\n".join(lines)


def _ground_literal(lit: Literal, binding: Mapping[str, str], aliases: Mapping[Term, LinearExpr]) -> Literal:
    def image(term: Term) -> LinearExpr | Term:
        ground = term.substitute_args(binding)
        return ground if ground.is_rate else aliases.get(ground, ground)

    return lit.map_terms(image)


def _set_command(domain: Domain, quantity: Term) -> SetCommand:
    alias = domain.aliases.get(quantity)
    if alias is None:
        return SetCommand(quantity, quantity, LinearExpr.var(quantity))
    # quantity = c * target + d  ⇒  target = (quantity - d) / c
    ((target, coef),) = alias.terms
    value = (LinearExpr.var(quantity) - alias.constant) * (1 / coef)
    return SetCommand(quantity, target, value)


def _keep(literals: tuple[Literal, ...]) -> tuple[Literal, ...]:
    """Without duplicates and without literals that grounding made trivially true."""
    return tuple(dict.fromkeys(lit for lit in literals if lit.truth is None))


def ground_schema(domain: Domain, schema: ActionSchema) -> list[GroundAction]:
    """Every grounding of ``schema`` whose literals are not constant-false (in binding order)."""
    out = []
    for binding in schema.bindings(domain):
        pre = tuple(_ground_literal(lit, binding, domain.aliases) for lit in schema.pre)
        add = tuple(_ground_literal(lit, binding, domain.aliases) for lit in schema.add)
        rates = tuple(_ground_literal(lit, binding, {}) for lit in schema.rate_constraints)
        if any(lit.truth is False for lit in (*pre, *add, *rates)):
            continue
        sets = tuple(_set_command(domain, q.substitute_args(binding)) for q in schema.sets)
        args = tuple(binding[p] for p in schema.params)
        out.append(GroundAction(schema.name, args, schema.forward, _keep(pre), _keep(add), sets, _keep(rates)))
    return out


def ground_actions(domain: Domain) -> tuple[GroundAction, ...]:
    return tuple(a for schema in domain.actions for a in ground_schema(domain, schema))


class Reasoner:
    """Entailment, satisfiability and action application over the reals, global bounds included."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self._vars: dict[Term, z3.ArithRef] = {}
        self._z3: dict[Literal, z3.BoolRef] = {}
        self.solver = z3.Solver()
        for lit in domain.bound_literals:
            self.solver.add(self.z3(lit))
        self._entailed: dict[tuple[frozenset[Literal], Literal], bool] = {}
        self._satisfiable: dict[frozenset[Literal], bool] = {}
        self._applied: dict[tuple[tuple[Literal, ...], GroundAction], State | None] = {}

    def z3(self, lit: Literal) -> z3.BoolRef:
        """The literal as a z3 constraint, built once (building z3 terms is slow; a search meets each literal in
        many states)."""
        if lit not in self._z3:
            self._z3[lit] = z3_literal(lit, self._var)
        return self._z3[lit]

    def _var(self, term: Term) -> ArithRef:
        if term not in self._vars:
            self._vars[term] = z3.Real(str(term))
        return self._vars[term]

    def _check(self) -> bool:
        return check(self.solver) == z3.sat

    def satisfiable(self, literals: tuple[Literal, ...] | frozenset[Literal]) -> bool:
        key = frozenset(literals)
        if key not in self._satisfiable:
            self.solver.push()
            self.solver.add(*[self.z3(lit) for lit in key])
            self._satisfiable[key] = self._check()
            self.solver.pop()
        return self._satisfiable[key]

    def entails(self, state: State, literals: tuple[Literal, ...]) -> bool:
        """state ∧ bounds ⊨ every literal (each checked as: state ∧ ¬literal unsatisfiable)."""
        todo = [lit for lit in literals if (state.key, lit) not in self._entailed]
        if todo:
            self.solver.push()
            self.solver.add(*[self.z3(lit) for lit in state.literals])
            for lit in todo:
                self.solver.push()
                self.solver.add(z3.Not(self.z3(lit)))
                self._entailed[(state.key, lit)] = not self._check()
                self.solver.pop()
            self.solver.pop()
        return all(self._entailed[(state.key, lit)] for lit in literals)

    def apply(self, state: State, action: GroundAction) -> State | None:
        """The successor state, or None when the action does not apply."""
        memo = (state.literals, action)
        if memo not in self._applied:
            ok = self.satisfiable(action.add) and self.entails(state, action.pre)
            moved = frozenset(cmd.target for cmd in action.sets)
            self._applied[memo] = self._update(state, action.add, moved) if ok else None
        return self._applied[memo]

    def _update(self, state: State, add: tuple[Literal, ...], moved: frozenset[Term] = frozenset()) -> State:
        """Add ``add``; delete what conflicts with it. A quantity the implementation sets takes a new value,
        so every old literal about it conflicts with the set (it described the old value) and goes too."""
        self.solver.push()
        self.solver.add(*[self.z3(lit) for lit in add])
        kept: list[Literal] = []
        for lit in reversed(state.literals):  # newest first: recent knowledge wins a conflict
            if lit in add or lit.symbols & moved:
                continue  # re-asserted (it moves to the newest position), or about a value that was replaced
            self.solver.push()
            self.solver.add(self.z3(lit))
            if self._check():
                kept.append(lit)
            else:
                self.solver.pop()
        self.solver.pop(len(kept) + 1)
        return State((*reversed(kept), *add))

    def successors(self, actions: tuple[GroundAction, ...]) -> Callable[[State], Iterator[tuple[GroundAction, State]]]:
        def successors(state: State) -> Iterator[tuple[GroundAction, State]]:
            for action in actions:
                nxt = self.apply(state, action)
                if nxt is not None:
                    yield action, nxt

        return successors


def initial_state(domain: Domain) -> State:
    lits = (domain.canonical_literal(lit) for lit in domain.initial)
    return State(tuple(dict.fromkeys(lit for lit in lits if lit.truth is not True)))


def validate_domain(domain: Domain) -> None:
    """The checks that need reasoning: a satisfiable initial state and add lists (InputError if not)."""
    reasoner = Reasoner(domain)
    start = initial_state(domain)
    if any(lit.truth is False for lit in start.literals) or not reasoner.satisfiable(start.literals):
        raise InputError(domain.initial_location, "the initial state is unsatisfiable with the global bounds")
    for schema in domain.actions:
        if not schema.bindings(domain):
            raise InputError(schema.location, f"no binding of {schema.name}'s parameters satisfies its where clause")
        grounded = ground_schema(domain, schema)
        if not any(reasoner.satisfiable(a.add) for a in grounded):
            raise InputError(
                schema.add_location,
                f"the add list of {schema.name} is unsatisfiable with the global bounds for every binding of "
                "its parameters, so the action can never apply",
            )


def _why_not(reasoner: Reasoner, state: State, action: GroundAction) -> str:
    if not reasoner.satisfiable(action.add):
        return "its add list is unsatisfiable with the global bounds"
    missing = [str(lit) for lit in action.pre if not reasoner.entails(state, (lit,))]
    return f"the initial state does not entail {' and '.join(missing)}"


def find_loop_plan(
    domain: Domain,
    max_depth: int = 24,
    iterative: bool = True,
    budget: int = 2_000_000,
    time_limit_s: float | None = None,
) -> LoopPlan:
    """Find a looping plan: a depth-bounded search for a loop that contains a forward action (Algorithm 1).

    Args:
        domain: the action domain.
        max_depth: the longest plan searched, in actions (prefix and loop).
        iterative: deepen one action at a time, so the first loop found is a shortest.
        budget: give up after expanding this many states.
        time_limit_s: give up after this many seconds; None: no limit.

    Returns:
        The first loop found.

    Raises:
        PlanlearnError: no action applies in the initial state, no action is flagged ``forward``, or no loop was
            found within the depth, budget or time limit (saying which).
    """
    actions = ground_actions(domain)
    reasoner = Reasoner(domain)
    start = initial_state(domain)
    successors = reasoner.successors(actions)
    result = find_loop(
        start, successors, lambda a: a.forward, max_depth, lambda s: s.key, iterative, budget, time_limit_s
    )
    if result.found is None:
        if not any(True for _ in successors(start)):
            reasons = "; ".join(f"{a.signature}: {_why_not(reasoner, start, a)}" for a in actions)
            raise PlanlearnError(f"{domain.path}: no action applies in the initial state ({reasons})")
        if not any(a.forward for a in actions):
            raise PlanlearnError(f"{domain.path}: no action is flagged 'forward', so no loop can be accepted")
        why = "none exists"
        if result.budget_exhausted:
            why = f"the search budget of {budget} states ran out"
        elif result.timed_out:
            why = f"the time limit of {time_limit_s:g} s ran out: raise --plan-time-limit-s or lower --max-depth"
        raise PlanlearnError(
            f"{domain.path}: no loop containing a forward action within depth {max_depth} ({why}; "
            f"{result.expanded} states expanded, {result.rejected} loops rejected without a forward action)"
        )
    found = result.found
    instances = tuple(a.instantiate(k) for k, a in enumerate(found.actions, start=1))
    return LoopPlan(
        domain.name, domain.path, instances[: found.loop_start], instances[found.loop_start :], found.states
    )
