"""The action domain read from a ``.domain`` file: types, quantities with bounds, aliases, actions.

Schema-level terms carry action parameters as arguments (``theta(Hip.x, x)``); grounding substitutes
the side constants and then the ``define`` aliases (:meth:`Domain.canonical`). The planner and the
constraint solver work on ground, canonical literals only.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from pathlib import Path
from typing import Literal as TypingLiteral

from planlearn.errors import SourceLocation
from planlearn.gait.language.expr import LinearExpr, Literal, Term, format_number

DEFAULT_DOMAIN = Path(__file__).resolve().parent / "domains" / "walking.domain"
"""The action-domain file of the paper's walking gait (Tables 2–3), the biped's."""

Kind = TypingLiteral["quantity", "sensor", "parameter"]


@dataclass(frozen=True)
class TypeDecl:
    name: str
    members: tuple[str, ...]
    location: SourceLocation


@dataclass(frozen=True)
class QuantityDecl:
    """``quantity theta(Hip.x, Side) rad in [-1.0, 1.2]``: a family of terms with a unit and global bounds.

    Each of ``params`` is a type name (any member may stand there) or a constant (``Hip.x``).
    """

    kind: Kind
    functor: str
    params: tuple[str, ...]
    unit: str
    lower: Fraction
    upper: Fraction
    location: SourceLocation

    def __str__(self) -> str:
        sig = f"{self.functor}({', '.join(self.params)})" if self.params else self.functor
        return f"{self.kind} {sig} {self.unit} in [{format_number(self.lower)}, {format_number(self.upper)}]"


@dataclass(frozen=True)
class Define:
    """``define theta(Hip.y, Right) = -theta(Hip.y, Left)``: a ground term that is another's linear alias."""

    term: Term
    value: LinearExpr
    location: SourceLocation


@dataclass(frozen=True)
class RateBound:
    """The global bound on every commanded joint speed."""

    unit: str
    lower: Fraction
    upper: Fraction
    location: SourceLocation


@dataclass(frozen=True)
class ParamCondition:
    """``a != b`` or ``a = Left`` in a ``where`` clause."""

    left: str
    op: str  # "!=" or "="
    right: str


@dataclass(frozen=True)
class ActionSchema:
    """A parameterised STRIPS-style action (Tables 2 and 3), before grounding."""

    name: str
    params: tuple[str, ...]
    param_types: tuple[str, ...]
    conditions: tuple[ParamCondition, ...]
    forward: bool
    pre: tuple[Literal, ...]
    add: tuple[Literal, ...]
    sets: tuple[Term, ...]
    rate_constraints: tuple[Literal, ...]
    location: SourceLocation
    add_location: SourceLocation

    def bindings(self, domain: Domain) -> list[dict[str, str]]:
        """Every assignment of constants to the parameters that satisfies the ``where`` clause."""
        pools = [domain.type_members(t) for t in self.param_types]
        out: list[dict[str, str]] = []
        for values in itertools.product(*pools):
            binding = dict(zip(self.params, values, strict=True))
            if all(self._holds(c, binding) for c in self.conditions):
                out.append(binding)
        return out

    @staticmethod
    def _holds(cond: ParamCondition, binding: dict[str, str]) -> bool:
        left, right = binding.get(cond.left, cond.left), binding.get(cond.right, cond.right)
        return (left == right) == (cond.op == "=")


def match_declaration(
    quantities: Iterable[QuantityDecl],
    types: Iterable[TypeDecl],
    functor: str,
    args: tuple[str, ...],
    type_of: Mapping[str, str],
) -> QuantityDecl | None:
    """The declaration ``functor(args)`` belongs to, if any; ``type_of`` types the action parameters.

    A type position accepts a parameter of that type or one of its members; a constant position accepts
    exactly that constant.
    """
    members = {t.name: t.members for t in types}

    def fits(param: str, arg: str) -> bool:
        if param not in members:
            return arg == param and arg not in type_of
        return type_of.get(arg) == param if arg in type_of else arg in members[param]

    for decl in quantities:
        if decl.functor != functor or len(decl.params) != len(args):
            continue
        if all(fits(p, a) for p, a in zip(decl.params, args, strict=True)):
            return decl
    return None


@dataclass(frozen=True)
class Domain:
    """A parsed action-domain file (docs/domain-language.md): its types, quantities and their bounds, aliases, the
    initial state and the action schemas. ``load_domain`` reads and checks one."""

    name: str
    """The domain's name, as the file declares it."""
    path: str
    """The file it was read from."""
    types: tuple[TypeDecl, ...]
    """The types and their constants (``type Side = {Left, Right}``)."""
    quantities: tuple[QuantityDecl, ...]
    """The quantity, sensor and parameter declarations, each with its unit and global bounds."""
    defines: tuple[Define, ...]
    """The aliases: ground terms that are linear expressions of others."""
    rate: RateBound | None
    """The bound on every commanded joint speed, if the domain has one."""
    initial: tuple[Literal, ...]
    """The initial state's literals."""
    initial_location: SourceLocation
    """Where the initial state is in the file."""
    actions: tuple[ActionSchema, ...]
    """The action schemas, in file order."""

    def type_members(self, name: str) -> tuple[str, ...]:
        """A type's constants.

        Args:
            name: the type's name (``Side``).

        Returns:
            Its constants, in declaration order.

        Raises:
            KeyError: no type has that name.
        """
        for t in self.types:
            if t.name == name:
                return t.members
        raise KeyError(name)

    def decl_matching(self, functor: str, args: tuple[str, ...], type_of: Mapping[str, str]) -> QuantityDecl | None:
        """The declaration a term belongs to.

        Args:
            functor: the term's name (``theta``).
            args: its arguments: constants or action parameters.
            type_of: the type of each action parameter among ``args``.

        Returns:
            The declaration, or None when the term fits none.
        """
        return match_declaration(self.quantities, self.types, functor, args, type_of)

    def decl_of(self, term: Term) -> QuantityDecl:
        """The declaration of a ground term.

        Args:
            term: a ground term (``theta(Hip.x, Left)``).

        Returns:
            Its declaration.

        Raises:
            KeyError: no declaration has the term.
        """
        decl = self._decl_index.get(term)
        if decl is None:
            raise KeyError(str(term))
        return decl

    @cached_property
    def _decl_index(self) -> dict[Term, QuantityDecl]:
        index: dict[Term, QuantityDecl] = {}
        for decl in self.quantities:
            names = {t.name for t in self.types}
            pools = [self.type_members(p) if p in names else (p,) for p in decl.params]
            for args in itertools.product(*pools):
                index[Term(decl.functor, tuple(args))] = decl
        return index

    @property
    def ground_terms(self) -> tuple[Term, ...]:
        """Every ground term of every declaration, in declaration order."""
        return tuple(self._decl_index)

    @cached_property
    def aliases(self) -> dict[Term, LinearExpr]:
        """Each alias's term and the expression it stands for."""
        return {d.term: d.value for d in self.defines}

    @property
    def canonical_terms(self) -> tuple[Term, ...]:
        """Ground terms that are not aliases: the quantities states and solvers talk about."""
        return tuple(t for t in self.ground_terms if t not in self.aliases)

    def kind_of(self, term: Term) -> Kind:
        """Whether a ground term is a quantity, a sensor or a parameter.

        Args:
            term: a ground term.

        Returns:
            ``"quantity"``, ``"sensor"`` or ``"parameter"``.

        Raises:
            KeyError: no declaration has the term.
        """
        return self.decl_of(term).kind

    def canonical(self, expr: LinearExpr) -> LinearExpr:
        """An expression over canonical terms only.

        Args:
            expr: a linear expression over ground terms.

        Returns:
            The expression with every alias replaced by what it stands for.
        """
        return expr.substitute(self.aliases)

    def canonical_literal(self, lit: Literal) -> Literal:
        """A literal over canonical terms only.

        Args:
            lit: a literal over ground terms.

        Returns:
            The literal with every alias replaced by what it stands for.
        """
        return lit.substitute(self.aliases)

    @cached_property
    def bound_literals(self) -> tuple[Literal, ...]:
        """The global bounds of every ground term, over canonical terms (aliases substituted)."""
        out: dict[Literal, None] = {}
        for term, decl in self._decl_index.items():
            value = self.canonical(LinearExpr.var(term))
            out[Literal(value - LinearExpr.const(decl.lower), ">=")] = None
            out[Literal(LinearExpr.const(decl.upper) - value, ">=")] = None
        return tuple(out)

    def quantity_bounds(self, term: Term) -> tuple[Fraction, Fraction]:
        """A ground term's global bounds, in its declared unit.

        Args:
            term: a ground term.

        Returns:
            Its lower and upper bound, as exact fractions.

        Raises:
            KeyError: no declaration has the term.
        """
        decl = self.decl_of(term)
        return decl.lower, decl.upper
