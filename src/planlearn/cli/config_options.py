"""Command-line options generated from config dataclasses: one declaration of every setting.

:class:`ConfigOptions` names a config class and how its fields appear (a prefix such as ``envisage-``, fields left
out, nested configs whose fields join in, optional nested configs as ``--x/--no-x`` switches).
:func:`add_config_options` adds an option per field — its type from the annotation, its range or choices from the
field's :func:`~planlearn.config.knob`, its help from the field's docstring, its default from the config — and
:func:`config_from_args` builds the config back from the parsed arguments. Adding a field to a config adds its
option; nothing else needs editing.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from planlearn.config import Bounds, bounds_of, field_kind, knob_docs
from planlearn.errors import OptionError


@dataclass(frozen=True)
class ConfigOptions:
    """How one config's fields become options.

    Attributes:
        config: the config class (a dataclass).
        prefix: before each option's name (``envisage-`` → ``--envisage-budget``).
        names: options named otherwise than prefix + field (``{"budget": "budget"}`` keeps ``--budget``).
        omit: fields that are not options.
        nested: fields holding a config whose own fields join in (with their own prefix).
        switches: fields holding an optional config, as ``--x/--no-x``: on is the field's default config (or the
            class's defaults), off is None.
        types: fields whose values a parser of their own reads (an argparse type: ``post_width_m`` checked against
            the field limits).
        title: the options' group in ``--help`` (None: the parser's own list).
    """

    config: type
    prefix: str = ""
    names: Mapping[str, str] = field(default_factory=dict)
    omit: frozenset[str] = frozenset()
    nested: Mapping[str, ConfigOptions] = field(default_factory=dict)
    switches: frozenset[str] = frozenset()
    types: Mapping[str, Callable[[str], Any]] = field(default_factory=dict)
    title: str | None = None

    def flag(self, name: str) -> str:
        return "--" + self.names.get(name, self.prefix + name).replace("_", "-")

    def dest(self, name: str) -> str:
        return self.names.get(name, self.prefix + name).replace("-", "_")


def _number(kind: str, bounds: Bounds | None, optional: bool) -> Callable[[str], Any]:
    """An argparse type: a finite number (whole for ``int``) within the bounds; ``none`` where None is allowed."""

    def parse(text: str) -> Any:
        if optional and text.strip().lower() == "none":
            return None
        try:
            value: float = int(text) if kind == "int" else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'a whole number' if kind == 'int' else 'a number'}, "
                                             f"got {text!r}") from None  # fmt: skip
        if not math.isfinite(value) or (bounds is not None and bounds.problem(value, kind)):
            expected = bounds.describe(kind) if bounds is not None else "a finite number"
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return value

    parse.__name__ = kind  # what argparse calls the type in its messages
    return parse


def _help(doc: str, bounds: Bounds | None, kind: str, optional: bool, options: ConfigOptions) -> str:
    """The field's docstring (its first paragraph) with ``name`` of a sibling field shown as its option, and the
    range where the docstring does not say it."""
    first = doc.split("\n\n", 1)[0].replace("\n", " ") if doc else ""
    names = {f.name for f in dataclasses.fields(options.config)}
    first = re.sub(r"``([^`]+)``", lambda m: options.flag(m[1]) if m[1] in names else m[1], first)
    if bounds is not None and bounds.choices is None and kind in ("int", "float"):
        first += f" [{bounds.describe(kind)}{'; none: unset' if optional else ''}]"
    elif optional and kind in ("int", "float"):
        first += " [none: unset]"
    return first.replace("%", "%%")


def add_config_options(parser: Any, options: ConfigOptions, defaults: Any | None = None) -> None:
    """Add an option for every field of ``options.config`` (see :class:`ConfigOptions`) to ``parser`` (a parser or
    an argument group); ``defaults`` (a config instance) gives the defaults shown and used, else the class's."""
    base = defaults if defaults is not None else options.config()
    target: Any = parser.add_argument_group(options.title) if options.title else parser
    docs = knob_docs(options.config)
    for f in dataclasses.fields(options.config):
        if f.name in options.omit:
            continue
        value = getattr(base, f.name)
        if f.name in options.nested:
            add_config_options(target, options.nested[f.name], value)
            continue
        doc = docs.get(f.name, "")
        if not doc:
            raise TypeError(f"{options.config.__name__}.{f.name} has no docstring: say what the setting means")
        flag, dest = options.flag(f.name), options.dest(f.name)
        if f.name in options.switches:
            target.add_argument(flag, dest=dest, action=argparse.BooleanOptionalAction, default=value is not None,
                                help=_help(doc, None, "", False, options))  # fmt: skip
            continue
        kind, optional = field_kind(f)
        bounds = bounds_of(f)
        if kind == "bool":
            target.add_argument(flag, dest=dest, action=argparse.BooleanOptionalAction, default=value,
                                help=_help(doc, None, kind, False, options))  # fmt: skip
        elif kind == "str" and bounds is not None and bounds.choices is not None:
            target.add_argument(flag, dest=dest, choices=bounds.choices, default=value,
                                help=_help(doc, bounds, kind, optional, options))  # fmt: skip
        elif kind in ("int", "float"):
            parse = options.types.get(f.name) or _number(kind, bounds, optional)
            target.add_argument(flag, dest=dest, type=parse, default=value,
                                metavar=kind.upper() if kind == "int" else "X",
                                help=_help(doc, bounds, kind, optional, options))  # fmt: skip
        elif kind == "str":
            target.add_argument(flag, dest=dest, default=value, help=_help(doc, bounds, kind, optional, options))
        else:
            raise TypeError(f"{options.config.__name__}.{f.name}: a {f.type} is not an option; omit it or nest it")


def config_from_args(args: argparse.Namespace, options: ConfigOptions, defaults: Any | None = None) -> Any:
    """The config the parsed options describe, on top of ``defaults`` (else the class's defaults); a value the
    config refuses is an :class:`~planlearn.errors.OptionError` naming the options."""
    base = defaults if defaults is not None else options.config()
    values: dict[str, Any] = {}
    for f in dataclasses.fields(options.config):
        if f.name in options.omit:
            continue
        current = getattr(base, f.name)
        if f.name in options.nested:
            values[f.name] = config_from_args(args, options.nested[f.name], current)
        elif f.name in options.switches:
            on = getattr(args, options.dest(f.name))
            values[f.name] = (current if current is not None else _field_default(f)) if on else None
        else:
            values[f.name] = getattr(args, options.dest(f.name))
    try:
        return dataclasses.replace(base, **values)
    except ValueError as exc:
        flags = ", ".join(options.flag(n) for n in values if n not in options.nested)
        raise OptionError(f"{exc} (options {flags})") from None


def _field_default(f: dataclasses.Field[Any]) -> Any:
    if f.default_factory is not dataclasses.MISSING:
        made = f.default_factory()
        if made is not None:
            return made
    raise TypeError(f"the switch {f.name!r} needs a default config to turn on")
