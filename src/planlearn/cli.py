"""The ``planlearn`` command line: ``gait plan|learn|experiment|space``, ``terrain ...`` and ``demo``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from planlearn.errors import PlanlearnError
from planlearn.parallel import add_executor_options, with_executor
from planlearn.viz.commands import add_video_option

Handler = Callable[[argparse.Namespace], int]


def _add_gait_options(p: argparse.ArgumentParser) -> None:
    from planlearn.gait.experiment import DEFAULT_DOMAIN

    p.add_argument("--domain", default=str(DEFAULT_DOMAIN), help="action-domain file (default: walking)")
    p.add_argument("--max-depth", type=int, default=24, help="depth bound of the loop search")
    p.add_argument("--margin", type=float, default=1e-3, help="margin that makes strict inequalities closed")
    p.add_argument("--asymmetric", action="store_true", help="left and right steps get their own parameters")
    p.add_argument("--untied-prefix", action="store_true", help="the run-up into the loop gets its own parameters")


def _add_learning_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--unconstrained", action="store_true", help="ablation: joint-limit box, no plan constraints")
    p.add_argument("--max-trials", type=int, default=150, help="trial budget per attempt")
    p.add_argument("--noise", type=float, default=0.1, help="Gaussian sd as a fraction of each bound width")
    p.add_argument("--restart-after", type=int, default=None, help="restart after N trials without improvement")
    p.add_argument("--target-m", type=float, default=0.5, help="distance that makes a trial a success")
    p.add_argument("--time-limit-s", type=float, default=60.0, help="simulated seconds before a trial fails")
    p.add_argument("--mass-scale", type=float, default=1.0, help="scale every body mass of the robot")
    p.add_argument("--friction-scale", type=float, default=1.0, help="scale every friction coefficient")
    p.add_argument("--perturb-sd", type=float, default=0.0, help="per-attempt random mass/friction sd (relative)")


def _gait_config(args: argparse.Namespace):
    from planlearn.gait.experiment import GaitConfig
    from planlearn.gait.hillclimb import HillClimbConfig

    return GaitConfig(
        domain_path=args.domain,
        max_depth=args.max_depth,
        margin=args.margin,
        tie_prefix=not args.untied_prefix,
        symmetric=not args.asymmetric,
        constrained=not args.unconstrained,
        target_m=args.target_m,
        time_limit_s=args.time_limit_s,
        mass_scale=args.mass_scale,
        friction_scale=args.friction_scale,
        perturb_sd=args.perturb_sd,
        hill=HillClimbConfig(max_trials=args.max_trials, noise_frac=args.noise, restart_after=args.restart_after),
    )


def cmd_gait_plan(args: argparse.Namespace) -> int:
    from planlearn.gait.experiment import GaitConfig, problem

    config = GaitConfig(
        domain_path=args.domain,
        max_depth=args.max_depth,
        margin=args.margin,
        tie_prefix=not args.untied_prefix,
        symmetric=not args.asymmetric,
    )
    gait = problem(config)
    plan, constraints = gait.plan, gait.constraints
    print(plan.format())
    print()
    print(constraints.format())
    return 0


def cmd_gait_learn(args: argparse.Namespace) -> int:
    from planlearn.gait.experiment import run_attempt
    from planlearn.io import atomic_write_json

    def show(trial) -> None:
        o = trial.outcome
        best = trial.best_distance_m
        print(f"trial {trial.index:4d}  distance {o.distance_m:6.3f} m  best {best:6.3f} m  {o.reason}")

    rec = run_attempt(args.seed, _gait_config(args), on_trial=show)
    verdict = "reached the target" if rec.success else "did not reach the target"
    print(f"seed {rec.seed}: {verdict} after {rec.trials} trials; best distance {rec.best_distance_m:.3f} m")
    for name, value in rec.best_params.items():
        print(f"  {name:60s} {value: .4f}")
    if args.json:
        atomic_write_json(args.json, rec.to_json())
    from planlearn.viz.commands import film_attempt

    filmed = film_attempt(args, rec, _gait_config(args))
    if filmed is not None:
        print(f"video: {filmed}")
    return 0


def cmd_gait_experiment(args: argparse.Namespace) -> int:
    from planlearn.gait.experiment import PAPER_ROW, format_table, run_experiment

    out = run_experiment(args.attempts, args.seed, _gait_config(args), workers=args.workers, json_path=args.json)
    if args.json:
        from planlearn.viz.gait_plots import write_experiment_plots

        figures = write_experiment_plots(args.json, out)
        print("figures: " + ", ".join(str(f) for f in figures))
    from planlearn.viz.commands import film_experiment

    filmed = film_experiment(args, out, _gait_config(args))
    if filmed is not None:
        print(f"video: {filmed}")
    name = "planlearn (unconstrained)" if args.unconstrained else "planlearn (plan-constrained)"
    print(format_table({name: out["summary"], "paper (Cycloid II, §6)": PAPER_ROW}))
    print(f"trials statistics are over successful attempts; wall time {out['wall_time_s']:.1f} s")
    return 0


def cmd_gait_space(args: argparse.Namespace) -> int:
    from planlearn.gait.analysis import format_space_report, space_report

    print(
        format_space_report(
            space_report(
                _gait_config(args),
                samples=args.samples,
                seed=args.seed,
                volume_samples=args.volume_samples,
                workers=args.workers,
            )
        )
    )
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from planlearn.demo import run_demo

    return run_demo(quick=True)


# The terrain commands that fan fields out. Their parsers belong to planlearn.terrain.commands, so the executor
# options are added here, once for all of them (skipped where a parser already has its own).
TERRAIN_FAN_OUT = ("calibrate", "instruct", "dagger", "evaluate")


def _add_terrain_executor_options(terrain: argparse._SubParsersAction) -> None:
    for name in TERRAIN_FAN_OUT:
        p = terrain.choices.get(name)
        if p is None or any("--executor" in a.option_strings for a in p._actions):
            continue
        add_executor_options(p, workers=False)  # each has its own --workers
        p.set_defaults(handler=with_executor(p.get_default("handler")))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="planlearn", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    gait = sub.add_parser("gait", help="biped gait learning (paper §3–6)").add_subparsers(dest="gait", required=True)

    p = gait.add_parser("plan", help="print the looping plan, each state's constraints and the parameter bounds")
    _add_gait_options(p)
    p.set_defaults(handler=cmd_gait_plan)

    p = gait.add_parser("learn", help="one learning attempt; prints each trial's distance")
    _add_gait_options(p)
    _add_learning_options(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", default=None, help="write the attempt's record here")
    add_video_option(p)
    p.set_defaults(handler=cmd_gait_learn)

    p = gait.add_parser("experiment", help="the paper's experiment: attempts in parallel, the paper's table")
    _add_gait_options(p)
    _add_learning_options(p)
    p.add_argument("--attempts", type=int, default=15)
    p.add_argument("--seed", type=int, default=0, help="attempt i uses seed SEED+i")
    p.add_argument("--workers", type=int, default=2, help="parallel processes (or Ray CPUs)")
    p.add_argument("--json", default=None, help="results file; an existing one with the same config is resumed")
    add_executor_options(p, workers=False)
    add_video_option(p)
    p.set_defaults(handler=with_executor(cmd_gait_experiment))

    p = gait.add_parser("space", help="how much the planner does: parameters, region volume, random success")
    _add_gait_options(p)
    _add_learning_options(p)
    p.add_argument("--samples", type=int, default=100, help="random feasible points to run on the robot")
    p.add_argument("--volume-samples", type=int, default=200_000, help="Monte Carlo samples for the volume")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    add_executor_options(p, workers=False)
    p.set_defaults(handler=with_executor(cmd_gait_space))

    from planlearn.interop.commands import add_gait_interop_parsers

    add_gait_interop_parsers(gait)

    from planlearn.terrain.commands import add_terrain_parser

    terrain = add_terrain_parser(sub)
    from planlearn.viz.commands import add_viz_parsers

    add_viz_parsers(sub, gait=gait, terrain=terrain)
    from planlearn.interop.commands import add_terrain_interop_parsers

    add_terrain_interop_parsers(terrain)
    _add_terrain_executor_options(terrain)

    p = sub.add_parser("demo", help="the quick demo that `make demo` runs")
    p.set_defaults(handler=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from planlearn.viz.video import prefer_headless_gl

    prefer_headless_gl()  # MuJoCo picks its GL back-end at import: choose a headless one first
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


if __name__ == "__main__":
    sys.exit(main())
