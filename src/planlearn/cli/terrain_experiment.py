"""``planlearn terrain experiment --work DIR``: the documented recipe as one resumable command.

It is the command-line face of :func:`planlearn.terrain.cloning.experiment.run_recipe`: instruct → behavioural
cloning → DAgger → (J48 where Weka runs) → evaluation on held-out fields, every stage resuming from ``DIR``. It
writes ``DIR/model-*.json``, the evaluation JSONs (``evaluation-N.json``; with a mix also one per pattern) and the
tables (``DIR/report.md``, printed too). Without ``--pattern``/``--pattern-mix`` it is the learning benchmark's
recipe; ``--quick`` is the demo's (12 training fields, one DAgger round on 6, 4 test fields; with a mix smaller
still, ``QUICK_MIX``); ``--pallets K`` makes every course K pallets long; ``--failure-rounds N`` adds DAgger rounds
that label only the tree's failures (``Recipe.failure_rounds``; none by default).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from planlearn.cli.argtypes import non_negative_int, output_dir, pattern_mix, positive_int
from planlearn.cli.options import add_executor_options, with_executor
from planlearn.errors import OptionError
from planlearn.terrain.world.patterns import PATTERNS


def cmd_experiment(args: argparse.Namespace) -> int:
    """Run (or resume) the recipe in ``--work``; print the report."""
    from planlearn.terrain.cloning.experiment import QUICK, QUICK_MIX, Recipe, run_recipe

    if args.pattern is not None and args.pattern_mix is not None:
        raise OptionError("give either --pattern or --pattern-mix, not both")
    recipe = (QUICK_MIX if args.pattern_mix is not None else QUICK) if args.quick else Recipe()
    if args.pattern is not None:
        recipe = replace(recipe, pattern=args.pattern)
    if args.pattern_mix is not None:
        recipe = replace(recipe, mix=args.pattern_mix)
    if args.pallets != 1:
        recipe = replace(recipe, fields=replace(recipe.fields, pallets=args.pallets))
    if args.failure_rounds:
        recipe = replace(recipe, failure_rounds=args.failure_rounds)
    workdir = Path(args.work)
    try:
        report = run_recipe(workdir, recipe, workers=args.workers, progress=not args.quiet,
                            test_fields=args.test_fields, command=experiment_command(args))  # fmt: skip
    except KeyboardInterrupt:
        print(f"\ninterrupted: finished stages are in {workdir}; run the same command again to resume")
        return 130
    print(report.table())
    print(f"models, evaluations and this report (report.md) are in {workdir}")
    return 0


def experiment_command(args: argparse.Namespace) -> str:
    """The command line that reproduces this run (the report names it)."""
    parts = ["planlearn terrain experiment", f"--work {args.work}"]
    parts += ["--quick"] if args.quick else []
    parts += [f"--pattern {args.pattern}"] if args.pattern is not None else []
    parts += [f"--pattern-mix {args.pattern_mix}"] if args.pattern_mix is not None else []
    parts += [f"--pallets {args.pallets}"] if args.pallets != 1 else []
    parts += [f"--failure-rounds {args.failure_rounds}"] if args.failure_rounds else []
    parts += [f"--test-fields {args.test_fields}"] if args.test_fields is not None else []
    return " ".join(parts)


def add_experiment_parser(terrain: argparse._SubParsersAction) -> None:
    """Add ``experiment`` to the ``terrain`` sub-parsers."""
    p = terrain.add_parser(
        "experiment", help="the whole recipe, resumable: instruct, DAgger, train, evaluate on held-out fields"
    )
    p.add_argument("--work", required=True, type=output_dir, help="work directory (rerun the command to resume)")
    p.add_argument("--quick", action="store_true", help="a small recipe (12 + 6 fields, one DAgger round): a demo")
    p.add_argument(
        "--pattern", choices=sorted(PATTERNS), default=None, help="the one pattern of every field (default random)"
    )
    p.add_argument(
        "--pattern-mix", type=pattern_mix, default=None, metavar="P=W,…",
        help="train on fields drawn from this mix (e.g. random=4,rubble=3,diagonal-hill=1) and test on fields of "
        "each of its patterns, reported per pattern",
    )  # fmt: skip
    p.add_argument(
        "--pallets", type=positive_int, default=1,
        help="pallets per course: with a mix each takes its own pattern (mixed courses, tested as well)",
    )  # fmt: skip
    p.add_argument(
        "--failure-rounds", type=non_negative_int, default=0, metavar="N",
        help="DAgger rounds after the others that label only the tree's failures (80 fields each, --quick fewer; "
        "default 0)",
    )  # fmt: skip
    p.add_argument(
        "--test-fields", type=positive_int, default=None, metavar="N",
        help="held-out fields (of each pattern) to evaluate on (default: the recipe's, 50; --quick 4)",
    )  # fmt: skip
    p.add_argument("--workers", type=positive_int, default=2, help="parallel processes (fields run in parallel)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_experiment))
