"""Options generated from the config dataclasses: one declaration of every setting, every option with help and its
default, values refused at the boundary naming the option and the range."""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass

import pytest

from parsers import subcommand
from planlearn.cli.config_options import ConfigOptions, add_config_options, config_from_args, declared
from planlearn.cli.main import DefaultsFormatter, build_parser
from planlearn.cli.options import ENVISAGE_OPTIONS, FIELD_OPTIONS, INSTRUCTOR_OPTIONS, WORLD_OPTIONS
from planlearn.config import check_knobs, knob, knob_docs
from planlearn.errors import OptionError
from planlearn.terrain.control.envisage import EnvisageConfig


@dataclass(frozen=True)
class Search:
    """A config of the test's own."""

    budget: int = knob(20, low=1, high=1000)
    """Expansions per decision."""
    greedy: bool = False
    """Expand the best child only."""
    horizon_m: float | None = knob(None, above=0.0, high=10.0)
    """How far ahead (metres)."""
    order: str = knob("dive", choices=("none", "dive"))
    """How the prior orders ``budget``'s expansions."""

    def __post_init__(self) -> None:
        check_knobs(self)


@dataclass(frozen=True)
class MoreSearch(Search):
    """The same config with one more setting: it needs nothing but the field and its docstring."""

    patience: int = knob(3, low=0, high=100)
    """Decisions to wait before giving up."""


def _parser(options: ConfigOptions) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="t", formatter_class=DefaultsFormatter)
    add_config_options(p, options)
    return p


def test_a_field_added_to_a_config_is_an_option_with_help_and_default() -> None:
    before = _parser(ConfigOptions(Search, prefix="s-"))
    after = _parser(ConfigOptions(MoreSearch, prefix="s-"))
    added = {a.dest for a in after._actions} - {a.dest for a in before._actions}
    assert added == {"s_patience"}
    text = " ".join(after.format_help().split())
    assert "--s-patience INT" in text and "Decisions to wait before giving up. [a whole number from 0 to 100]" in text
    assert "(default: 3)" in text and "(default: none)" in text, "every default shown, None as none"
    config = config_from_args(after.parse_args(["--s-patience", "7", "--s-greedy", "--s-horizon-m", "2.5"]),
                              ConfigOptions(MoreSearch, prefix="s-"))  # fmt: skip
    assert config == MoreSearch(patience=7, greedy=True, horizon_m=2.5)
    assert "--s-budget" in text.split("How the prior orders")[1], "a sibling field is named by its option"


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["--s-budget", "0"], "argument --s-budget: expected a whole number from 1 to 1000, got '0'"),
        (["--s-budget", "2.5"], "argument --s-budget: expected a whole number from 1 to 1000, got '2.5'"),
        (["--s-horizon-m", "nan"], "argument --s-horizon-m: expected a number > 0 and ≤ 10, got 'nan'"),
        (["--s-horizon-m", "1e300"], "argument --s-horizon-m: expected a number > 0 and ≤ 10, got '1e300'"),
        (["--s-order", "x"], "argument --s-order: invalid choice: 'x'"),
    ],
)
def test_a_value_out_of_range_is_refused_naming_the_option(argv: list[str], expected: str, capsys) -> None:
    with pytest.raises(SystemExit):
        _parser(ConfigOptions(Search, prefix="s-")).parse_args(argv)
    assert expected in capsys.readouterr().err


def test_a_value_the_config_refuses_is_one_line_naming_the_options() -> None:
    @dataclass(frozen=True)
    class Pair:
        low: int = knob(1, low=0, high=10)
        """The lower end."""
        high: int = knob(2, low=0, high=10)
        """The upper end."""

        def __post_init__(self) -> None:
            if self.low > self.high:
                raise ValueError("Pair: low is above high")

    options = ConfigOptions(Pair)
    with pytest.raises(OptionError, match=r"Pair: low is above high \(options --low, --high\)"):
        config_from_args(_parser(options).parse_args(["--low", "5", "--high", "3"]), options)


def test_a_field_without_a_docstring_is_refused_when_the_parser_is_built() -> None:
    @dataclass(frozen=True)
    class Bare:
        budget: int = 3

    with pytest.raises(TypeError, match=r"Bare\.budget has no docstring"):
        _parser(ConfigOptions(Bare))


def _fields(options: ConfigOptions) -> set[str]:
    out = set()
    for f in dataclasses.fields(options.config):
        if f.name in options.omit:
            continue
        out |= _fields(options.nested[f.name]) if f.name in options.nested else {options.flag(f.name)}
    return out


def test_every_field_of_the_terrain_configs_is_an_option_of_evaluate() -> None:
    flags = {s for a in subcommand("terrain", "evaluate")._actions for s in a.option_strings}
    for options in (ENVISAGE_OPTIONS, INSTRUCTOR_OPTIONS, WORLD_OPTIONS, FIELD_OPTIONS):
        assert _fields(options) <= flags, sorted(_fields(options) - flags)
    # the names users' scripts have used keep working
    assert {"--budget", "--weight", "--envisage-budget", "--envisage-carve", "--envisage-identify",
            "--world-friction-scale", "--actuation-noise", "--pallets", "--post-width-m"} <= flags  # fmt: skip


def test_every_option_of_every_command_has_help_and_shows_its_default() -> None:
    def walk(parser: argparse.ArgumentParser, path: str):  # type: ignore[no-untyped-def]
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    yield from walk(sub, f"{path} {name}")
            else:
                yield path, parser, action

    missing, undefaulted = [], []
    for path, parser, action in walk(build_parser(), "planlearn"):
        if not action.option_strings or action.help == argparse.SUPPRESS:
            continue
        if not action.help:
            missing.append(f"{path} {action.option_strings[0]}")
        shown = parser._get_formatter()._get_help_string(action)  # what --help prints for it
        flag = isinstance(action, argparse._StoreConstAction | argparse._HelpAction
                          | argparse._VersionAction)  # fmt: skip
        if not flag and "default" not in shown.lower():
            undefaulted.append(f"{path} {action.option_strings[0]}")
    assert not missing, missing
    assert not undefaulted, undefaulted


def test_the_configs_say_what_every_setting_means() -> None:
    for options in (ENVISAGE_OPTIONS, INSTRUCTOR_OPTIONS, WORLD_OPTIONS, FIELD_OPTIONS):
        docs = knob_docs(options.config)
        assert {f.name for f in dataclasses.fields(options.config)} <= set(docs), options.config.__name__
    assert "envisaged" in knob_docs(EnvisageConfig)["model_timestep_s"]


@dataclass(frozen=True)
class Span:
    low: int
    high: int


def _span(text: str) -> Span:
    low, _, high = text.partition(":")
    return Span(int(low), int(high))


@dataclass(frozen=True)
class Picks:
    """Names, a value a parser of its own reads, a default from elsewhere."""

    names: tuple[str, ...] = knob(("a",), choices=("a", "b", "c"))
    """The names picked."""
    span: Span | None = None
    """The rows to look at (none: all)."""
    depth: int = knob(3, low=1)
    """How deep."""

    def __post_init__(self) -> None:
        check_knobs(self)


PICKS = ConfigOptions(Picks, types={"span": _span}, metavars={"names": "NAME", "span": "LO:HI"},
                      inherit=frozenset({"depth"}), inherit_help={"depth": "3; --quick 1"})  # fmt: skip


def test_names_a_value_of_its_own_type_and_an_inherited_default_are_options() -> None:
    parser = _parser(PICKS)
    text = " ".join(parser.format_help().split())
    assert "--names NAME [NAME ...] The names picked. (any of a, b, c) (default: a)" in text
    assert "--span LO:HI The rows to look at (none: all). (default: none)" in text
    assert "--depth INT How deep. [a whole number ≥ 1] (default: 3; --quick 1)" in text
    args = parser.parse_args(["--names", "b", "c", "--span", "1:2"])
    assert config_from_args(args, PICKS) == Picks(names=("b", "c"), span=Span(1, 2))
    assert config_from_args(parser.parse_args(["--depth", "5"]), PICKS, Picks(depth=1)) == Picks(depth=5)
    assert config_from_args(parser.parse_args([]), PICKS, Picks(depth=1)) == Picks(depth=1), "inherited when unset"
    with pytest.raises(ValueError, match=r"Picks\.names must be one of a, b, c, got \('d',\)"):
        Picks(names=("d",))


@pytest.mark.parametrize(
    ("argv", "expected"),
    [(["--names", "d"], "invalid choice: 'd'"), (["--depth", "1_0"], "expected a whole number ≥ 1, got '1_0'")],
)
def test_a_name_or_a_number_is_refused_naming_the_option(argv: list[str], expected: str, capsys) -> None:
    with pytest.raises(SystemExit):
        _parser(PICKS).parse_args(argv)
    assert expected in capsys.readouterr().err


def test_a_config_whose_defaults_refuse_shows_its_declared_defaults() -> None:
    @dataclass(frozen=True)
    class Either:
        scale: float | None = knob(None, above=0.0)
        """Metres per level."""
        top: float | None = knob(None, above=0.0)
        """The top level's height."""

        def __post_init__(self) -> None:
            if (self.scale is None) == (self.top is None):
                raise ValueError("give a scale or a top")

    with pytest.raises(ValueError, match="give a scale or a top"):
        _parser(ConfigOptions(Either))
    parser = argparse.ArgumentParser(formatter_class=DefaultsFormatter)
    add_config_options(parser, ConfigOptions(Either), declared(Either))
    assert config_from_args(parser.parse_args(["--top", "2"]), ConfigOptions(Either), Either(scale=1.0)) == Either(
        top=2.0
    )
