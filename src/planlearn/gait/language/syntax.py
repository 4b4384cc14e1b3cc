"""The action-domain language's grammar (lark, LALR) and its syntax errors as one line naming file:line:col.

:func:`parse_tree` returns lark's parse tree of a ``.domain`` text; :mod:`planlearn.gait.language.parser` turns it
into a :class:`~planlearn.gait.language.domain.Domain`. docs/domain-language.md describes the language.
"""

from __future__ import annotations

import re
from functools import cache
from typing import cast

import lark
from lark import Lark, Tree

from planlearn.errors import InputError, SourceLocation

GRAMMAR = r"""
start: _NL? header* action*

?header: domain_decl | type_decl | quantity_decl | define_decl | rate_decl | initial_decl

domain_decl: "domain" NAME _NL
type_decl: "type" NAME "=" "{" NAME ("," NAME)* "}" _NL
quantity_decl: KIND NAME ["(" arg ("," arg)* ")"] UNIT "in" interval _NL
define_decl: "define" term "=" expr _NL
rate_decl: "rate" UNIT "in" interval _NL
initial_decl: "initial" ":" conj _NL
interval: "[" signed "," signed "]"
signed: NUMBER | "-" NUMBER -> negative

action: "action" NAME "(" [NAME ("," NAME)*] ")" [FORWARD] _NL where? pre add delete? impl
where: "where" cond ("," cond)* _NL
cond: NAME "in" NAME     -> cond_in
    | NAME "!=" arg      -> cond_ne
    | NAME "=" arg       -> cond_eq
pre: "pre" ":" conj _NL
add: "add" ":" conj _NL
delete: "delete" ":" "conflicting" _NL
impl: "implementation" ":" _NL impl_item*
impl_item: "set" term _NL    -> set_cmd
         | literal _NL       -> rate_cmd

conj: "true"                          -> conj_true
    | literal ("and" _NL? literal)*
literal: expr rel expr
!rel: LE | GE | LT | GT | EQ

?expr: expr "+" product   -> plus
     | expr "-" product   -> minus
     | product
?product: NUMBER "*" atom -> scaled
        | atom
?atom: term
     | NUMBER             -> number
     | "-" atom           -> neg
     | "(" expr ")"
     | "rate" term        -> rate

term: NAME ["(" arg ("," arg)* ")"]
?arg: NAME | DOTTED

KIND: "quantity" | "sensor" | "parameter"
FORWARD: "forward"
LE: "<=" | "≤"
GE: ">=" | "≥"
LT: "<"
GT: ">"
EQ: "="
NAME: /[A-Za-z_][A-Za-z0-9_]*/
DOTTED: /[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)+/
UNIT: /[A-Za-z%°µ][A-Za-z0-9_\/^%°·*]*/
NUMBER: /\d+(\.\d*)?([eE][+-]?\d+)?|\.\d+([eE][+-]?\d+)?/
COMMENT: /#[^\n]*/
_NL: (/\r?\n[\t ]*/ | COMMENT)+

%ignore /[\t \f]+/
%ignore COMMENT
"""

# Human names for the terminals lark reports as expected (string terminals are shown as their text).
_TERMINAL_NAMES = dict(
    _NL="end of line", NAME="a name", DOTTED="a dotted name like Hip.x", UNIT="a unit", NUMBER="a number",
    LE="'<='", GE="'>='", LT="'<'", GT="'>'", EQ="'='", KIND="quantity/sensor/parameter", FORWARD="forward",
)  # fmt: skip


@cache
def _parser() -> Lark:
    return Lark(GRAMMAR, parser="lalr", propagate_positions=True, maybe_placeholders=True)


# How deep an expression may nest: a sum of this many terms, as many signs or parentheses in a row. The readers of
# the tree recurse once per level; far deeper than any constraint a domain states, far below Python's own limit.
MAX_NESTING = 200


def parse_tree(text: str, path: str) -> Tree:
    """The parse tree of ``text``; a syntax error, or an expression nested more than :data:`MAX_NESTING` deep, is an
    ``InputError`` naming ``path``, the line and column."""
    tree = _parse(text, path)
    _check_nesting(tree, path)
    return tree


def _check_nesting(tree: Tree, path: str) -> None:
    """Refuse a tree nested deeper than :data:`MAX_NESTING` (walked with an explicit stack: no recursion here)."""
    stack: list[tuple[Tree, int]] = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_NESTING + 10:  # the statement's own levels above its expression
            meta = node.meta
            where = SourceLocation(path, getattr(meta, "line", 0), getattr(meta, "column", 0))
            raise InputError(where, f"an expression nested more than {MAX_NESTING} deep (a sum of more than "
                             f"{MAX_NESTING} terms, or as many signs or parentheses in a row); split it with "
                             "defines")  # fmt: skip
        stack.extend((child, depth + 1) for child in node.children if isinstance(child, Tree))


def _parse(text: str, path: str) -> Tree:
    try:
        return _parser().parse(text if text.endswith("\n") else text + "\n")
    except lark.UnexpectedCharacters as exc:
        where = SourceLocation(path, exc.line, exc.column)
        # lark's class attribute ``pos_in_stream = None`` types it None; UnexpectedCharacters sets the int position
        word = _word_at(text, cast(int, exc.pos_in_stream))[1]
        what = f"{word!r}" if word[0].isalnum() or word[0] == "_" else f"character {word!r}"
        raise InputError(where, f"syntax error: unexpected {what}") from None
    except lark.UnexpectedToken as exc:
        token = exc.token
        if token.type == "$END":
            line = text.count("\n") + 1
            expected = sorted({_TERMINAL_NAMES.get(e, _literal_name(e)) for e in exc.expected})
            hint = f"; expected {', '.join(expected)}" if expected else ""
            raise InputError(SourceLocation(path, line), f"syntax error: unexpected end of file{hint}") from None
        expected = sorted({_TERMINAL_NAMES.get(e, _literal_name(e)) for e in exc.expected})
        start, word = _word_at(text, token.start_pos or 0)
        shown = "end of line" if token.type == "_NL" else repr(word)
        column = (token.column or 0) - ((token.start_pos or 0) - start)
        raise InputError(
            SourceLocation(path, token.line or 0, column),
            f"syntax error: unexpected {shown}; expected {', '.join(expected)}",
        ) from None
    except lark.UnexpectedInput as exc:  # pragma: no cover - other lark errors carry a position too
        raise InputError(SourceLocation(path, exc.line, exc.column), f"syntax error: {exc}") from None


def _word_at(text: str, pos: int) -> tuple[int, str]:
    """The whole word around ``pos``: a keyword glued to more letters ("forwards") is reported whole."""
    start = pos
    while start > 0 and (text[start - 1].isalnum() or text[start - 1] in "_.") and text[pos : pos + 1].isalnum():
        start -= 1
    match = re.match(r"[\w.]+|\S", text[start:])
    return start, match.group(0) if match else "end of file"


def _literal_name(terminal: str) -> str:
    """Lark names anonymous terminals (LPAR, __ANON_0, AND, ...); show the text they match instead."""
    try:
        pattern = _parser().get_terminal(terminal).pattern
    except KeyError:  # "$END" has no terminal definition
        return "end of file"
    return repr(pattern.value) if pattern.type == "str" else terminal
