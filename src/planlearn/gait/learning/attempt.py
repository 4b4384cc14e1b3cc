"""One learning attempt (§6): a robot perturbed by the attempt's seed, its learner on the solved problem's space, and
the attempt's record (:class:`Attempt`, the ``gait learn --json`` file, format ``planlearn.gait.attempt/1``).

An attempt = plan → constraint bounds → learning on the simulated robot (the cycloid biped by default,
``GaitConfig.robot`` names another of ``gait.robots``; the default learner, or ``GaitConfig.optimizer``'s). The
caller solves the configuration's :class:`~planlearn.gait.learning.problem.GaitProblem` once and passes it to every
attempt; each attempt builds its own robot (milliseconds).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from planlearn.formats import FormatError, JsonObject, SavedJson
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.controller import ControllerConfig, PlanController
from planlearn.gait.learning.hillclimb import Trial, TrialOutcome
from planlearn.gait.learning.optimizers import SearchSettings, run_optimizer
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.learning.results import (
    BOOLEAN,
    DISTANCES,
    DURATION,
    NUMBER,
    PARAMETER,
    SCALE,
    SEED,
    TEXT,
    TRIALS,
    checked,
    versioned,
)
from planlearn.gait.planning.parameter_space import ParameterSpace
from planlearn.gait.robots.registry import robot_spec
from planlearn.gait.robots.robot import Robot, RobotConfig


# ---- one attempt ----------------------------------------------------------------------------------------------
def attempt_perturbation(seed: int, config: GaitConfig) -> tuple[float, float]:
    """The robot's perturbation in the attempt of ``seed``.

    Args:
        seed: the attempt's seed.
        config: the configuration (its fixed scales and ``perturb_sd``).

    Returns:
        The (mass, friction) scales: the fixed scales times a seeded random factor.
    """
    rng = np.random.default_rng([seed, 1])
    m, f = (1.0 + config.perturb_sd * rng.standard_normal(2)) if config.perturb_sd > 0 else (1.0, 1.0)
    return config.mass_scale * max(0.5, float(m)), config.friction_scale * max(0.2, float(f))


def controller_config(config: GaitConfig) -> ControllerConfig:
    """The trial as the configuration and its robot set it.

    Args:
        config: the configuration.

    Returns:
        The plan controller's target, time limit and the robot's default joint speed.
    """
    speed = robot_spec(config.robot).default_speed_rad_s
    return ControllerConfig(target_m=config.target_m, time_limit_s=config.time_limit_s, default_speed=speed)


def build_runner(config: GaitConfig, seed: int, gait_problem: GaitProblem) -> tuple[ParameterSpace, PlanController]:
    """What an attempt's trials run on.

    Args:
        config: the attempt's configuration.
        seed: the attempt's seed (its robot's perturbation and realism).
        gait_problem: the configuration's solved problem.

    Returns:
        The attempt's search space, and a plan controller on a robot of its own, perturbed and seeded by ``seed``.
    """
    space = gait_problem.space(config)
    mass, friction = attempt_perturbation(seed, config)
    robot = Robot(RobotConfig(robot=robot_spec(config.robot), mass_scale=mass, friction_scale=friction,
                              realism=config.realism))  # fmt: skip
    robot.reseed(seed)  # the realism's trial k of this attempt draws from (seed, k)
    return space, PlanController(robot, gait_problem.plan, gait_problem.constraints, controller_config(config))


def start_point(space: ParameterSpace, params: Mapping[str, float]) -> np.ndarray:
    """A run's parameters as a point of ``space``.

    Args:
        space: the space.
        params: parameters by name (a run's ``best_params``).

    Returns:
        The free parameters of ``params``, in the space's order.

    Raises:
        ValueError: a free parameter is missing, or the point is outside the space's constraints.
    """
    missing = [n for n in space.free if n not in params]
    if missing:
        raise ValueError(f"the start lacks {len(missing)} free parameter(s) of this space: {', '.join(missing[:3])}"
                         + (" …" if len(missing) > 3 else ""))  # fmt: skip
    x = space.from_assignment(params)
    if not space.is_feasible(x):
        raise ValueError("the start is outside this space's constraints (learned with another domain or settings?)")
    return x


def search_settings(config: GaitConfig, space: ParameterSpace) -> SearchSettings:
    """What the learner of an attempt is given.

    Args:
        config: the attempt's configuration.
        space: the space it searches.

    Returns:
        The budget, the hill climber's settings and the start point (the configuration's ``start`` in ``space``).

    Raises:
        ValueError: the configuration's start is not a point of ``space``.
    """
    start = None if config.start is None else tuple(map(float, start_point(space, dict(config.start))))
    return SearchSettings(config.hill.max_trials, config.hill, start)


def run_attempt(
    seed: int,
    config: GaitConfig,
    on_trial: Callable[[Trial], None] | None = None,
    *,
    gait_problem: GaitProblem | None = None,
) -> Attempt:
    """One learning attempt in the simulator: the same seed and configuration give the same attempt.

    Args:
        seed: the attempt's seed (its robot's perturbation, its realism's draws, its learner's choices).
        config: the configuration.
        on_trial: called after each trial.
        gait_problem: the configuration's solved problem ([`problem`][]); None: solved here.

    Returns:
        The attempt.
    """
    t0 = time.perf_counter()
    space, runner = build_runner(config, seed, gait_problem or problem(config))

    def evaluate(x: np.ndarray) -> TrialOutcome:
        return runner.run(space.to_assignment(x))

    result = run_optimizer(config.optimizer, space, evaluate, seed, search_settings(config, space), on_trial)
    mass, friction = attempt_perturbation(seed, config)
    return Attempt(
        seed=seed,
        success=result.success,
        trials=result.trials,
        best_distance_m=result.best_distance_m,
        best_params=space.to_assignment(np.asarray(result.best_params)),
        distances_m=tuple(t.outcome.distance_m for t in result.history),
        mass_scale=mass,
        friction_scale=friction,
        wall_time_s=time.perf_counter() - t0,
        restarts=result.restarts,
        learner=config.optimizer,
    )


# ---- the record -----------------------------------------------------------------------------------------------
ATTEMPT_FIELDS: dict[str, JsonObject] = {
    "seed": SEED, "success": BOOLEAN, "trials": TRIALS, "best_distance_m": NUMBER,
    "best_params": {"type": "object", "additionalProperties": PARAMETER,
                    "description": "an object of parameter names and numbers"},
    "distances_m": DISTANCES, "mass_scale": SCALE, "friction_scale": SCALE, "wall_time_s": DURATION,
    "restarts": TRIALS, "learner": TEXT,
}  # fmt: skip
_OPTIONAL = ("restarts", "learner")


def record_schema(what: str, **more: JsonObject) -> JsonObject:
    """The JSON Schema of an attempt's record.

    Args:
        what: what the record is, for errors ("an attempt's record").
        **more: required fields besides the attempt's own (a cell's), with their schemas.

    Returns:
        The schema.
    """
    fields = {**ATTEMPT_FIELDS, **more}
    required = [k for k in fields if k not in _OPTIONAL]
    return {"type": "object", "required": required, "properties": fields, "description": f"{what} (an object)"}


ATTEMPT_SCHEMA = record_schema("an attempt's record")


@dataclass(frozen=True)
class AttemptTrial:
    """One trial of an attempt, as its record keeps it: its number (from 1), the distance walked, the best
    distance so far, and whether it reached the target (only an attempt's last trial can)."""

    index: int
    distance_m: float
    best_distance_m: float
    success: bool


@dataclass(frozen=True)
class Attempt(SavedJson):
    """One learning attempt: its seed, outcome, trials and best parameters, the robot's perturbation, its learner.

    Examples:
        >>> attempt = Attempt.load("attempt.json")  # doctest: +SKIP
        >>> print(attempt.table())  # doctest: +SKIP
        seed 0: reached the target after 1 trials; best distance 0.302 m
    """

    FORMAT: ClassVar[str] = "planlearn.gait.attempt/1"
    KIND: ClassVar[str] = "a gait attempt"

    seed: int
    """The attempt's seed: the same seed and settings give the same attempt."""
    success: bool
    """Whether a trial reached the target distance."""
    trials: int
    """How many trials ran."""
    best_distance_m: float
    """The longest walk of any trial (metres; -inf when no trial ran)."""
    best_params: Mapping[str, float]
    """Every parameter of the plan, by name, of the best trial."""
    distances_m: tuple[float, ...]
    """Each trial's distance, in order: the learning curve (metres)."""
    mass_scale: float
    """The robot's mass perturbation in this attempt."""
    friction_scale: float
    """The robot's friction perturbation in this attempt."""
    wall_time_s: float
    """How long the attempt took (seconds)."""
    restarts: int = 0
    """How many times the hill climber restarted."""
    learner: str | None = None
    """The learner's name (``OPTIMIZERS``); None for an older record that does not name it."""

    @property
    def history(self) -> tuple[AttemptTrial, ...]:
        """Each trial, in order (the learning curve as typed records)."""
        best, out = -float("inf"), []
        for i, d in enumerate(self.distances_m, 1):
            best = max(best, d)
            out.append(AttemptTrial(i, d, best, self.success and i == len(self.distances_m)))
        return tuple(out)

    def table(self) -> str:
        """The attempt as ``gait learn`` prints it.

        Returns:
            The outcome on one line, then each learned parameter and its value.
        """
        verdict = "reached the target" if self.success else "did not reach the target"
        lines = [f"seed {self.seed}: {verdict} after {self.trials} trials; best distance {self.best_distance_m:.3f} m"]
        lines += [f"  {name:60s} {value: .4f}" for name, value in self.best_params.items()]
        return "\n".join(lines)

    def to_record(self) -> JsonObject:
        """The attempt as a record inside another file (an experiment's, a robot run's).

        Returns:
            Its fields by name, without a format key.
        """
        record: JsonObject = {
            "seed": self.seed, "success": self.success, "trials": self.trials,
            "best_distance_m": self.best_distance_m, "best_params": dict(self.best_params),
            "distances_m": list(self.distances_m), "mass_scale": self.mass_scale,
            "friction_scale": self.friction_scale, "wall_time_s": self.wall_time_s, "restarts": self.restarts,
        }  # fmt: skip
        if self.learner is not None:
            record["learner"] = self.learner
        return record

    def to_json(self) -> JsonObject:
        """The attempt as ``save`` writes it (the ``gait learn --json`` file).

        Returns:
            The record with its format key.
        """
        return {"format": self.FORMAT, **self.to_record()}

    @classmethod
    def from_json(cls, obj: Any) -> Attempt:
        """The attempt of a ``gait learn --json`` file.

        Args:
            obj: the file's JSON (with its format key, or an older version-1 file without one).

        Returns:
            The attempt.

        Raises:
            FormatError: another format, or a field missing or of the wrong type.
        """
        return cls.from_record(versioned(obj, cls.FORMAT))

    @classmethod
    def from_record(cls, obj: Any, learner: str | None = None) -> Attempt:
        """The attempt a record holds (an experiment's attempt, a robot run's file: other keys are ignored).

        Args:
            obj: the record.
            learner: the learner when the record does not name one (an experiment's configuration's).

        Returns:
            The attempt.

        Raises:
            FormatError: the record lacks a field or has one of the wrong type (the message says which).
        """
        r = checked(obj, ATTEMPT_SCHEMA)
        try:
            attempt = cls(
                seed=int(r["seed"]), success=r["success"], trials=int(r["trials"]),
                best_distance_m=float(r["best_distance_m"]),
                best_params={str(k): float(v) for k, v in r["best_params"].items()},
                distances_m=tuple(float(d) for d in r["distances_m"]), mass_scale=float(r["mass_scale"]),
                friction_scale=float(r["friction_scale"]), wall_time_s=float(r["wall_time_s"]),
                restarts=int(r.get("restarts", 0)), learner=r.get("learner", learner),
            )  # fmt: skip
        except OverflowError:
            raise FormatError("a number too large for a float") from None
        _check_consistent(attempt)
        return attempt


def best_attempt(attempts: Iterable[Attempt]) -> Attempt:
    """The best of a run's attempts, the one ``--init-from`` starts from.

    Args:
        attempts: the attempts.

    Returns:
        A success in the fewest trials, else the longest walk.

    Raises:
        ValueError: there are no attempts.
    """
    rows = list(attempts)
    if not rows:
        raise ValueError("no attempts")
    return min(rows, key=lambda a: (not a.success, a.trials if a.success else -a.best_distance_m))


def _check_consistent(a: Attempt) -> None:
    """An attempt's numbers agree with each other, as planlearn writes them (a hand-edited record may not)."""
    if a.trials != len(a.distances_m):
        raise FormatError(f"seed {a.seed}: trials is {a.trials}, but distances_m has {len(a.distances_m)} trials")
    best = max(a.distances_m, default=-math.inf)
    if a.best_distance_m != best:
        raise FormatError(f"seed {a.seed}: best_distance_m is {a.best_distance_m!r}, but the longest of distances_m "
                          f"is {best!r}")  # fmt: skip
    if a.success and not a.trials:
        raise FormatError(f"seed {a.seed}: a success with no trial")


def resumed_attempt_problem(attempts: Sequence[Attempt], config: GaitConfig, max_trials: int | None = None
                            ) -> str | None:  # fmt: skip
    """Why attempts a file holds cannot be the resumed run's (None: they can): each seed once, no more trials than
    the budget, the robot's perturbation the one the seed and settings give, the settings' learner.

    Args:
        attempts: the file's attempts (of one cell, for a comparison).
        config: the resumed run's configuration.
        max_trials: the trial budget (None: the configuration's).

    Returns:
        The first problem, naming the attempt's seed, or None.
    """
    budget = config.hill.max_trials if max_trials is None else max_trials
    seen: set[int] = set()
    for a in attempts:
        if a.seed in seen:
            return f"seed {a.seed} is there twice"
        seen.add(a.seed)
        if a.trials > budget:
            return f"seed {a.seed} ran {a.trials} trials, more than the budget of {budget}"
        if (a.mass_scale, a.friction_scale) != attempt_perturbation(a.seed, config):
            return f"seed {a.seed}: its robot's perturbation is not the one this seed and these settings give"
    return None
