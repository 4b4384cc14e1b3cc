"""``planlearn terrain oracle``: what each field allows (:mod:`planlearn.terrain.control.oracle`), and the verdicts
``terrain evaluate --oracle`` reads."""

from __future__ import annotations

import argparse

from planlearn.cli.argtypes import output_file, positive_expansions
from planlearn.cli.options import (
    add_executor_options,
    add_instructor_options,
    add_source_options,
    instructor_config,
    sources,
    with_executor,
)
from planlearn.errors import OptionError
from planlearn.terrain.control.oracle import Verdict
from planlearn.terrain.world.sources import FieldSource


def cmd_oracle(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from planlearn.terrain.control.oracle import OracleConfig, run_oracle

    try:
        config = OracleConfig(tuple(args.budgets), replace(instructor_config(args), budget=args.budgets[-1]))
    except ValueError as exc:
        raise OptionError(f"--budgets: {exc}") from None

    def say(v: Verdict) -> None:  # as each field is done
        found = f"crossable at {v.budget}" if v.crossable else f"no path at {v.tried}"
        where = "" if v.crossable else f", stopped in {v.stopped_at}"
        print(f"{v.source.field_id}: {found} expansions ({v.expanded} in all, {v.wall_s:.0f} s){where}", flush=True)

    verdicts = run_oracle(sources(args), args.out, config, workers=args.workers, on_verdict=say)
    crossable = sum(v.crossable for v in verdicts)
    print(f"crossable: {crossable}/{len(verdicts)} (the largest budget {config.budgets[-1]}); verdicts in {args.out}")
    for v in verdicts:
        if not v.crossable:
            print(f"  no path on {v.source.field_id}: the search got to x = {v.reached_x_m:.2f} m ({v.stopped_at})")
    return 0


def oracle_verdicts(path: str, todo: list[FieldSource]) -> dict[str, Verdict]:
    """The oracle's verdicts of the fields to evaluate, checked before any work."""
    from planlearn.terrain.control.oracle import load_verdicts

    verdicts = load_verdicts(path)
    missing = [s.field_id for s in todo if s.field_id not in verdicts]
    if missing:
        raise OptionError(f"--oracle {path}: no verdict for {', '.join(missing[:5])}{' …' if len(missing) > 5 else ''}"
                          " (run terrain oracle on the same fields)")  # fmt: skip
    return verdicts


def add_oracle_parser(terrain: argparse._SubParsersAction) -> None:
    """Add ``oracle`` to the ``terrain`` commands."""
    p = terrain.add_parser("oracle", help="what each field allows: the full-knowledge search with growing budgets "
                           "(resumable)")  # fmt: skip
    add_source_options(p)
    add_instructor_options(p)  # every setting of the search; --budget is replaced by --budgets
    p.add_argument("--budgets", nargs="+", type=positive_expansions, default=[400, 1000, 3000], metavar="N",
                   help="expansions of each search in turn, increasing (default 400 1000 3000)")  # fmt: skip
    p.add_argument("--out", required=True, type=output_file, help="the oracle file (JSON; resumed if it exists)")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_oracle))
