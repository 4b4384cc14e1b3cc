"""The second robot (``--only gait-quadruped``): the paper's experiment on the quadruped's crawl, how much its
planner does, and every learner in its constrained space (``gait compare --robot quadruped``, the same seeds). The
planner, constraint solver and learners are the biped's, unchanged; only the robot description, its MJCF and its
domain differ (docs/own-robot.md)."""

from __future__ import annotations

import statistics
from pathlib import Path

from planlearn.bench.gait_compare import compared_optimizers
from planlearn.gait.learning.analysis import space_report
from planlearn.gait.learning.compare import run_comparison
from planlearn.gait.learning.comparison import CompareConfig
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import format_table, run_experiment
from planlearn.gait.learning.hillclimb import HillClimbConfig
from planlearn.gait.learning.problem import problem
from planlearn.gait.robots.registry import robot_spec


def bench_gait_quadruped(
    workdir: Path, workers: int = 2, attempts: int = 15, seed: int = 0, max_trials: int = 300, samples: int = 100
) -> str:
    """15 held-out attempts (seeds 0-14) within 300 trials each; the experiment file in ``workdir`` resumes."""
    spec = robot_spec("quadruped")
    # the paper's hill climber: the learner the section's figures of record were measured with
    config = GaitConfig.for_robot("quadruped", hill=HillClimbConfig(max_trials=max_trials), optimizer="hill-climb")
    workdir.mkdir(parents=True, exist_ok=True)
    crawl = problem(config)  # planned once for the experiment, the space report and the comparison
    out = run_experiment(attempts, seed, config, workers=workers, json_path=workdir / "quadruped.json", progress=False,
                         gait_problem=crawl)  # fmt: skip
    space = space_report(config, samples=samples, seed=seed, workers=workers, gait_problem=crawl)
    learners = compared_optimizers()
    compared = CompareConfig(learners, ("constrained",), max_trials, GaitConfig.for_robot("quadruped"))
    comparison = run_comparison(attempts, seed, compared, workers, workdir / "compare.json", progress=False,
                                gait_problem=crawl)  # fmt: skip
    per_attempt = [a.wall_time_s for a in out.attempts]
    failed = [a.seed for a in out.attempts if not a.success]
    return (
        f"## Gait: the quadruped's crawl ({attempts} attempts, target {spec.target_m:g} m in {spec.time_limit_s:g} s)\n"
        "\n"
        f"Commands ({workers} processes): `.venv/bin/planlearn gait experiment --robot quadruped --optimizer hill-climb"
        f" --attempts {attempts} --seed {seed} --max-trials {max_trials} --workers {workers}`;"
        f" `.venv/bin/planlearn gait space --robot quadruped --samples {samples}`. The target: at least 12 of"
        " 15 attempts within 300 trials.\n\n"
        f"```\n{format_table({'planlearn (plan-constrained, quadruped)': out.summary()})}\n```\n\n"
        "Trial statistics are over the successful attempts"
        + (f"; failed: seeds {', '.join(map(str, failed))}" if failed else "; every attempt succeeded")
        + ".\n\n"
        f"```\n{space.table()}\n```\n\n"
        f"- Wall time: {sum(per_attempt):.0f} s of attempts in all (median {statistics.median(per_attempt):.1f} s"
        f" per attempt); this run {out.wall_time_s or 0.0:.0f} s.\n\n"
        f"Every learner in the quadruped's constrained space: `.venv/bin/planlearn gait compare --robot quadruped"
        f" --optimizers {' '.join(learners)} --spaces constrained --attempts {attempts} --seed {seed}"
        f" --max-trials {max_trials} --json {workdir / 'compare.json'} --workers {workers}`\n\n"
        f"{comparison.table()}\n"
    )
