"""The problem every attempt of a configuration shares: its domain, the looping plan and the plan's constraints
(:class:`GaitProblem`). Planning and solving take seconds (the quadruped's a few), so the caller solves it once
(:func:`problem`) and passes it to each attempt, which pickles it to the worker that runs it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from planlearn.gait.language.domain import Domain
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.planning.constraints import PlanConstraints, solve_plan
from planlearn.gait.planning.domains import load_domain
from planlearn.gait.planning.parameter_space import ParameterSpace
from planlearn.gait.planning.planner import LoopPlan, find_loop_plan
from planlearn.gait.robots.binding import check_domain, check_model, check_ranges
from planlearn.gait.robots.registry import robot_spec
from planlearn.sim import load_model


def planning_key(config: GaitConfig) -> tuple[str, int, float, bool, bool, str]:
    """The settings a configuration's problem depends on.

    Args:
        config: the configuration.

    Returns:
        The domain (its resolved path), the depth bound, the margin, the two ties and the robot.
    """
    domain = str(Path(config.domain_path).resolve())
    return (domain, config.max_depth, config.margin, config.tie_prefix, config.symmetric, config.robot)


@dataclass(frozen=True, eq=False)
class GaitProblem:
    """What learning needs before the first trial: the domain, its looping plan and the plan's constraints
    (bounds and the learner's parameter space); ``key`` is the ``planning_key`` it was solved for. It pickles,
    so a parallel experiment sends it to each worker."""

    domain: Domain
    """The action domain, parsed and checked."""
    plan: LoopPlan
    """Its looping plan."""
    constraints: PlanConstraints
    """The plan's constraints, bounds and parameter space."""
    key: tuple[str, int, float, bool, bool, str]
    """The planning settings it was solved for: domain, depth, margin, the two ties, robot."""

    def space(self, config: GaitConfig) -> ParameterSpace:
        """The space an attempt of ``config`` searches.

        Args:
            config: the attempt's configuration (its planning settings must be the problem's).

        Returns:
            The constrained space, or the ablation's joint-limit box (``config.constrained`` False).

        Raises:
            ValueError: the problem was solved for other planning settings than ``config``'s.
        """
        if planning_key(config) != self.key:
            raise ValueError("this problem was solved for other planning settings (domain, depth, margin, ties or "
                             "robot) than the configuration's")  # fmt: skip
        space = self.constraints.space
        return space if config.constrained else space.box_space()


def problem(config: GaitConfig, plan_time_limit_s: float | None = None) -> GaitProblem:
    """Plan and solve a configuration's problem (0.4 s for the biped, a few seconds for the quadruped).

    The robot is checked against the domain before planning (every quantity bound) and against the solved bounds
    after (every commanded joint inside its range).

    Args:
        config: the configuration (its planning settings are used).
        plan_time_limit_s: give up the loop search after this many seconds; None: no limit.

    Returns:
        The problem, to pass to every attempt of the configuration.

    Raises:
        InputError: the robot, the domain or the plan is wrong (the message names the file and the problem).
    """
    spec = robot_spec(config.robot)
    model = load_model(spec.scene)
    check_model(spec, model, spec.scene)
    domain = load_domain(config.domain_path)
    check_domain(spec, domain)
    plan = find_loop_plan(domain, max_depth=config.max_depth, time_limit_s=plan_time_limit_s)
    constraints = solve_plan(domain, plan, margin=config.margin, tie_prefix=config.tie_prefix,
                             symmetric=config.symmetric)  # fmt: skip
    check_ranges(spec, model, constraints, domain)
    return GaitProblem(domain, plan, constraints, planning_key(config))
