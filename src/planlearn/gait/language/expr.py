"""A tiny immutable model of linear arithmetic over named quantities.

Terms name quantities (``theta(Hip.x, Left)``), sensors (``Force(Right)``), global parameters (``eps``),
rates of set joints (``rate theta(Hip.x, Left)``) and, in the constraint solver, solver variables (a term
with no arguments whose functor is the variable's full name). A :class:`LinearExpr` is a normalised sum of
terms with exact rational coefficients; a :class:`Literal` compares one with zero. Literals are normalised
on construction so that two literals that say the same thing compare (and hash) equal — the planner's
states are sets of literals and loop detection compares those sets.

Conversion to z3 and to LP rows lives in :mod:`planlearn.gait.planning.constraints`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from numbers import Rational
from typing import Union

Arg = Union[str, "Term"]
Number = Fraction | int


def _fraction(value: Number | float | str) -> Fraction:
    # Floats go through their shortest decimal repr so 0.35 means 7/20, not the binary neighbour.
    if isinstance(value, float):
        return Fraction(repr(value))
    return Fraction(value)


class HashOnce:
    """A frozen dataclass hashed once: the planner keys its memo tables by literals, tuples of them and actions,
    and hashing a literal's exact fractions again on every lookup was most of the planning time. The hash is kept
    beside the fields, never pickled (a str's hash differs between processes) and recomputed after unpickling."""

    def _hash_once(self, *fields: object) -> int:
        h = self.__dict__.get("_hash")
        if h is None:
            h = self.__dict__["_hash"] = hash(fields)  # not a field: equality and repr are the dataclass's
        return h

    def __getstate__(self) -> dict[str, object]:
        return {k: v for k, v in self.__dict__.items() if k != "_hash"}


def format_number(value: Fraction) -> str:
    """A short decimal rendering: 0.35, -1, 2."""
    if value.denominator == 1:
        return str(value.numerator)
    return format(float(value), "g")


@dataclass(frozen=True)
class Term(HashOnce):
    """A functor applied to constant or variable arguments, e.g. ``theta(Hip.y, a)`` or ``eps``."""

    functor: str
    args: tuple[Arg, ...] = ()

    def __hash__(self) -> int:
        return self._hash_once(self.functor, self.args)

    def __str__(self) -> str:
        if self.functor == "rate" and len(self.args) == 1:
            return f"rate {self.args[0]}"
        if not self.args:
            return self.functor
        return f"{self.functor}({', '.join(str(a) for a in self.args)})"

    @property
    def is_rate(self) -> bool:
        return self.functor == "rate" and len(self.args) == 1 and isinstance(self.args[0], Term)

    @property
    def rated(self) -> Term:
        """The quantity whose rate this term is."""
        inner = self.args[0]
        assert isinstance(inner, Term)
        return inner

    def substitute_args(self, binding: Mapping[str, str]) -> Term:
        """Replace variable arguments (recursively) by the constants ``binding`` gives them."""
        args = tuple(a.substitute_args(binding) if isinstance(a, Term) else binding.get(a, a) for a in self.args)
        return Term(self.functor, args)


def rate_of(term: Term) -> Term:
    return Term("rate", (term,))


def _sort_key(term: Term) -> str:
    return str(term)


@dataclass(frozen=True)
class LinearExpr(HashOnce):
    """``sum(coefficient * term) + constant``; terms sorted by name, no zero coefficients."""

    terms: tuple[tuple[Term, Fraction], ...] = ()
    constant: Fraction = Fraction(0)

    def __hash__(self) -> int:
        return self._hash_once(self.terms, self.constant)

    @staticmethod
    def of(coefficients: Mapping[Term, Number | float], constant: Number | float = 0) -> LinearExpr:
        items = sorted(
            ((t, _fraction(c)) for t, c in coefficients.items() if c != 0), key=lambda item: _sort_key(item[0])
        )
        return LinearExpr(tuple(items), _fraction(constant))

    @staticmethod
    def var(term: Term) -> LinearExpr:
        return LinearExpr(((term, Fraction(1)),))

    @staticmethod
    def const(value: Number | float) -> LinearExpr:
        return LinearExpr((), _fraction(value))

    @property
    def coefficients(self) -> dict[Term, Fraction]:
        return dict(self.terms)

    @property
    def symbols(self) -> frozenset[Term]:
        return frozenset(t for t, _ in self.terms)

    @property
    def is_constant(self) -> bool:
        return not self.terms

    def __add__(self, other: LinearExpr | Number) -> LinearExpr:
        if not isinstance(other, LinearExpr):
            other = LinearExpr.const(other)
        merged = self.coefficients
        for t, c in other.terms:
            merged[t] = merged.get(t, Fraction(0)) + c
        return LinearExpr.of(merged, self.constant + other.constant)

    def __radd__(self, other: Number) -> LinearExpr:
        return self + other

    def __neg__(self) -> LinearExpr:
        return self * -1

    def __sub__(self, other: LinearExpr | Number) -> LinearExpr:
        return self + (-other if isinstance(other, LinearExpr) else LinearExpr.const(-_fraction(other)))

    def __rsub__(self, other: Number) -> LinearExpr:
        return -self + other

    def __mul__(self, factor: Number) -> LinearExpr:
        if not isinstance(factor, int | Rational):
            raise TypeError("a linear expression can only be scaled by a rational number")
        f = Fraction(factor)
        return LinearExpr.of({t: c * f for t, c in self.terms}, self.constant * f)

    def __rmul__(self, factor: Number) -> LinearExpr:
        return self * factor

    def substitute(self, mapping: Mapping[Term, LinearExpr]) -> LinearExpr:
        """Replace each term that ``mapping`` names by its expression (one pass, not recursive)."""
        return self.map_terms(lambda t: mapping.get(t))

    def map_terms(self, fn: Callable[[Term], LinearExpr | Term | None]) -> LinearExpr:
        """Rebuild with ``fn(term)`` in place of each term; ``None`` keeps the term."""
        out = LinearExpr.const(self.constant)
        for t, c in self.terms:
            image = fn(t)
            if image is None:
                image = LinearExpr.var(t)
            elif isinstance(image, Term):
                image = LinearExpr.var(image)
            out = out + image * c
        return out

    def evaluate(self, values: Mapping[Term, float]) -> float:
        return float(self.constant) + sum(float(c) * values[t] for t, c in self.terms)

    def __str__(self) -> str:
        return _render_sum(list(self.terms), self.constant)


def _render_sum(terms: list[tuple[Term, Fraction]], constant: Fraction) -> str:
    # Positive terms first, so "knee - hip" rather than "-hip + knee".
    terms = sorted(terms, key=lambda item: item[1] < 0)
    parts: list[str] = []
    for t, c in terms:
        mag = abs(c)
        body = str(t) if mag == 1 else f"{format_number(mag)} * {t}"
        if not parts:
            parts.append(body if c > 0 else f"-{body}")
        else:
            parts.append(f"{'+' if c > 0 else '-'} {body}")
    if constant != 0 or not parts:
        if not parts:
            parts.append(format_number(constant))
        else:
            parts.append(f"{'+' if constant > 0 else '-'} {format_number(abs(constant))}")
    return " ".join(parts)


# Relations after normalisation; "<" and "<=" are turned round on construction.
RELATIONS = (">", ">=", "=")
_FLIP = {"<": ">", "<=": ">="}
_REVERSED = {">": "<", ">=": "<=", "=": "="}


@dataclass(frozen=True)
class Literal(HashOnce):
    """``expr op 0`` with op in {>, >=, =}, normalised: the first term's coefficient is ±1 (+1 for =)."""

    expr: LinearExpr
    op: str

    def __hash__(self) -> int:
        return self._hash_once(self.expr, self.op)

    def __post_init__(self) -> None:
        expr, op = self.expr, self.op
        if op in _FLIP:
            expr, op = -expr, _FLIP[op]
        if op not in RELATIONS:
            raise ValueError(f"unknown relation {op!r}")
        if expr.terms:
            lead = expr.terms[0][1]
            scale = 1 / abs(lead) if op != "=" else 1 / lead
            expr = expr * scale
        elif op == "=" and expr.constant < 0:
            expr = -expr
        object.__setattr__(self, "expr", expr)
        object.__setattr__(self, "op", op)

    @staticmethod
    def compare(lhs: LinearExpr, op: str, rhs: LinearExpr) -> Literal:
        """``lhs op rhs`` for op in {<, <=, =, >=, >}."""
        return Literal(lhs - rhs, op)

    @property
    def symbols(self) -> frozenset[Term]:
        return self.expr.symbols

    @property
    def strict(self) -> bool:
        return self.op == ">"

    @property
    def truth(self) -> bool | None:
        """The literal's truth value when it mentions no term, else None."""
        if self.expr.terms:
            return None
        return _holds(float(self.expr.constant), self.op)

    def substitute(self, mapping: Mapping[Term, LinearExpr]) -> Literal:
        return Literal(self.expr.substitute(mapping), self.op)

    def map_terms(self, fn: Callable[[Term], LinearExpr | Term | None]) -> Literal:
        return Literal(self.expr.map_terms(fn), self.op)

    def holds(self, values: Mapping[Term, float], tolerance: float = 0.0) -> bool:
        """Evaluate against numbers; ``tolerance`` loosens the comparison (for measured values)."""
        return _holds(self.expr.evaluate(values), self.op, tolerance)

    def __str__(self) -> str:
        terms = list(self.expr.terms)
        if not terms:
            return f"{format_number(self.expr.constant)} {self.op} 0"
        if self.op == "=":
            head, rest = terms[0], terms[1:]
            rhs = _render_sum([(t, -c) for t, c in rest], -self.expr.constant)
            return f"{head[0]} = {rhs}"
        pos = [(t, c) for t, c in terms if c > 0]
        neg = [(t, -c) for t, c in terms if c < 0]
        op = self.op
        if not pos:  # e.g. -x + 0.35 >= 0 reads better as x <= 0.35
            pos, neg, op = neg, [], _REVERSED[op]
            return f"{_render_sum(pos, Fraction(0))} {op} {_render_sum([], self.expr.constant)}"
        return f"{_render_sum(pos, Fraction(0))} {op} {_render_sum(neg, -self.expr.constant)}"


def _holds(value: float, op: str, tolerance: float = 0.0) -> bool:
    if op == ">":
        return value > -tolerance
    if op == ">=":
        return value >= -tolerance
    return abs(value) <= tolerance


def conjunction_symbols(literals: Iterable[Literal]) -> frozenset[Term]:
    out: set[Term] = set()
    for lit in literals:
        out |= lit.symbols
    return frozenset(out)
