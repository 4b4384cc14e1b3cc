"""Read a ``.domain`` file (see docs/domain-language.md) into a :class:`~planlearn.gait.language.domain.Domain`.

A real LALR grammar (lark) with line/column tracking; every syntax or meaning error becomes an
:class:`~planlearn.errors.InputError` naming the file, line and column. Checks that need reasoning
(satisfiable initial state and add lists) are the planner's: :func:`planlearn.gait.planning.domains.load_domain` reads
a file and runs both.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path

from lark import Token, Tree

from planlearn.errors import InputError, SourceLocation
from planlearn.gait.language.domain import (
    ActionSchema,
    Define,
    Domain,
    ParamCondition,
    QuantityDecl,
    RateBound,
    TypeDecl,
    match_declaration,
)
from planlearn.gait.language.expr import LinearExpr, Literal, Term
from planlearn.gait.language.syntax import parse_tree
from planlearn.io import read_capped


def read_domain_text(path: str | Path) -> str:
    """The text of the domain file at ``path``; an :class:`InputError` naming the file when it cannot be read."""
    p = Path(path)
    try:
        return read_capped(p, 10_000_000).decode("utf-8")  # a domain is a page of text
    except OSError as exc:
        raise InputError(SourceLocation(str(p)), f"cannot read domain file: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        line = p.read_bytes()[: exc.start].count(b"\n") + 1
        raise InputError(SourceLocation(str(p), line), "not UTF-8 text: a domain file is text") from None


def build_domain(text: str, path: str = "<string>") -> Domain:
    """Domain text → :class:`Domain`, checking its syntax, names, arities and types (``path`` names it in errors).
    The checks that need reasoning are the planner's (:func:`planlearn.gait.planning.domains.parse_domain`)."""
    return _build(parse_tree(text, path), path)


def _loc(path: str, item: Tree | Token) -> SourceLocation:
    if isinstance(item, Token):
        return SourceLocation(path, item.line or 0, item.column or 0)
    meta = item.meta
    return SourceLocation(path, getattr(meta, "line", 0), getattr(meta, "column", 0))


# A domain states physical bounds and margins (radians, newtons, seconds): twelve digits either side of the point is
# far beyond any sensor, and keeps every constraint small enough for the solvers (1e999 would reach z3 as a
# thousand-digit integer, and products of such numbers past Python's 4300-digit conversion limit).
MAX_MAGNITUDE = 10**12
MAX_DENOMINATOR = 10**12


def number_literal(token: Token | Tree, path: str) -> Fraction:
    """A NUMBER token of the domain as an exact fraction, refused (naming its line and column) when out of range."""
    text = str(token)
    exponent = text.lower().partition("e")[2]
    # checked on the text first: Fraction("1e999999999") would build a billion-digit integer
    in_range = len(text) <= 40 and (not exponent or abs(int(exponent)) <= 40)
    value = Fraction(text) if in_range else None
    if value is None or abs(value) > MAX_MAGNITUDE or value.denominator > MAX_DENOMINATOR:
        raise InputError(
            _loc(path, token),
            f"the number {text[:20]} is out of range (expected at most 1e12 in magnitude, "
            "with at most 12 decimal places)",
        )
    return value


def _number(tree: Tree, path: str) -> Fraction:
    value = number_literal(tree.children[0], path)
    return -value if tree.data == "negative" else value


def _build(tree: Tree, path: str) -> Domain:
    """Turn the parse tree into a Domain, checking names, arities and types on the way."""
    b = DomainBuilder(path)
    for item in tree.children:
        getattr(b, item.data)(item)
    return b.finish()


_RELATIONS = {"≤": "<=", "≥": ">="}


@dataclass(frozen=True)
class _Context:
    """Where a term is read: the action parameters in scope, and the set quantities whose rates may appear."""

    where: str
    type_of: Mapping[str, str] = field(default_factory=dict)
    in_action: bool = False
    rates: tuple[Term, ...] | None = None


class DomainBuilder:
    """Collects declarations in file order (one method per grammar rule) and resolves every term."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.name: str | None = None
        self.types: list[TypeDecl] = []
        self.constants: dict[str, str] = {}  # member -> its type
        self.quantities: list[QuantityDecl] = []
        self.defines: list[Define] = []
        self.rate: RateBound | None = None
        self.initial: tuple[Literal, ...] | None = None
        self.initial_location = SourceLocation(path)
        self.actions: list[ActionSchema] = []

    def error(self, item: Tree | Token | None, message: str) -> InputError:
        return InputError(_loc(self.path, item) if item is not None else SourceLocation(self.path), message)

    # ---- declarations -------------------------------------------------------------------------------
    def _once(self, attr: str, item: Tree, line: str) -> None:
        if getattr(self, attr) is not None:
            raise self.error(item, f"a second '{line}' line")

    def domain_decl(self, item: Tree) -> None:
        self._once("name", item, "domain")
        self.name = str(item.children[0])

    def type_decl(self, item: Tree) -> None:
        name, *members = item.children
        if any(t.name == str(name) for t in self.types):
            raise self.error(name, f"type {name} is declared twice")
        for tok in members:
            if str(tok) in self.constants:
                raise self.error(tok, f"constant {tok} already belongs to type {self.constants[str(tok)]}")
            self.constants[str(tok)] = str(name)
        self.types.append(TypeDecl(str(name), tuple(map(str, members)), _loc(self.path, item)))

    def quantity_decl(self, item: Tree) -> None:
        kind, functor, *rest = item.children
        *args, unit, interval = rest
        params = tuple(str(a) for a in args if a is not None)
        lo, hi = (_number(c, self.path) for c in interval.children)
        decl = QuantityDecl(str(kind), str(functor), params, str(unit), lo, hi, _loc(self.path, item))  # type: ignore[arg-type]
        if lo > hi:
            raise self.error(interval, f"empty bounds for {functor}")
        for p, tok in zip(params, (a for a in args if a is not None), strict=True):
            if p not in self.constants and "." not in p and all(t.name != p for t in self.types):
                raise self.error(tok, f"unknown type {p!r} in the declaration of {functor}")
        for other in self.quantities:
            if other.functor == decl.functor and other.kind != decl.kind:
                raise self.error(item, f"{functor} is already declared as a {other.kind} at {other.location}")
            if other.functor == decl.functor and other.params == decl.params:
                raise self.error(item, f"{decl} repeats the declaration at {other.location}")
        self.quantities.append(decl)

    def define_decl(self, item: Tree) -> None:
        term_tree, expr_tree = item.children
        ctx = _Context("a define")
        term, value = self.term(term_tree, ctx), self.expr(expr_tree, ctx)
        if term in {d.term for d in self.defines}:
            raise self.error(item, f"{term} is defined twice")
        kinds = {self._decl(term, ctx).kind} | {self._decl(t, ctx).kind for t in value.symbols}
        if len(value.symbols) != 1 or len(kinds) != 1 or term in value.symbols:
            raise self.error(item, "a define must alias one other term of the same kind (c * term + d)")
        if value.symbols & {d.term for d in self.defines}:
            raise self.error(expr_tree, "a define may not refer to another defined term")
        self.defines.append(Define(term, value, _loc(self.path, item)))

    def rate_decl(self, item: Tree) -> None:
        self._once("rate", item, "rate")
        unit, interval = item.children
        lo, hi = (_number(c, self.path) for c in interval.children)
        if lo > hi:
            raise self.error(interval, "empty rate bounds")
        self.rate = RateBound(str(unit), lo, hi, _loc(self.path, item))

    def initial_decl(self, item: Tree) -> None:
        self._once("initial", item, "initial:")
        self.initial = self.conj(item.children[0], _Context("the initial state"))
        self.initial_location = _loc(self.path, item)

    # ---- actions ------------------------------------------------------------------------------------
    def action(self, item: Tree) -> None:
        name = item.children[0]
        if any(a.name == str(name) for a in self.actions):
            raise self.error(name, f"action {name} is defined twice")
        params = [c for c in item.children[1:] if isinstance(c, Token) and c.type == "NAME"]
        forward = any(isinstance(c, Token) and c.type == "FORWARD" for c in item.children)
        sections = {c.data: c for c in item.children if isinstance(c, Tree)}
        if len({str(p) for p in params}) != len(params):
            raise self.error(name, f"action {name} repeats a parameter name")
        type_of, conditions = self.where(sections.get("where"), params, str(name))
        ctx = _Context(f"action {name}", type_of, in_action=True)
        pre = self.conj(sections["pre"].children[0], ctx)
        add = self.conj(sections["add"].children[0], ctx)
        sets, rates = self.implementation(sections["impl"], ctx)
        types = tuple(type_of[str(p)] for p in params)
        loc, add_loc = _loc(self.path, item), _loc(self.path, sections["add"])
        schema = ActionSchema(
            str(name), tuple(map(str, params)), types, tuple(conditions), forward, pre, add, sets, rates, loc, add_loc
        )
        self.actions.append(schema)

    def where(self, tree: Tree | None, params: list[Token], action: str) -> tuple[dict[str, str], list[ParamCondition]]:
        names = {str(p) for p in params}
        type_of: dict[str, str] = {}
        conditions: list[ParamCondition] = []
        for cond in tree.children if tree is not None else []:
            left, right = (str(c) for c in cond.children)
            if left not in names:
                raise self.error(cond, f"undeclared action parameter {left!r} in the where clause of {action}")
            if cond.data == "cond_in":
                if all(t.name != right for t in self.types):
                    raise self.error(cond.children[1], f"unknown type {right!r}")
                if left in type_of:
                    raise self.error(cond, f"parameter {left} is given a type twice")
                type_of[left] = right
            elif right not in names and right not in self.constants:
                raise self.error(cond.children[1], f"{right!r} is neither a parameter of {action} nor a constant")
            else:
                conditions.append(ParamCondition(left, "!=" if cond.data == "cond_ne" else "=", right))
        for p in params:
            if str(p) not in type_of:
                raise self.error(p, f"parameter {p} of {action} has no type; add '{p} in <Type>' to 'where'")
        return type_of, conditions

    def implementation(self, tree: Tree, ctx: _Context) -> tuple[tuple[Term, ...], tuple[Literal, ...]]:
        sets: list[Term] = []
        rates: list[Literal] = []
        for line in tree.children:
            if line.data == "rate_cmd":
                if self.rate is None:
                    raise self.error(line, "rate constraints need a global 'rate UNIT in [lo, hi]' declaration")
                rates.append(self.literal(line.children[0], replace(ctx, rates=tuple(sets))))
                continue
            term = self.term(line.children[0], ctx)
            decl = self._decl(term, ctx, line)
            if decl.kind != "quantity":
                raise self.error(line, f"cannot set {term}: it is a {decl.kind}, not a joint quantity")
            if term in sets:
                raise self.error(line, f"{term} is set twice")
            sets.append(term)
        return tuple(sets), tuple(rates)

    # ---- literals and terms -------------------------------------------------------------------------
    def conj(self, tree: Tree, ctx: _Context) -> tuple[Literal, ...]:
        return () if tree.data == "conj_true" else tuple(self.literal(lit, ctx) for lit in tree.children)

    def literal(self, tree: Tree, ctx: _Context) -> Literal:
        lhs, rel, rhs = tree.children
        op = str(rel.children[0])
        lit = Literal.compare(self.expr(lhs, ctx), _RELATIONS.get(op, op), self.expr(rhs, ctx))
        if not lit.symbols:
            raise self.error(tree, "this comparison mentions no quantity")
        return lit

    def expr(self, tree: Tree, ctx: _Context) -> LinearExpr:
        kind = tree.data
        if kind == "term":
            term = self.term(tree, ctx)
            if ctx.rates is not None:
                raise self.error(tree, f"a rate constraint may only mention rates, not {term}")
            return LinearExpr.var(term)
        if kind == "rate":
            inner = self.term(tree.children[0], ctx)
            if ctx.rates is None:
                raise self.error(tree, "'rate' may only appear in an implementation's rate constraints")
            if inner not in ctx.rates:
                raise self.error(tree, f"rate {inner}: {inner} is not set by an earlier 'set' of this action")
            return LinearExpr.var(Term("rate", (inner,)))
        if kind == "number":
            return LinearExpr.const(number_literal(tree.children[0], self.path))
        if kind == "neg":
            return -self.expr(tree.children[0], ctx)
        if kind == "scaled":
            return self.expr(tree.children[1], ctx) * number_literal(tree.children[0], self.path)
        left, right = (self.expr(c, ctx) for c in tree.children)
        return left + right if kind == "plus" else left - right

    def term(self, tree: Tree, ctx: _Context) -> Term:
        name, *arg_toks = tree.children
        args = [a for a in arg_toks if a is not None]
        decls = [q for q in self.quantities if q.functor == str(name)]
        if not decls:
            what = "quantity, sensor or parameter" if str(name) not in ctx.type_of else "term (it is a parameter)"
            raise self.error(name, f"unknown {what} {str(name)!r}")
        arities = sorted({len(d.params) for d in decls})
        if len(args) not in arities:
            want = " or ".join(map(str, arities))
            raise self.error(tree, f"{name} takes {want} argument(s), not {len(args)}")
        declared = {p for q in self.quantities for p in q.params} | set(self.constants)
        for a in args:
            if str(a) not in ctx.type_of and str(a) not in declared:
                what = "undeclared action parameter" if ctx.in_action and "." not in str(a) else "unknown constant"
                raise self.error(a, f"{what} {str(a)!r} in {ctx.where}")
        term = Term(str(name), tuple(map(str, args)))
        self._decl(term, ctx, tree)
        return term

    def _decl(self, term: Term, ctx: _Context, tree: Tree | None = None) -> QuantityDecl:
        args = tuple(map(str, term.args))
        decl = match_declaration(self.quantities, self.types, term.functor, args, ctx.type_of)
        if decl is None:
            typed = ", ".join(f"{a}: {ctx.type_of[a]}" for a in args if a in ctx.type_of)
            declared = "; ".join(str(q) for q in self.quantities if q.functor == term.functor)
            raise self.error(
                tree, f"type error: {term}{f' ({typed})' if typed else ''} matches no declaration; declared: {declared}"
            )
        return decl

    def finish(self) -> Domain:
        if self.name is None:
            raise self.error(None, "missing 'domain NAME' line")
        if self.initial is None:
            raise self.error(None, "missing 'initial:' line")
        if not self.actions:
            raise self.error(None, "the domain declares no action")
        decls = (tuple(self.types), tuple(self.quantities), tuple(self.defines), self.rate)
        return Domain(self.name, self.path, *decls, self.initial, self.initial_location, tuple(self.actions))
