"""How much the planner does and how much the learner does, for a domain on the robot (``gait space``).

Three figures (:class:`SpaceReport`, format ``planlearn.gait.space-report/1``): the number of learned (free)
parameters, the volume of the plan-constrained region as a fraction of the joint-limit box, and how often a random
feasible point already reaches the target — beside the same for the unconstrained box.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import asdict, dataclass, replace
from typing import Any, ClassVar

import numpy as np

from planlearn.formats import JsonObject, SavedJson, expect_format
from planlearn.gait.learning.attempt import build_runner
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.problem import GaitProblem, problem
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


def _random_point_job(job: tuple[int, GaitConfig, GaitProblem]) -> tuple[float, bool]:
    seed, config, gait_problem = job
    space, runner = build_runner(config, seed, gait_problem)
    x = space.sample_feasible(np.random.default_rng([seed, 2]))
    outcome = runner.run(space.to_assignment(x))
    return outcome.distance_m, outcome.success


@dataclass(frozen=True)
class RandomPoints:
    """Random points of a space, each run once on the robot of its seed: how many reached the target, and the
    distances walked (NaN without samples)."""

    samples: int
    successes: int
    success_rate: float
    mean_distance_m: float
    median_distance_m: float

    @classmethod
    def from_json(cls, obj: Any) -> RandomPoints:
        """The figures :func:`dataclasses.asdict` gave.

        Args:
            obj: the JSON object.

        Returns:
            The figures.

        Raises:
            KeyError: a figure is missing.
            TypeError: ``obj`` is not an object of numbers.
        """
        rate, mean, median = (float(obj[k]) for k in ("success_rate", "mean_distance_m", "median_distance_m"))
        return cls(int(obj["samples"]), int(obj["successes"]), rate, mean, median)


def random_point_success(
    config: GaitConfig, samples: int, seed: int, workers: int, gait_problem: GaitProblem | None = None
) -> RandomPoints:
    """Run ``samples`` random points of ``config``'s space (point i: seed ``seed + i``'s robot and draw).

    Args:
        config: the configuration (constrained, or the ablation's box).
        samples: how many points.
        seed: the first point's seed.
        workers: parallel processes.
        gait_problem: the configuration's solved problem; None: solved here.

    Returns:
        How many reached the target and how far they walked.
    """
    solved = gait_problem or problem(config)
    jobs = [(seed + i, config, solved) for i in range(samples)]
    results = [r for _, r in make_executor(workers).map_unordered(_random_point_job, jobs)]
    distances = [d for d, _ in results]
    return RandomPoints(
        samples=samples,
        successes=sum(ok for _, ok in results),
        success_rate=sum(ok for _, ok in results) / samples if samples else math.nan,
        mean_distance_m=statistics.fmean(distances) if distances else math.nan,
        median_distance_m=statistics.median(distances) if distances else math.nan,
    )


@dataclass(frozen=True)
class SpaceReport(SavedJson):
    """How much the planner does: the plan's length, the learned and the ablation's parameters, the constrained
    volume (a Monte Carlo fraction of the joint-limit box and its standard error), and random points of each space
    run on the robot."""

    FORMAT: ClassVar[str] = "planlearn.gait.space-report/1"
    KIND: ClassVar[str] = "a gait space report"

    plan_actions: int
    learned_parameters: int
    ablation_parameters: int
    volume_fraction: float
    volume_fraction_stderr: float
    constrained: RandomPoints
    unconstrained: RandomPoints

    def table(self) -> str:
        """The report as ``gait space`` prints it."""
        c, u = self.constrained, self.unconstrained
        return "\n".join(
            [
                f"plan actions (prefix + loop)            {self.plan_actions}",
                f"learned parameters (free)               {self.learned_parameters}"
                f"  (ablation: {self.ablation_parameters} independent)",
                f"constrained volume / joint-limit box    {self.volume_fraction:.3g}"
                f" ± {self.volume_fraction_stderr:.2g}",
                f"random feasible point reaches target    {c.successes}/{c.samples}"
                f" ({100 * c.success_rate:.1f} %), median distance {c.median_distance_m:.3f} m",
                f"random joint-box point reaches target   {u.successes}/{u.samples}"
                f" ({100 * u.success_rate:.1f} %), median distance {u.median_distance_m:.3f} m",
            ]
        )

    def to_json(self) -> JsonObject:
        """The report as JSON (a key per figure)."""
        return {"format": self.FORMAT, **asdict(self)}

    @classmethod
    def from_json(cls, obj: Any) -> SpaceReport:
        """The report :meth:`to_json` wrote.

        Args:
            obj: the file's JSON.

        Returns:
            The report.

        Raises:
            FormatError: another format.
            KeyError: a figure is missing.
        """
        o = expect_format(obj, [cls.FORMAT])
        return cls(
            plan_actions=int(o["plan_actions"]),
            learned_parameters=int(o["learned_parameters"]),
            ablation_parameters=int(o["ablation_parameters"]),
            volume_fraction=float(o["volume_fraction"]),
            volume_fraction_stderr=float(o["volume_fraction_stderr"]),
            constrained=RandomPoints.from_json(o["constrained"]),
            unconstrained=RandomPoints.from_json(o["unconstrained"]),
        )


def space_report(
    config: GaitConfig,
    samples: int = 100,
    seed: int = 0,
    volume_samples: int = 200_000,
    workers: int = 2,
    gait_problem: GaitProblem | None = None,
) -> SpaceReport:
    """How much the planner does for ``config``'s domain on its robot.

    Args:
        config: the configuration.
        samples: random points of each space to run on the robot.
        seed: the first point's seed (and the volume's draws).
        volume_samples: Monte Carlo samples of the volume.
        workers: parallel processes.
        gait_problem: the configuration's solved problem; None: solved here.

    Returns:
        The report.
    """
    gait = gait_problem or problem(config)
    space = gait.constraints.space
    fraction, stderr = space.volume_fraction(volume_samples, np.random.default_rng([seed, 3]))
    return SpaceReport(
        plan_actions=len(gait.plan.prefix) + len(gait.plan.loop),
        learned_parameters=len(space.lower),
        ablation_parameters=len(space.box_space().lower),
        volume_fraction=fraction,
        volume_fraction_stderr=stderr,
        constrained=random_point_success(replace(config, constrained=True), samples, seed, workers, gait),
        unconstrained=random_point_success(replace(config, constrained=False), samples, seed, workers, gait),
    )
