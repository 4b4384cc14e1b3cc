"""Every number a command line takes has a range that fits its meaning, checked by argparse at the boundary: a value
just past either bound, ``1e300`` or ``99999999999`` is one line naming the option and the range (exit 2), and the
default is inside. The walk covers every option of every command, so a new option without a range fails here."""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.cli.argtypes import Number
from planlearn.config import Bounds

Option = tuple[str, argparse.Action]  # "planlearn gait learn --seed", its action
ABSURD = ("1e300", "-1e300", "99999999999", "-99999999999")


@cache
def parsers() -> tuple[tuple[str, argparse.ArgumentParser], ...]:
    """The two command lines, built once: ``planlearn`` and the benchmarks'."""
    from planlearn.cli.bench import build_parser as bench_parser
    from planlearn.cli.main import build_parser

    return ("planlearn", build_parser()), ("python -m planlearn.bench", bench_parser())


def _options(parser: argparse.ArgumentParser, where: str) -> Iterator[Option]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, f"{where} {name}")
        elif action.option_strings and action.type is not None:
            yield f"{where} {action.option_strings[0]}", action


def _reads_a_number(parse: Any) -> bool:
    """A type that reads numbers, whatever it is (a Number, ``int``, a function of its own)."""
    if isinstance(parse, Number) or parse in (int, float):
        return True
    for text in ("1", "0.5"):
        try:
            value = parse(text)
        except (argparse.ArgumentTypeError, ValueError, TypeError):
            continue
        if isinstance(value, int | float) and not isinstance(value, bool):
            return True
    return False


@cache
def numeric_options() -> tuple[Option, ...]:
    return tuple(
        (where, action) for prog, parser in parsers() for where, action in _options(parser, prog)
        if _reads_a_number(action.type)
    )  # fmt: skip


def _limits(number: Number) -> tuple[float | None, bool, float | None, bool]:
    """The least and greatest values in the option's unit, and whether each is allowed itself."""
    b = number.bounds
    low = b.low if b.low is not None else b.above
    high = b.high if b.high is not None else b.below
    return (
        None if low is None else low / number.factor, b.low is not None,
        None if high is None else high / number.factor, b.high is not None,
    )  # fmt: skip


def _past(number: Number) -> list[str]:
    """Texts of values just past each bound (in the option's unit)."""
    low, low_in, high, high_in = _limits(number)
    assert low is not None and high is not None
    if number.kind == "int":
        return [str(math.ceil(low) - 1 if low_in or low != int(low) else int(low)),
                str(math.floor(high) + 1 if high_in or high != int(high) else int(high))]  # fmt: skip
    below = low - max(abs(low), 1.0) * 1e-9 if low_in or number.factor != 1.0 else low
    above = high + max(abs(high), 1.0) * 1e-9 if high_in or number.factor != 1.0 else high
    return [repr(below), repr(above)]


def test_the_walk_finds_the_options() -> None:
    found = {where for where, _ in numeric_options()}
    assert len(found) > 300, len(found)
    for where in ("planlearn gait export-scene --friction-scale", "planlearn terrain generate --cols",
                  "planlearn robot check --move-deg", "planlearn terrain import-ply --origin",
                  "python -m planlearn.bench --workers"):  # fmt: skip
        assert where in found


def test_every_numeric_option_is_a_number_with_two_finite_bounds() -> None:
    unbounded = []
    for where, action in numeric_options():
        if not isinstance(action.type, Number):
            unbounded.append(f"{where}: {action.type!r} is not a Number")
            continue
        low, _, high, _ = _limits(action.type)
        if low is None or high is None or not (math.isfinite(low) and math.isfinite(high)):
            unbounded.append(f"{where}: {action.type.expected}")
    assert not unbounded, "options without a range:\n" + "\n".join(unbounded)


def _refusal(number: Number, text: str) -> str | None:
    """What is wrong with how ``number`` treats ``text``, a value it must refuse (None: refused as it should)."""
    try:
        value = number(text)
    except argparse.ArgumentTypeError as exc:
        expected = f"expected {number.expected}, got {text!r}"
        return None if str(exc) == expected else f"refuses {text} saying {exc!s}, not {expected!r}"
    return f"accepts {text} as {value!r}"


def _default_problem(number: Number, default: Any) -> str | None:
    values = default if isinstance(default, list | tuple) else [default]
    for value in values:
        if value is None:  # unset: the config's own (its knobs check it), or none where the option allows it
            continue
        try:
            parsed = number(str(value))
        except argparse.ArgumentTypeError as exc:
            return f"refuses its default {value!r}: {exc}"
        if not math.isclose(parsed, value, rel_tol=1e-12):
            return f"reads its default {value!r} as {parsed!r}"
    return None


def test_past_each_bound_and_absurd_values_are_refused_and_the_default_is_accepted() -> None:
    problems = []
    for where, action in numeric_options():
        number = action.type
        assert isinstance(number, Number), where  # the test above names it
        for text in (*_past(number), *ABSURD, "1" + "0" * 400, "nan", "inf", "1_0"):
            problem = _refusal(number, text)
            if problem is not None:
                problems.append(f"{where}: {problem}")
        problem = _default_problem(number, action.default)
        if problem is not None:
            problems.append(f"{where}: {problem}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["gait", "export-scene", "--out", "s", "--friction-scale", "1e300"],
         "gait export-scene: error: argument --friction-scale: expected a number from 0.1 to 10, got '1e300'"),
        (["gait", "export-scene", "--out", "s", "--mass-scale", "0.05"],
         "argument --mass-scale: expected a number from 0.1 to 10, got '0.05'"),
        (["terrain", "generate", "--out", "f.csv", "--cols", "99999999999"],
         "argument --cols: expected a whole number from 1 to 1000, got '99999999999'"),
        (["gait", "experiment", "--workers", "99999999999"],
         "argument --workers: expected a whole number from 1 to 256, got '99999999999'"),
        (["gait", "space", "--samples", "99999999999"], "argument --samples: expected a whole number from 1 to"),
        (["gait", "learn", "--seed", "4294967296"],
         "argument --seed: expected a whole number from 0 to 4294967295, got '4294967296'"),
        (["terrain", "import-ply", "c.ply", "--out", "f.csv", "--rows", "2", "--cols", "2", "--yaw-deg", "1e300"],
         "argument --yaw-deg: expected a number from -360 to 360, got '1e300'"),
        (["gait", "plan", "--plan-time-limit-s", "1e300"],
         "argument --plan-time-limit-s: expected a number > 0 and ≤ 86400, got '1e300'"),
        (["gait", "video", "--out", "v.mp4", "--video-width", "99999999999"],
         "argument --video-width: expected a whole number from 16 to 8192, got '99999999999'"),
        (["gait", "learn", "--video-hold-end-s", "1e300"], "argument --video-hold-end-s: expected a number from 0 to"),
        (["terrain", "generate", "--out", "f.csv", "--max-units", "99999999999"],
         "argument --max-units: expected a whole number from 1 to 1000, got '99999999999'"),
        (["terrain", "generate", "--out", "f.csv", "--pallets", "99999999999"], "argument --pallets: expected a whole"),
        (["terrain", "import-png", "m.png", "--out", "f.csv", "--height-scale-m", "1e300"],
         "argument --height-scale-m: expected a number > 0 and ≤ 1, got '1e300'"),
        (["terrain", "generate", "--out", "f.csv", "--pattern-mix", "random=4,rubble=99999999999"],
         "argument --pattern-mix: the weight of 'rubble' must be a whole number from 1 to 1000, got '99999999999'"),
        (["robot", "check", "r.toml", "--move-deg", "40"], "argument --move-deg: expected a number > 0 and ≤ 15,"),
        (["robot", "check", "r.toml", "--speed", "3"], "argument --speed: expected a number > 0 and ≤ 2, got '3'"),
        (["robot", "timing", "r.toml", "--ticks", "1001"], "argument --ticks: expected a whole number from 1 to 1000,"),
        (["gait", "learn", "--backlash-deg", "12"], "argument --backlash-deg: expected a number from 0 to 11.4592,"),
    ],
)  # fmt: skip
def test_a_value_out_of_range_is_one_line_naming_the_option_and_its_range(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exited:
        parsers()[0][1].parse_args(argv)
    assert exited.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert message in lines[-1] and lines[-1].startswith("planlearn ") and "Traceback" not in "\n".join(lines)
    assert not list(tmp_path.iterdir()), "refused before anything was written"


def test_the_bench_command_line_refuses_too_many_pallets(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        parsers()[1][1].parse_args(["--drive", "merged", "--pallets", "84"])
    assert "argument --pallets: expected a whole number from 1 to 83, got '84'" in capsys.readouterr().err


# ---- Number itself ---------------------------------------------------------------------------------------------
TRICKY = ["1_0", "nan", "-nan", "inf", "-inf", "1e400", "-1e400", " 7 ", "\u0663", "\uff11", "none", "None", "0x10",
          "1e3", "", " ", "+5", "-0", "0.0", "1.5", "9" * 5000, "1" + "0" * 400]  # fmt: skip


@st.composite
def numbers_and_texts(draw: st.DrawFn) -> tuple[Number, str]:
    """A Number of random bounds (each side inclusive, exclusive or both), factor and kind, and a text to read:
    anything, a number near or within its bounds, or a text that ``int``/``float`` read in surprising ways."""
    a, b = sorted((draw(st.floats(-1e12, 1e12)), draw(st.floats(-1e12, 1e12))))
    lower, upper = draw(st.sampled_from(["low", "above"])), draw(st.sampled_from(["high", "below"]))
    bounds = Bounds(**{lower: a, upper: b})
    number = Number(draw(st.sampled_from(["int", "float"])), bounds, draw(st.booleans()),
                    draw(st.sampled_from([1.0, math.radians(1.0), 1e3, 1e-3])))  # fmt: skip
    lo, hi = a / number.factor, b / number.factor
    text = draw(st.one_of(
        st.text(max_size=12), st.sampled_from(TRICKY), st.floats().map(repr), st.integers().map(str),
        st.floats(lo - 1, hi + 1).map(repr), st.integers(math.floor(lo) - 2, math.ceil(hi) + 2).map(str),
        st.sampled_from([repr(lo), repr(hi), str(math.floor(lo)), str(math.ceil(hi))]),
    ))  # fmt: skip
    return number, text


def _inside(number: Number, value: float) -> bool:
    """Whether ``value`` (in the option's unit) is within the bounds, checked here on its own."""
    b, v = number.bounds, value * number.factor
    return all((b.low is None or v >= b.low, b.above is None or v > b.above,
                b.high is None or v <= b.high, b.below is None or v < b.below))  # fmt: skip


@fuzz(300)
@given(numbers_and_texts())
def test_any_text_a_number_accepts_is_a_finite_value_within_its_bounds(case: tuple[Number, str]) -> None:
    number, text = case
    try:
        value = number(text)
    except argparse.ArgumentTypeError as exc:
        assert str(exc) == f"expected {number.expected}, got {text!r}"
        return
    if value is None:
        assert number.optional and text.strip().lower() == "none"
        return
    assert type(value) is (int if number.kind == "int" else float)
    assert math.isfinite(value) and _inside(number, value), (text, value)
    assert "_" not in text and text.isascii()


@fuzz(200)
@given(numbers_and_texts(), st.floats(0.0, 1.0))
def test_a_number_accepts_every_value_within_its_bounds(case: tuple[Number, str], where: float) -> None:
    number = case[0]
    low, _, high, _ = _limits(number)
    assert low is not None and high is not None
    value: float = low + where * (high - low)
    if number.kind == "int":
        value = round(value)
    if _inside(number, value) and math.isfinite(value * number.factor):
        assert number(str(value) if number.kind == "int" else repr(value)) == value
