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

DEFAULT_DOMAIN = Path(__file__).resolve().parent / "domains" / "walking.domain"  # the paper's walking gait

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
    name: str
    path: str
    types: tuple[TypeDecl, ...]
    quantities: tuple[QuantityDecl, ...]
    defines: tuple[Define, ...]
    rate: RateBound | None
    initial: tuple[Literal, ...]
    initial_location: SourceLocation
    actions: tuple[ActionSchema, ...]

    def type_members(self, name: str) -> tuple[str, ...]:
        for t in self.types:
            if t.name == name:
                return t.members
        raise KeyError(name)

    def decl_matching(self, functor: str, args: tuple[str, ...], type_of: Mapping[str, str]) -> QuantityDecl | None:
        """The declaration a term belongs to; ``type_of`` gives the types of action parameters in ``args``."""
        return match_declaration(self.quantities, self.types, functor, args, type_of)

    def decl_of(self, term: Term) -> QuantityDecl:
        """The declaration of a ground term (KeyError if none)."""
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
        return {d.term: d.value for d in self.defines}

    @property
    def canonical_terms(self) -> tuple[Term, ...]:
        """Ground terms that are not aliases: the quantities states and solvers talk about."""
        return tuple(t for t in self.ground_terms if t not in self.aliases)

    def kind_of(self, term: Term) -> Kind:
        return self.decl_of(term).kind

    def canonical(self, expr: LinearExpr) -> LinearExpr:
        return expr.substitute(self.aliases)

    def canonical_literal(self, lit: Literal) -> Literal:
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
        decl = self.decl_of(term)
        return decl.lower, decl.upper
