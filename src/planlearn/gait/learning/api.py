"""The gait's front door: load a robot, learn its gait, run the paper's experiment, compare the learners.

Each function takes the robot as a name (``"cycloid"``, ``"quadruped"``), a description file or a
:class:`~planlearn.gait.robots.spec.RobotSpec`; its domain, target and time limit are the robot's own unless given.
Other keyword settings are fields of :class:`~planlearn.gait.learning.config.GaitConfig` (``mass_scale=1.2``,
``realism=AX12_REALISM``, ``constrained=False`` …). The problem (the looping plan and its bounds) is solved once per
call; the results are typed and saved as JSON (``.save(path)``, ``Attempt.load(path)``).

Examples:
    >>> import planlearn.gait.learning.api as g
    >>> robot = g.load_robot("quadruped")
    >>> attempt = g.learn(robot, seed=0, max_trials=5)  # doctest: +SKIP
    >>> print(attempt.table())  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from planlearn.gait.learning.attempt import Attempt, run_attempt
from planlearn.gait.learning.compare import run_comparison
from planlearn.gait.learning.comparison import CompareConfig, Comparison
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Experiment, run_experiment
from planlearn.gait.learning.hillclimb import HillClimbConfig, Trial
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER
from planlearn.gait.learning.problem import problem
from planlearn.gait.robots.registry import ROBOTS, robot_spec
from planlearn.gait.robots.spec import RobotSpec

__all__ = ["COMPARED", "Attempt", "Comparison", "Experiment", "compare", "configure", "experiment", "learn",
           "load_robot"]  # fmt: skip

COMPARED = ("hill-climb", "random", "cma-es", "tpe", "tpe-centred")
"""The learners :func:`compare` compares by default (``gp`` needs torch)."""

RobotLike = str | Path | RobotSpec
"""A robot as the front door takes it: a registered name, a description file, or a description."""


def load_robot(name_or_path: str | Path) -> RobotSpec:
    """A robot's description: one of the robots planlearn ships, or a description file (docs/own-robot.md).

    Args:
        name_or_path: a name of [`ROBOTS`][] (``"cycloid"``, ``"quadruped"``) or
            the path of a description file (TOML).

    Returns:
        The description, read and checked.

    Raises:
        InputError: an unknown name, or a file that cannot be read or has a mistake (one line naming it).

    Examples:
        >>> load_robot("quadruped").joints[:2]
        ('fl_hip_roll', 'fl_hip_pitch')
    """
    return robot_spec(_robot_name(name_or_path))


def _robot_name(robot: RobotLike) -> str:
    """What a configuration records for ``robot``: a registered name, else the description file's absolute path."""
    if isinstance(robot, RobotSpec):
        named = [n for n, p in ROBOTS.items() if p.resolve() == Path(robot.path).resolve()]
        name = named[0] if named else str(Path(robot.path).resolve())
        if robot_spec(name) != robot:
            raise ValueError(f"the RobotSpec differs from its description file {robot.path}: save it there first")
        return name
    if isinstance(robot, str) and robot in ROBOTS:
        return robot
    return str(Path(robot).resolve())


def configure(robot: RobotLike, *, optimizer: str = DEFAULT_OPTIMIZER, max_trials: int = 150,
              target_m: float | None = None, **settings: Any) -> GaitConfig:  # fmt: skip
    """The configuration of an attempt on ``robot`` (what :func:`learn` and :func:`experiment` run).

    Args:
        robot: a robot name, a description file or a description.
        optimizer: the learner (:data:`~planlearn.gait.learning.optimizers.OPTIMIZERS`).
        max_trials: the trial budget of an attempt.
        target_m: the distance that makes a trial a success; None: the robot's.
        **settings: other fields of :class:`GaitConfig` (``hill`` for the hill climber's other settings).

    Returns:
        The configuration.

    Raises:
        TypeError: a setting that is not a field of :class:`GaitConfig`.
        InputError: the robot cannot be read.
    """
    fields = {f.name for f in dataclasses.fields(GaitConfig)} - {"robot", "optimizer"}
    unknown = sorted(set(settings) - fields)
    if unknown:
        raise TypeError(f"unknown setting {unknown[0]!r}; the settings are {', '.join(sorted(fields))}")
    settings["hill"] = dataclasses.replace(settings.get("hill", HillClimbConfig()), max_trials=max_trials)
    if target_m is not None:
        settings["target_m"] = target_m
    return GaitConfig.for_robot(_robot_name(robot), optimizer=optimizer, **settings)


def learn(
    robot: RobotLike,
    *,
    optimizer: str = DEFAULT_OPTIMIZER,
    seed: int = 0,
    max_trials: int = 150,
    target_m: float | None = None,
    on_trial: Callable[[Trial], None] | None = None,
    **settings: Any,
) -> Attempt:
    """One learning attempt on the simulated robot (``planlearn gait learn``).

    Args:
        robot: a robot name, a description file or a description.
        optimizer: the learner.
        seed: the attempt's seed (the same seed gives the same attempt).
        max_trials: the trial budget.
        target_m: the distance that makes a trial a success; None: the robot's.
        on_trial: called after each trial with its ``Trial``.
        **settings: other fields of [`GaitConfig`][].

    Returns:
        The attempt: ``success``, ``trials``, ``best_params``, ``distances_m``, ``table()``, ``save(path)``.

    Examples:
        >>> a = learn("quadruped", seed=0, max_trials=1)  # doctest: +SKIP
        >>> a.success, a.trials  # doctest: +SKIP
        (True, 1)
    """
    config = configure(robot, optimizer=optimizer, max_trials=max_trials, target_m=target_m, **settings)
    return run_attempt(seed, config, on_trial, gait_problem=problem(config))


def experiment(
    robot: RobotLike,
    *,
    attempts: int = 15,
    seed: int = 0,
    optimizer: str = DEFAULT_OPTIMIZER,
    max_trials: int = 150,
    target_m: float | None = None,
    workers: int = 2,
    path: str | Path | None = None,
    progress: bool = False,
    **settings: Any,
) -> Experiment:
    """The paper's experiment (``planlearn gait experiment``): attempt i on seed ``seed + i``, in parallel.

    Args:
        robot: a robot name, a description file or a description.
        attempts: how many attempts.
        seed: the first attempt's seed.
        optimizer: the learner.
        max_trials: the trial budget of each attempt.
        target_m: the distance that makes a trial a success; None: the robot's.
        workers: parallel processes.
        path: the experiment file: every finished attempt is kept there, and a rerun with the same settings resumes
            it (other settings are refused, naming each).
        progress: show a progress bar.
        **settings: other fields of [`GaitConfig`][].

    Returns:
        The experiment: ``attempts``, ``summary()``, ``table()`` (beside the paper's row), ``save(path)``.

    Raises:
        InputError: ``path`` holds another kind of file, or attempts of other settings.
    """
    config = configure(robot, optimizer=optimizer, max_trials=max_trials, target_m=target_m, **settings)
    return run_experiment(attempts, seed, config, workers, path, progress, gait_problem=problem(config))


def compare(
    robot: RobotLike,
    *,
    optimizers: Sequence[str] = COMPARED,
    spaces: Sequence[str] = ("constrained",),
    attempts: int = 15,
    seed: int = 0,
    max_trials: int = 150,
    target_m: float | None = None,
    workers: int = 2,
    path: str | Path | None = None,
    progress: bool = False,
    plan_time_limit_s: float | None = None,
    **settings: Any,
) -> Comparison:
    """Every learner on every search space, the same seeds and trials (``planlearn gait compare``).

    Args:
        robot: a robot name, a description file or a description.
        optimizers: the learners.
        spaces: the search spaces ([`SPACES`][]).
        attempts: attempts per cell; attempt i of every cell on seed ``seed + i``.
        seed: the first seed.
        max_trials: the trial budget of each attempt.
        target_m: the distance that makes a trial a success; None: the robot's.
        workers: parallel processes.
        path: the comparison file, resumed as [`experiment`][]'s.
        progress: show a progress bar.
        plan_time_limit_s: give up the loop search after this many seconds (planned first, before any attempt).
        **settings: other fields of [`GaitConfig`][].

    Returns:
        The comparison: ``cells``, ``summary()``, ``table()`` (Markdown), ``save(path)``.

    Raises:
        OptionError: an unknown learner or space, or a learner whose package is missing.
        InputError: ``path`` holds another kind of file, or attempts of other settings.
    """
    gait = configure(robot, max_trials=max_trials, target_m=target_m, **settings)
    config = CompareConfig(tuple(dict.fromkeys(optimizers)), tuple(dict.fromkeys(spaces)), max_trials, gait)
    solved = problem(gait, plan_time_limit_s)
    return run_comparison(attempts, seed, config, workers, path, progress, gait_problem=solved)
