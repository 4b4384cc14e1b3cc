"""What the command-line tests share: a sub-command's own parser, found by its names."""

from __future__ import annotations

import argparse

from planlearn.cli.main import build_parser


def subcommand(*names: str) -> argparse.ArgumentParser:
    """The parser of ``planlearn NAME …`` (``subcommand("terrain", "evaluate")``), built afresh."""
    parser = build_parser()
    for name in names:
        (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = sub.choices[name]
    return parser
