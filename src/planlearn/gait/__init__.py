"""System 2 of the paper (§3–6): a looping plan over STRIPS-style actions with numeric constraints, bounds on its
parameters from a constraint solver, and trial and error within them on a simulated robot.

The pipeline, one room each: ``language`` (the action-domain language) →
``planning`` ([`load_domain`][], [`find_loop_plan`][], [`solve_plan`][]: the looping plan and
its bounds) → ``robots`` (the robots, from their descriptions) → ``learning``
([`run_attempt`][], each trial a [`PlanController`][] run; [`run_experiment`][], the paper's experiment of many
attempts; [`run_comparison`][], the learners compared). The front door is ``planlearn.gait.learning.api``
([`load_robot`][], [`learn`][], [`experiment`][], [`compare`][]); the results are typed and saved as JSON
([`Attempt`][], [`Experiment`][], [`Comparison`][]). The registries: ``ROBOTS`` (by name,
[`robot_spec`][]), ``OPTIMIZERS`` ([`run_optimizer`][]), ``SPACES`` ([`search_space`][]). The names load on
first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.gait.language.domain import DEFAULT_DOMAIN, Domain
    from planlearn.gait.learning.api import compare, experiment, learn, load_robot
    from planlearn.gait.learning.attempt import Attempt, run_attempt
    from planlearn.gait.learning.compare import run_comparison
    from planlearn.gait.learning.comparison import CompareConfig, Comparison
    from planlearn.gait.learning.config import GaitConfig
    from planlearn.gait.learning.controller import PlanController
    from planlearn.gait.learning.experiment import Experiment, Summary, run_experiment
    from planlearn.gait.learning.hillclimb import HillClimbConfig, hill_climb
    from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER, OPTIMIZERS, run_optimizer
    from planlearn.gait.learning.problem import GaitProblem, problem
    from planlearn.gait.planning.constraints import PlanConstraints, solve_plan
    from planlearn.gait.planning.domains import load_domain, parse_domain
    from planlearn.gait.planning.parameter_space import ParameterSpace
    from planlearn.gait.planning.planner import LoopPlan, find_loop_plan
    from planlearn.gait.planning.search_spaces import SPACES, search_space
    from planlearn.gait.robots.registry import DEFAULT_ROBOT, ROBOTS, robot_spec
    from planlearn.gait.robots.robot import Biped, BipedConfig

_EXPORTS = {
    "PlanConstraints": "planlearn.gait.planning.constraints",
    "solve_plan": "planlearn.gait.planning.constraints",
    "PlanController": "planlearn.gait.learning.controller",
    "DEFAULT_DOMAIN": "planlearn.gait.language.domain",
    "Domain": "planlearn.gait.language.domain",
    "load_domain": "planlearn.gait.planning.domains",
    "parse_domain": "planlearn.gait.planning.domains",
    "load_robot": "planlearn.gait.learning.api",
    "learn": "planlearn.gait.learning.api",
    "experiment": "planlearn.gait.learning.api",
    "compare": "planlearn.gait.learning.api",
    "Attempt": "planlearn.gait.learning.attempt",
    "GaitProblem": "planlearn.gait.learning.problem",
    "problem": "planlearn.gait.learning.problem",
    "run_attempt": "planlearn.gait.learning.attempt",
    "run_comparison": "planlearn.gait.learning.compare",
    "CompareConfig": "planlearn.gait.learning.comparison",
    "Comparison": "planlearn.gait.learning.comparison",
    "GaitConfig": "planlearn.gait.learning.config",
    "Experiment": "planlearn.gait.learning.experiment",
    "Summary": "planlearn.gait.learning.experiment",
    "run_experiment": "planlearn.gait.learning.experiment",
    "HillClimbConfig": "planlearn.gait.learning.hillclimb",
    "hill_climb": "planlearn.gait.learning.hillclimb",
    "ParameterSpace": "planlearn.gait.planning.parameter_space",
    "LoopPlan": "planlearn.gait.planning.planner",
    "find_loop_plan": "planlearn.gait.planning.planner",
    "DEFAULT_OPTIMIZER": "planlearn.gait.learning.optimizers",
    "OPTIMIZERS": "planlearn.gait.learning.optimizers",
    "run_optimizer": "planlearn.gait.learning.optimizers",
    "Biped": "planlearn.gait.robots.robot",
    "BipedConfig": "planlearn.gait.robots.robot",
    "DEFAULT_ROBOT": "planlearn.gait.robots.registry",
    "ROBOTS": "planlearn.gait.robots.registry",
    "robot_spec": "planlearn.gait.robots.registry",
    "SPACES": "planlearn.gait.planning.search_spaces",
    "search_space": "planlearn.gait.planning.search_spaces",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)
__all__ = [
    "DEFAULT_DOMAIN",
    "DEFAULT_OPTIMIZER",
    "DEFAULT_ROBOT",
    "OPTIMIZERS",
    "ROBOTS",
    "SPACES",
    "Attempt",
    "Biped",
    "BipedConfig",
    "CompareConfig",
    "Comparison",
    "Domain",
    "Experiment",
    "GaitConfig",
    "GaitProblem",
    "HillClimbConfig",
    "LoopPlan",
    "ParameterSpace",
    "PlanConstraints",
    "PlanController",
    "Summary",
    "compare",
    "experiment",
    "find_loop_plan",
    "hill_climb",
    "learn",
    "load_domain",
    "load_robot",
    "parse_domain",
    "problem",
    "robot_spec",
    "run_attempt",
    "run_comparison",
    "run_experiment",
    "run_optimizer",
    "search_space",
    "solve_plan",
]
