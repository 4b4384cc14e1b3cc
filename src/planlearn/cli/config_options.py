"""Command-line options generated from config dataclasses: one declaration of every setting.

:class:`ConfigOptions` names a config class and how its fields appear (a prefix such as ``envisage-``, fields left
out, nested configs whose fields join in, optional nested configs as ``--x/--no-x`` switches, fields whose default
comes from elsewhere — the robot's own target, a preset —, a unit the command line takes instead of the field's,
metavars).
:func:`add_config_options` adds an option per field — its type from the annotation, its range or choices from the
field's :func:`~planlearn.config.knob`, its help from the field's docstring, its default from the config; a tuple of
names (``tuple[str, ...]``) is ``--x A B …`` — and :func:`config_from_args` builds the config back from the parsed
arguments. Adding a field to a config adds its
option; nothing else needs editing.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

from planlearn.cli.argtypes import Number
from planlearn.config import Bounds, bounds_of, field_kind, knob_docs
from planlearn.errors import OptionError


@dataclass(frozen=True)
class Scaled:
    """A field the command line takes in another unit: ``--tilt-deg`` for ``tilt_rad`` (value × ``factor``)."""

    flag: str
    factor: float
    unit: str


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
            the field limits; a field of another type than a number or text, read whole: a pattern mix).
        inherit: fields whose default comes from the config the options are applied to (the robot's own target, a
            preset): unset, they keep it; ``inherit_help`` says where it comes from.
        inherit_help: what an inherited default is, for ``--help`` (one text for all, or each field's).
        scaled: fields the command line takes in another unit.
        title: the options' group in ``--help`` (None: the parser's own list).
        metavars: the value's name in ``--help``, by field (``WxH``; the default is ``INT``/``X`` for numbers).
    """

    config: type
    prefix: str = ""
    names: Mapping[str, str] = field(default_factory=dict)
    omit: frozenset[str] = frozenset()
    nested: Mapping[str, ConfigOptions] = field(default_factory=dict)
    switches: frozenset[str] = frozenset()
    types: Mapping[str, Callable[[str], Any]] = field(default_factory=dict)
    inherit: frozenset[str] = frozenset()
    inherit_help: str | Mapping[str, str] = "the preset's"
    scaled: Mapping[str, Scaled] = field(default_factory=dict)
    title: str | None = None
    metavars: Mapping[str, str] = field(default_factory=dict)

    def flag(self, name: str) -> str:
        if name in self.scaled:
            return "--" + self.scaled[name].flag
        return "--" + self.names.get(name, self.prefix + name).replace("_", "-")

    def dest(self, name: str) -> str:
        return self.flag(name).removeprefix("--").replace("-", "_")


def _number(kind: str, bounds: Bounds | None, optional: bool, factor: float = 1.0) -> Number:
    """An argparse type: a finite number (whole for ``int``) whose value × ``factor`` is within the bounds;
    ``none`` where None is allowed."""
    return Number(kind, bounds if bounds is not None else Bounds(), optional, factor)


def field_number(config: type, name: str) -> Number:
    """The argparse type of one field's number where the option is a command's own (``gait export-scene
    --mass-scale``): the field's range, in its unit."""
    f = next(f for f in dataclasses.fields(config) if f.name == name)
    kind, optional = field_kind(f)
    return _number(kind, bounds_of(f), optional)


def _help(doc: str, kind: str, optional: bool, options: ConfigOptions, name: str) -> str:
    """The field's docstring (its first paragraph) with ``name`` of a sibling field shown as its option, and the
    range where the docstring does not say it."""
    first = doc.split("\n\n", 1)[0].replace("\n", " ") if doc else ""
    names = {f.name for f in dataclasses.fields(options.config)}
    first = re.sub(r"``([^`]+)``", lambda m: options.flag(m[1]) if m[1] in names else m[1], first)
    first = re.sub(r"\bNone\b", "none", first)  # what the command line takes for Python's None
    bounds = bounds_of(next(f for f in dataclasses.fields(options.config) if f.name == name))
    scaled = options.scaled.get(name)
    if scaled is not None:
        first += f" (here in {scaled.unit})"
    own = options.types.get(name)
    if isinstance(own, Number):  # a range of the option's own (the field limits'): it is what the option takes
        first += f" [{own.expected}{'; none: unset' if optional else ''}]"
    elif bounds is not None and bounds.choices is None and kind in ("int", "float"):
        shown = _number(kind, bounds, optional, scaled.factor if scaled else 1.0).expected
        first += f" [{shown}{'; none: unset' if optional else ''}]"
    elif optional and kind in ("int", "float"):
        first += " [none: unset]"
    if name in options.inherit:
        where = options.inherit_help if isinstance(options.inherit_help, str) else options.inherit_help[name]
        first += f" (default: {where})"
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
        kind, optional = field_kind(f)
        shown = _help(doc, kind, optional, options, f.name)
        default = None if f.name in options.inherit else value
        scaled = options.scaled.get(f.name)
        if scaled is not None and default is not None:
            default = default / scaled.factor
        if f.name in options.switches:
            target.add_argument(flag, dest=dest, action=argparse.BooleanOptionalAction, default=value is not None,
                                help=shown)  # fmt: skip
            continue
        bounds, metavar = bounds_of(f), options.metavars.get(f.name)
        if kind == "bool":
            target.add_argument(flag, dest=dest, action=argparse.BooleanOptionalAction, default=default, help=shown)
        elif kind == "str" and bounds is not None and bounds.choices is not None:
            target.add_argument(flag, dest=dest, choices=bounds.choices, default=default, help=shown)
        elif kind in ("int", "float"):
            parse = options.types.get(f.name) or _number(kind, bounds, optional, scaled.factor if scaled else 1.0)
            target.add_argument(flag, dest=dest, type=parse, default=default, help=shown,
                                metavar=metavar or (kind.upper() if kind == "int" else "X"))  # fmt: skip
        elif kind == "str":
            target.add_argument(flag, dest=dest, type=options.types.get(f.name, str), default=default, help=shown,
                                metavar=metavar)  # fmt: skip
        elif _is_names(f):
            choices = bounds.choices if bounds is not None else None
            listed = f" (any of {', '.join(choices)})" if choices and metavar else ""
            target.add_argument(flag, dest=dest, nargs="+", choices=choices, default=default, help=shown + listed,
                                metavar=metavar)  # fmt: skip
        elif f.name in options.types:
            target.add_argument(flag, dest=dest, type=options.types[f.name], default=default, help=shown,
                                metavar=metavar)  # fmt: skip
        else:
            raise TypeError(f"{options.config.__name__}.{f.name}: a {f.type} is not an option; omit it or nest it")


def config_from_args(args: argparse.Namespace, options: ConfigOptions, defaults: Any | None = None) -> Any:
    """The config the parsed options describe, on top of ``defaults`` (else the class's defaults); a value the
    config refuses is an :class:`~planlearn.errors.OptionError` naming the options."""
    base = defaults if defaults is not None else options.config()
    values: dict[str, object] = {}
    for f in dataclasses.fields(options.config):
        if f.name in options.omit:
            continue
        current = getattr(base, f.name)
        if f.name in options.nested:
            values[f.name] = config_from_args(args, options.nested[f.name], current)
            continue
        given = getattr(args, options.dest(f.name))
        if f.name in options.switches:
            values[f.name] = (current if current is not None else _field_default(f)) if given else None
        elif given is None and f.name in options.inherit:
            continue  # unset: the base's own value
        else:
            scaled = options.scaled.get(f.name)
            value = given * scaled.factor if scaled is not None and given is not None else given
            values[f.name] = tuple(value) if _is_names(f) and value is not None else value
    try:
        return dataclasses.replace(base, **values)
    except ValueError as exc:
        flags = ", ".join(options.flag(n) for n in values if n not in options.nested)
        raise OptionError(f"{exc} (options {flags})") from None


def declared(config: type) -> SimpleNamespace:
    """A config's declared defaults, unchecked: the ``defaults`` of :func:`add_config_options` where the class's own
    do not make a config (``HeightMapConfig()`` needs a height scale, ``CompareConfig()``'s learners their
    packages)."""
    return SimpleNamespace(**{f.name: f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
                              for f in dataclasses.fields(config)})  # fmt: skip


def given_flags(args: argparse.Namespace, options: ConfigOptions, names: Sequence[str]) -> list[str]:
    """The options of ``names`` (fields) the command line set to something else than their default."""
    defaults = options.config()
    out = []
    for name in names:
        value = getattr(args, options.dest(name))
        if (name in options.inherit and value is not None) or value != getattr(defaults, name):
            out.append(options.flag(name))
    return out


def add_aliases(parser: Any, options: ConfigOptions, aliases: Mapping[str, tuple[str, Any]]) -> None:
    """Other names of a setting's value (``--unconstrained`` for ``--no-constrained``): old flag → (field, value)."""
    for old, (name, value) in aliases.items():
        shown = f"{options.flag(name)} {value}" if not isinstance(value, bool) else (
            options.flag(name) if value else "--no-" + options.flag(name).removeprefix("--"))  # fmt: skip
        parser.add_argument(old, dest=options.dest(name), action="store_const", const=value,
                            help=f"the same as {shown}")  # fmt: skip


class Renamed(argparse.Action):
    """An option that was renamed: refused, naming its new name (a user's script says what to change)."""

    def __init__(self, option_strings: list[str], dest: str, new: str = "", **kwargs: Any) -> None:
        self.new = new
        super().__init__(option_strings, dest, nargs=0, help=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:  # fmt: skip
        parser.error(f"{option_string} is now {self.new}")


def add_renamed(parser: argparse.ArgumentParser, renamed: Mapping[str, str]) -> None:
    """Options that were renamed (old → new, e.g. ``--unconstrained`` → ``--no-constrained``): each refused with
    its new name."""
    for old, new in renamed.items():
        parser.add_argument(old, action=Renamed, new=new)


def _is_names(f: dataclasses.Field[Any]) -> bool:
    """A field of names, ``tuple[str, ...]``: an option of one or more values."""
    return str(f.type).replace(" ", "") in ("tuple[str,...]", "tuple[str,...]|None")


def _field_default(f: dataclasses.Field[Any]) -> Any:
    if f.default_factory is not dataclasses.MISSING:
        made = f.default_factory()
        if made is not None:
            return made
    raise TypeError(f"the switch {f.name!r} needs a default config to turn on")
