"""Options shared by commands: executors, and the commands that fan fields out taking them."""

from __future__ import annotations

import argparse

import pytest

from planlearn.cli.main import build_parser
from planlearn.cli.options import add_executor_options, executor_spec, with_executor
from planlearn.errors import OptionError
from planlearn.parallel import ExecutorSpec, SerialExecutor, make_executor


def test_executor_options_and_handler_wrapper() -> None:
    parser = argparse.ArgumentParser()
    add_executor_options(parser)
    args = parser.parse_args(["--executor", "serial", "--workers", "3"])
    assert executor_spec(args) == ExecutorSpec("serial") and args.workers == 3
    seen: list[object] = []

    def handler(a: argparse.Namespace) -> int:
        seen.append(make_executor(a.workers))
        return 0

    assert with_executor(handler)(args) == 0 and isinstance(seen[0], SerialExecutor)
    with pytest.raises(OptionError, match="needs --executor ray"):
        executor_spec(parser.parse_args(["--address", "auto"]))
    # a parser that already has --workers (e.g. terrain instruct) takes the two executor options only
    other = argparse.ArgumentParser()
    other.add_argument("--workers", type=int, default=2)
    add_executor_options(other, workers=False)
    assert other.parse_args(["--executor", "ray"]).executor == "ray"


def test_terrain_fan_out_commands_take_the_executor_options() -> None:
    parser = build_parser()
    needed = {"instruct": ["--out", "x.csv"], "dagger": ["--data", "x.csv", "--dagger-out", "y.csv", "--out", "z"]}
    for name in ("calibrate", "instruct", "dagger", "evaluate"):  # the commands that fan fields out
        base = ["terrain", name, *needed.get(name, [])]
        args = parser.parse_args([*base, "--executor", "serial", "--workers", "3"])
        assert executor_spec(args) == ExecutorSpec("serial") and args.workers == 3
        # the handler runs under the chosen executor: a bad pair is refused before any work starts
        bad = parser.parse_args([*base, "--address", "auto"])
        with pytest.raises(OptionError, match="needs --executor ray"):
            bad.handler(bad)


def _source_parser() -> argparse.ArgumentParser:
    from planlearn.cli.options import add_source_options

    parser = argparse.ArgumentParser(prog="planlearn terrain instruct", exit_on_error=True)
    add_source_options(parser)
    return parser


def test_pattern_mix_draws_the_generated_fields() -> None:
    from planlearn.cli.options import sources

    parser = _source_parser()
    ids = [s.field_id for s in sources(parser.parse_args(["--count", "3", "--seed", "4"]))]
    assert ids == ["random-s4", "random-s5", "random-s6"]  # today's ids, unchanged
    mixed = sources(parser.parse_args(["--count", "3", "--pattern-mix", "random=1,valley=2"]))
    assert [s.field_id for s in mixed] == ["valley-s0", "random-s1", "valley-s2"]
    courses = sources(parser.parse_args(["--count", "1", "--pattern", "flat", "random", "--pallets", "2"]))
    assert [s.field_id for s in courses] == ["flat+random-s0"]  # one pattern per pallet in turn
    with pytest.raises(OptionError, match="either --pattern or --pattern-mix"):
        sources(parser.parse_args(["--count", "1", "--pattern", "random", "--pattern-mix", "valley=1"]))
    with pytest.raises(OptionError, match="--pattern-mix draws generated fields"):
        sources(parser.parse_args(["--fields", "a.csv", "--pattern-mix", "valley=1"]))


@pytest.mark.parametrize(
    ("mix", "why"),
    [("rubble=0", "a whole number from 1 to 1000"), ("foo=1", "unknown pattern 'foo'"),
     ("random=x", "a whole number from 1 to 1000"), ("random=4,rubble=99999999999", "the weight of 'rubble'"),
     ("", "empty")],
)  # fmt: skip
def test_a_bad_pattern_mix_is_refused_in_one_line(mix: str, why: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        _source_parser().parse_args(["--count", "1", "--pattern-mix", mix])
    assert exc.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("planlearn terrain instruct: error: argument --pattern-mix:") and why in last
