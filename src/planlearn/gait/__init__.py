"""System 2 of the paper (§3–6): a looping plan over STRIPS-style actions with numeric constraints, bounds on its
parameters from a constraint solver, and trial and error within them on a simulated biped.

The pipeline: :func:`load_domain` → :func:`find_loop_plan` → :func:`solve_plan` → :func:`run_attempt` (hill
climbing, each trial a :class:`PlanController` run on the :class:`Biped`); :func:`problem` is the first three,
cached; :func:`run_experiment` is the paper's experiment of many attempts. The registries: ``ROBOTS`` (by name,
:func:`robot_spec`), ``OPTIMIZERS`` (:func:`run_optimizer`), ``SPACES`` (:func:`search_space`). The names load on
first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.gait.constraints import PlanConstraints, solve_plan
    from planlearn.gait.controller import PlanController
    from planlearn.gait.domain import DEFAULT_DOMAIN, Domain
    from planlearn.gait.domain_parser import load_domain, parse_domain
    from planlearn.gait.experiment import AttemptRecord, GaitConfig, GaitProblem, problem, run_attempt, run_experiment
    from planlearn.gait.hillclimb import HillClimbConfig, hill_climb
    from planlearn.gait.optimizers import DEFAULT_OPTIMIZER, OPTIMIZERS, run_optimizer
    from planlearn.gait.parameter_space import ParameterSpace
    from planlearn.gait.planner import LoopPlan, find_loop_plan
    from planlearn.gait.robot import Biped, BipedConfig
    from planlearn.gait.robots import DEFAULT_ROBOT, ROBOTS, robot_spec
    from planlearn.gait.search_spaces import SPACES, search_space

_EXPORTS = {
    "PlanConstraints": "planlearn.gait.constraints",
    "solve_plan": "planlearn.gait.constraints",
    "PlanController": "planlearn.gait.controller",
    "DEFAULT_DOMAIN": "planlearn.gait.domain",
    "Domain": "planlearn.gait.domain",
    "load_domain": "planlearn.gait.domain_parser",
    "parse_domain": "planlearn.gait.domain_parser",
    "AttemptRecord": "planlearn.gait.experiment",
    "GaitConfig": "planlearn.gait.experiment",
    "GaitProblem": "planlearn.gait.experiment",
    "problem": "planlearn.gait.experiment",
    "run_attempt": "planlearn.gait.experiment",
    "run_experiment": "planlearn.gait.experiment",
    "HillClimbConfig": "planlearn.gait.hillclimb",
    "hill_climb": "planlearn.gait.hillclimb",
    "ParameterSpace": "planlearn.gait.parameter_space",
    "LoopPlan": "planlearn.gait.planner",
    "find_loop_plan": "planlearn.gait.planner",
    "DEFAULT_OPTIMIZER": "planlearn.gait.optimizers",
    "OPTIMIZERS": "planlearn.gait.optimizers",
    "run_optimizer": "planlearn.gait.optimizers",
    "Biped": "planlearn.gait.robot",
    "BipedConfig": "planlearn.gait.robot",
    "DEFAULT_ROBOT": "planlearn.gait.robots",
    "ROBOTS": "planlearn.gait.robots",
    "robot_spec": "planlearn.gait.robots",
    "SPACES": "planlearn.gait.search_spaces",
    "search_space": "planlearn.gait.search_spaces",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)
__all__ = [
    "DEFAULT_DOMAIN",
    "DEFAULT_OPTIMIZER",
    "DEFAULT_ROBOT",
    "OPTIMIZERS",
    "ROBOTS",
    "SPACES",
    "AttemptRecord",
    "Biped",
    "BipedConfig",
    "Domain",
    "GaitConfig",
    "GaitProblem",
    "HillClimbConfig",
    "LoopPlan",
    "ParameterSpace",
    "PlanConstraints",
    "PlanController",
    "find_loop_plan",
    "hill_climb",
    "load_domain",
    "parse_domain",
    "problem",
    "robot_spec",
    "run_attempt",
    "run_experiment",
    "run_optimizer",
    "search_space",
    "solve_plan",
]
