"""How much the planner does and how much the learner does, for a domain on the robot.

Three figures (issue: "report, for the default domain"): the number of learned (free) parameters,
the volume of the plan-constrained region as a fraction of the joint-limit box, and how often a
random feasible point already reaches the target — beside the same for the unconstrained box.
"""

from __future__ import annotations

import statistics
from dataclasses import replace
from typing import Any

import numpy as np

from planlearn.gait.learning.experiment import GaitConfig, build_runner, problem
from planlearn.parallel import make_executor

# A gait found by hand on the biped (docs/biped.md): sway 0.28 rad, eps 5 N, lift hip 0.30 / knee 1.10 rad
# at 1.5 / 1.2 rad/s, stance hip 0.10 rad at the end of LiftFwd. Keys match the free parameters' names.
REFERENCE_GAIT = {
    "eps": 5.0,
    "theta(Hip.y,": 0.28,
    "rate(theta(Hip.x,": 1.5,
    "rate(theta(Knee.x,": 1.2,
    "LiftLeg(Right,Left).theta(Hip.x,": 0.30,
    "LiftLeg(Left,Right).theta(Hip.x,": 0.30,
    "LiftLeg(Right,Left).theta(Knee.x,": 1.10,
    "LiftLeg(Left,Right).theta(Knee.x,": 1.10,
    "LiftFwd(Right,Left).theta(Hip.x, Left)": 0.10,  # the stance hip
    "LiftFwd(Left,Right).theta(Hip.x, Right)": 0.10,
    "LiftFwd(Left,Right).theta(Hip.x, Left)": 0.40,  # the swing hip
    "LiftFwd(Right,Left).theta(Hip.x, Right)": 0.40,
}


def reference_point(free_names: tuple[str, ...] | list[str]) -> np.ndarray:
    """The reference gait as a point of a parameter space, by the names of its free parameters."""
    values = []
    for name in free_names:
        hits = [v for key, v in REFERENCE_GAIT.items() if key in name]
        if not hits:
            raise KeyError(f"no reference value for free parameter {name}")
        values.append(hits[0])
    return np.array(values)


def _random_point_job(job: tuple[int, GaitConfig]) -> tuple[float, bool]:
    seed, config = job
    space, runner = build_runner(config, seed)
    x = space.sample_feasible(np.random.default_rng([seed, 2]))
    outcome = runner.run(space.to_assignment(x))
    return outcome.distance_m, outcome.success


def random_point_success(config: GaitConfig, samples: int, seed: int, workers: int) -> dict[str, Any]:
    jobs = [(seed + i, config) for i in range(samples)]
    results = [r for _, r in make_executor(workers).map_unordered(_random_point_job, jobs)]
    distances = [d for d, _ in results]
    return {
        "samples": samples,
        "successes": sum(ok for _, ok in results),
        "success_rate": sum(ok for _, ok in results) / samples if samples else float("nan"),
        "mean_distance_m": statistics.fmean(distances) if distances else float("nan"),
        "median_distance_m": statistics.median(distances) if distances else float("nan"),
    }


def space_report(
    config: GaitConfig, samples: int = 100, seed: int = 0, volume_samples: int = 200_000, workers: int = 2
) -> dict[str, Any]:
    gait = problem(config)
    plan, constraints = gait.plan, gait.constraints
    space = constraints.space
    fraction, stderr = space.volume_fraction(volume_samples, np.random.default_rng([seed, 3]))
    return {
        "plan_actions": len(plan.prefix) + len(plan.loop),
        "learned_parameters": len(space.lower),
        "ablation_parameters": len(space.box_space().lower),
        "volume_fraction": fraction,
        "volume_fraction_stderr": stderr,
        "constrained": random_point_success(replace(config, constrained=True), samples, seed, workers),
        "unconstrained": random_point_success(replace(config, constrained=False), samples, seed, workers),
    }


def format_space_report(r: dict[str, Any]) -> str:
    c, u = r["constrained"], r["unconstrained"]
    return "\n".join(
        [
            f"plan actions (prefix + loop)            {r['plan_actions']}",
            f"learned parameters (free)               {r['learned_parameters']}"
            f"  (ablation: {r['ablation_parameters']} independent)",
            f"constrained volume / joint-limit box    {r['volume_fraction']:.3g} ± {r['volume_fraction_stderr']:.2g}",
            f"random feasible point reaches target    {c['successes']}/{c['samples']}"
            f" ({100 * c['success_rate']:.1f} %), median distance {c['median_distance_m']:.3f} m",
            f"random joint-box point reaches target   {u['successes']}/{u['samples']}"
            f" ({100 * u['success_rate']:.1f} %), median distance {u['median_distance_m']:.3f} m",
        ]
    )
