"""``planlearn terrain experiment --work DIR``: the documented recipe as one resumable command.

It is the command-line face of :func:`planlearn.terrain.cloning.experiment.run_recipe`: instruct → behavioural
cloning → DAgger → (J48 where Weka runs) → evaluation on held-out fields, every stage resuming from ``DIR``. It
writes ``DIR/model-*.json``, the evaluation JSONs (``evaluation-N.json``; with a mix also one per pattern) and the
tables (``DIR/report.md``, printed too). Without ``--pattern``/``--pattern-mix`` it is the learning benchmark's
recipe; ``--quick`` is the demo's (12 training fields, one DAgger round on 6, 4 test fields; with a mix smaller
still, ``QUICK_MIX``); ``--pallets K`` makes every course K pallets long; ``--failure-rounds N`` adds DAgger rounds
that label only the tree's failures (``Recipe.failure_rounds``; none by default). Every setting of the recipe that is
one number or name is an option generated from its field (``planlearn.cli.config_options``); unset, it is the
recipe's (``--quick``: the quick one's).
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from planlearn.cli.argtypes import FIELD_TYPES, output_dir, pattern_mix, workers
from planlearn.cli.config_options import ConfigOptions, add_config_options, config_from_args
from planlearn.cli.options import add_executor_options, with_executor
from planlearn.errors import OptionError, exit_code, interruption
from planlearn.terrain.cloning.experiment import QUICK, QUICK_MIX, Recipe
from planlearn.terrain.world.stepfield import FieldConfig

_RECIPES = (Recipe(), QUICK, QUICK_MIX)  # the recipe, --quick, --quick with a mix


def _defaults(part: Callable[[Recipe], Any]) -> dict[str, str]:
    """Each field's default as --help says it: the recipe's, and --quick's where it differs."""
    out = {}
    for f in dataclasses.fields(type(part(Recipe()))):
        full, quick, mixed = (getattr(part(r), f.name) for r in _RECIPES)
        out[f.name] = str(full) if full == quick == mixed else (
            f"{full}; --quick {quick}" + (f", {mixed} with --pattern-mix" if mixed != quick else ""))  # fmt: skip
    return out


def _inherited(config: type, *not_inherited: str) -> frozenset[str]:
    return frozenset(f.name for f in dataclasses.fields(config)) - set(not_inherited)


# Unset, a setting is the base recipe's (Recipe(), or with --quick QUICK / QUICK_MIX): every option is inherited.
# Not options: the learners' settings (JSON objects of hyperparameters) and the searches (whole configs of their own,
# the DAgger rounds' numbers being the recipe's dagger_rounds and failure_rounds): set in Python, Recipe(...).
RECIPE_OPTIONS = ConfigOptions(
    Recipe, names={"mix": "pattern-mix"}, omit=frozenset({"sklearn", "j48", "instructor", "dagger", "failure_dagger"}),
    nested={"fields": ConfigOptions(FieldConfig, types=FIELD_TYPES, inherit=_inherited(FieldConfig),
                                    inherit_help=_defaults(lambda r: r.fields))},
    types={"mix": pattern_mix}, metavars={"mix": "P=W,…"}, inherit=_inherited(Recipe, "mix"),
    inherit_help=_defaults(lambda r: r), title="the recipe (unset: the recipe's own, or with --quick the quick one's)",
)  # fmt: skip


def experiment_recipe(args: argparse.Namespace) -> Recipe:
    """The recipe the options describe, on the documented one (``--quick``: the quick one)."""
    if args.pattern is not None and args.pattern_mix is not None:
        raise OptionError("give either --pattern or --pattern-mix, not both")
    recipe: Recipe = config_from_args(args, RECIPE_OPTIONS, _base(args))
    try:
        recipe.fields.check()
    except ValueError as exc:
        raise OptionError(
            f"--pallets, --rows-per-pallet, --cols, --cubic, --max-units and --post-width-m: {exc}"
        ) from None
    return recipe


def _base(args: argparse.Namespace) -> Recipe:
    return (QUICK_MIX if args.pattern_mix is not None else QUICK) if args.quick else Recipe()


def cmd_experiment(args: argparse.Namespace) -> int:
    """Run (or resume) the recipe in ``--work``; print the report."""
    from planlearn.terrain.cloning.experiment import run_recipe

    recipe = experiment_recipe(args)
    workdir = Path(args.work)
    try:
        report = run_recipe(workdir, recipe, workers=args.workers, progress=not args.quiet,
                            command=experiment_command(args))  # fmt: skip
    except KeyboardInterrupt as exc:
        print(
            f"\ninterrupted ({interruption(exc)}): finished stages are in {workdir}"
            "; run the same command again to resume"
        )
        return exit_code(exc)
    print(report.table())
    print(f"models, evaluations and this report (report.md) are in {workdir}")
    return 0


def experiment_command(args: argparse.Namespace) -> str:
    """The command line that reproduces this run (the report names it): each option set to another value than the
    base recipe's."""
    parts = ["planlearn terrain experiment", f"--work {args.work}", *(["--quick"] if args.quick else [])]
    return " ".join([*parts, *_given(args, RECIPE_OPTIONS, _base(args))])


def _given(args: argparse.Namespace, options: ConfigOptions, base: object) -> Iterator[str]:
    for f in dataclasses.fields(options.config):
        if f.name in options.omit:
            continue
        if f.name in options.nested:
            yield from _given(args, options.nested[f.name], getattr(base, f.name))
            continue
        value = getattr(args, options.dest(f.name))
        if value is not None and value != getattr(base, f.name):
            yield f"{options.flag(f.name)} {value}"


def add_experiment_parser(terrain: argparse._SubParsersAction) -> None:
    """Add ``experiment`` to the ``terrain`` sub-parsers."""
    p = terrain.add_parser(
        "experiment", help="the whole recipe, resumable: instruct, DAgger, train, evaluate on held-out fields"
    )
    p.add_argument("--work", required=True, type=output_dir, help="work directory (rerun the command to resume)")
    p.add_argument("--quick", action="store_true", help="a small recipe (12 + 6 fields, one DAgger round): a demo")
    add_config_options(p, RECIPE_OPTIONS)
    p.add_argument("--workers", type=workers, default=2, help="parallel processes (fields run in parallel)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_experiment))
