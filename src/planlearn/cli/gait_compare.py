"""``planlearn gait compare``: every optimiser on every search space, the same trials and seeds."""

from __future__ import annotations

import argparse
from dataclasses import replace

from planlearn.cli.argtypes import attempts, output_file, plan_time_limit_s, seed, workers
from planlearn.cli.config_options import ConfigOptions, add_config_options, config_from_args, declared
from planlearn.cli.gait_options import add_plan_options, add_trial_options, gait_settings, robot_kind
from planlearn.cli.options import add_executor_options, with_executor
from planlearn.errors import OptionError
from planlearn.gait.learning.config import CompareConfig

# Every setting of CompareConfig is an option but its gait configuration, whose options are the gait commands' own
# (--robot, the plan's, the trial's: gait_settings).
COMPARE_OPTIONS = ConfigOptions(CompareConfig, omit=frozenset({"gait"}),
                                metavars={"optimizers": "NAME", "spaces": "NAME"})  # fmt: skip


def compare_config(args: argparse.Namespace) -> CompareConfig:
    """The comparison's configuration; an unknown optimiser, or one whose package is missing, is one line."""
    if robot_kind(args.robot) == "hardware":
        raise OptionError(f"--robot {args.robot}: a hardware robot file; `gait compare` runs on simulated robots")
    gait = gait_settings(args, learner=False, budget=False)
    # every field but gait comes from its option: the base's learner and space only make it a CompareConfig (the
    # default learners need cma and optuna, which a comparison of others does without)
    config: CompareConfig = config_from_args(args, COMPARE_OPTIONS, CompareConfig(("random",), ("box",), gait=gait))
    gait = replace(gait, hill=replace(gait.hill, max_trials=config.max_trials))
    optimizers, spaces = tuple(dict.fromkeys(config.optimizers)), tuple(dict.fromkeys(config.spaces))
    return replace(config, optimizers=optimizers, spaces=spaces, gait=gait)


def cmd_compare(args: argparse.Namespace) -> int:
    from planlearn.gait.learning.compare import run_comparison
    from planlearn.gait.learning.problem import problem
    from planlearn.viz.gait_compare_plots import write_comparison_plot

    config = compare_config(args)
    gait = problem(config.gait, args.plan_time_limit_s)  # plan first, within the limit: every attempt is given it
    out = run_comparison(args.attempts, args.seed, config, workers=args.workers, json_path=args.json,
                         gait_problem=gait, progress=not args.quiet)  # fmt: skip
    print(out.table())
    print(
        f"\n{args.attempts} attempts per cell, attempt i on seed {args.seed}+i in every cell; trials statistics"
        f" are over the successes; this run {out.wall_time_s or 0.0:.1f} s for {out.attempts_run} attempts (the"
        f" others from the file)"
    )
    if args.json:
        print(f"figure: {write_comparison_plot(args.json, out)}")
    return 0


def add_compare_parser(gait: argparse._SubParsersAction) -> None:
    """``gait compare`` under the ``gait`` command's subparsers."""
    p = gait.add_parser(
        "compare", help="each optimiser on each search space: the same trials and seeds, a table and a figure"
    )
    add_config_options(p, COMPARE_OPTIONS, declared(CompareConfig))
    p.add_argument("--attempts", type=attempts, default=15, help="attempts per cell")
    p.add_argument("--seed", type=seed, default=0, help="attempt i uses seed SEED+i in every cell")
    p.add_argument("--workers", type=workers, default=2, help="parallel processes (or Ray CPUs)")
    p.add_argument(
        "--json", default=None, type=output_file,
        help="results file (every finished attempt; a rerun with the same settings resumes and may add cells)",
    )  # fmt: skip
    add_plan_options(p)
    p.add_argument("--plan-time-limit-s", type=plan_time_limit_s, default=120.0, help="give up the loop search after")
    add_trial_options(p, budget=False)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_compare))
