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
