"""The ``planlearn`` command: ``gait …``, ``terrain …``, ``plot …``, ``report``, ``check-gl`` and ``demo``.

Every handler returns an exit code; a :class:`~planlearn.errors.PlanlearnError` (bad input, an infeasible plan,
no GL) is printed as one line and exits 2, an interruption exits 130 (what was written so far is complete and a
rerun resumes it).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from planlearn.cli.demo import add_demo_parser
from planlearn.cli.gait import add_gait_parser
from planlearn.cli.interop import add_terrain_interop_parsers
from planlearn.cli.terrain import add_terrain_parser
from planlearn.cli.viz import add_viz_parsers
from planlearn.errors import PlanlearnError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="planlearn", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    add_gait_parser(sub)
    terrain = add_terrain_parser(sub)
    add_terrain_interop_parsers(terrain)
    add_viz_parsers(sub)
    add_demo_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except PlanlearnError as exc:
        print(f"planlearn: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "planlearn: interrupted; files written so far are complete and a rerun resumes them",
            file=sys.stderr,
        )
        return 130
