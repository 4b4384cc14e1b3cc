"""A setting declared once: its default and its range in the field, what it means in the docstring below it.

A config is a frozen dataclass. A field made with :func:`knob` carries its range or choices; the string literal
under the field (an attribute docstring, which the API reference shows) says what the setting means and in which
unit. :func:`check_knobs` refuses a value out of range, naming the config, the field and what was expected;
:func:`knob_docs` reads the docstrings; the command line builds its options from the same fields
(``planlearn.cli.config_options``), so a setting added to a config is an option with its help and default.

Examples:
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Search:
    ...     budget: int = knob(20, low=1, high=10_000)
    ...     '''Expansions per decision.'''
    ...
    ...     def __post_init__(self) -> None:
    ...         check_knobs(self)
    >>> Search(0)
    Traceback (most recent call last):
    ...
    ValueError: Search.budget must be a whole number from 1 to 10000, got 0
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import itertools
import math
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Bounds:
    """What a setting may be: numbers within ``low``–``high`` (``above``/``below``: strictly), or one of
    ``choices``; ``None`` too where the field's type allows it."""

    low: float | None = None
    high: float | None = None
    above: float | None = None
    below: float | None = None
    choices: tuple[str, ...] | None = None

    def describe(self, kind: str) -> str:
        """``a whole number from 1 to 100`` / ``a number > 0`` / ``one of a, b``."""
        if self.choices is not None:
            return "one of " + ", ".join(self.choices)
        what = "a whole number" if kind == "int" else "a number"
        if self.low is not None and self.high is not None:
            return f"{what} from {_num(self.low)} to {_num(self.high)}"
        conditions = [f"{sign} {_num(v)}" for sign, v in (("≥", self.low), (">", self.above), ("≤", self.high),
                                                          ("<", self.below)) if v is not None]  # fmt: skip
        return " ".join([what, " and ".join(conditions)]) if conditions else what

    def problem(self, value: Any, kind: str) -> bool:
        """True when ``value`` is not what the bounds allow for a field of type ``kind`` (``int``, ``float``,
        ``str``, or ``""`` for a tuple of names: each one of ``choices``)."""
        if self.choices is not None:
            names = value if kind == "" and isinstance(value, tuple) else (value,)
            return any(name not in self.choices for name in names)
        if isinstance(value, bool) or not isinstance(value, int | float):
            return True
        if kind == "int" and not isinstance(value, int):
            return True
        try:
            if not math.isfinite(value):
                return True
        except OverflowError:  # an integer too large for a float (10**400) is no setting's value
            return True
        return any((
            self.low is not None and value < self.low, self.high is not None and value > self.high,
            self.above is not None and value <= self.above, self.below is not None and value >= self.below,
        ))  # fmt: skip


def _num(value: float) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else f"{value:g}"


def knob(
    default: Any = dataclasses.MISSING,
    *,
    low: float | None = None,
    high: float | None = None,
    above: float | None = None,
    below: float | None = None,
    choices: Sequence[str] | None = None,
    factory: Callable[[], Any] | None = None,
) -> Any:
    """A dataclass field with its bounds: ``budget: int = knob(20, low=1, high=10_000)``.

    Args:
        default: the default value (or ``factory`` for a mutable or computed one).
        low: the least value allowed.
        high: the greatest value allowed.
        above: values must be greater than this.
        below: values must be less than this.
        choices: the names allowed (a text setting).
        factory: makes the default.

    Returns:
        The field, for a frozen dataclass whose ``__post_init__`` calls :func:`check_knobs`.
    """
    bounds = Bounds(low, high, above, below, tuple(choices) if choices is not None else None)
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata={"bounds": bounds})
    return dataclasses.field(default=default, metadata={"bounds": bounds})


def field_kind(field: dataclasses.Field[Any]) -> tuple[str, bool]:
    """A field's scalar type (``bool``, ``int``, ``float``, ``str``, or ``""`` for anything else) and whether
    ``None`` is allowed, from its annotation."""
    annotation = field.type if isinstance(field.type, str) else getattr(field.type, "__name__", str(field.type))
    parts = [p.strip() for p in annotation.split("|")]
    optional = "None" in parts
    rest = [p for p in parts if p != "None"]
    kind = rest[0] if len(rest) == 1 and rest[0] in ("bool", "int", "float", "str") else ""
    return kind, optional


def bounds_of(field: dataclasses.Field[Any]) -> Bounds | None:
    bounds = field.metadata.get("bounds")
    return bounds if isinstance(bounds, Bounds) else None


def check_knobs(config: Any) -> None:
    """Refuse a config whose :func:`knob` fields are out of their bounds.

    Raises:
        ValueError: ``EnvisageConfig.budget must be a whole number from 1 to 100000, got 0``.
    """
    for f in dataclasses.fields(config):
        bounds = bounds_of(f)
        if bounds is None:
            continue
        value = getattr(config, f.name)
        kind, optional = field_kind(f)
        if value is None and optional:
            continue
        if bounds.problem(value, kind):
            allowed = bounds.describe(kind) + (" or None" if optional else "")
            raise ValueError(f"{type(config).__name__}.{f.name} must be {allowed}, got {value!r}")


def knob_docs(config: type) -> dict[str, str]:
    """The attribute docstrings of a dataclass's fields (the string literal under each), by field name; the
    docstrings of the classes it derives from too."""
    docs: dict[str, str] = {}
    for cls in reversed(config.__mro__):
        if cls is object or not dataclasses.is_dataclass(cls):
            continue
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
        except (OSError, TypeError):  # no source (a class made at run time): no docstrings
            continue
        body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
        for node, after in itertools.pairwise(body):
            if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and _is_text(after):
                docs[node.target.id] = inspect.cleandoc(after.value.value)  # type: ignore[attr-defined]
    return docs


def _is_text(node: ast.stmt) -> bool:
    return isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)
