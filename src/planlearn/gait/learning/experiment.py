"""The paper's experiment (§6): independent learning attempts, each from its own seeded random start.

An attempt = plan → constraint bounds → learning on the simulated robot (the cycloid biped by default,
``GaitConfig.robot`` names another of ``gait.robots``; the paper's hill climber by default, ``GaitConfig.optimizer``
names another of ``gait.optimizers``, and ``GaitConfig.start`` its first point).
Attempts run in parallel processes; after each one finishes the JSON is rewritten atomically, so an interrupted
experiment resumes from the attempts it already has (same configuration required).
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from planlearn.gait.language.domain import DEFAULT_DOMAIN, Domain
from planlearn.gait.learning.controller import ControllerConfig, PlanController
from planlearn.gait.learning.hillclimb import ClimbResult, HillClimbConfig, Trial, TrialOutcome
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER, SearchSettings, run_optimizer
from planlearn.gait.learning.results import load_attempts, save_attempts, summarise
from planlearn.gait.planning.constraints import PlanConstraints, solve_plan
from planlearn.gait.planning.domains import load_domain
from planlearn.gait.planning.parameter_space import ParameterSpace
from planlearn.gait.planning.planner import LoopPlan, find_loop_plan
from planlearn.gait.robots.binding import check_domain, check_model, check_ranges
from planlearn.gait.robots.realism import RealismConfig
from planlearn.gait.robots.registry import DEFAULT_ROBOT, robot_spec
from planlearn.gait.robots.robot import Robot, RobotConfig
from planlearn.locks import exclusive
from planlearn.parallel import make_executor
from planlearn.sim import load_model

PAPER_ROW = {"attempts": 15, "successes": 14, "min": 9, "max": 92, "mean": 42.0, "median": None}


@dataclass(frozen=True)
class GaitConfig:
    """Everything one learning attempt depends on, besides its seed."""

    domain_path: str = str(DEFAULT_DOMAIN)
    max_depth: int = 24
    margin: float = 1e-3
    constrained: bool = True  # False: the ablation, parameters drawn from the joint-limit box only
    tie_prefix: bool = True  # the run-up into the loop uses the loop's parameters
    symmetric: bool = True  # mirror-image actions (a left and a right step) share parameters
    target_m: float = 0.5
    time_limit_s: float = 60.0
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    perturb_sd: float = 0.0  # per-attempt random perturbation of mass and friction (relative sd)
    hill: HillClimbConfig = field(default_factory=HillClimbConfig)
    realism: RealismConfig = field(default_factory=RealismConfig)  # servo/sensor realism, push, tilt (off)
    optimizer: str = DEFAULT_OPTIMIZER  # the learner, by its name in gait.optimizers.OPTIMIZERS (max_trials: hill's)
    # The first trial's parameters by name (the free ones of the space; e.g. the best of a run on another robot:
    # ``gait learn --init-from run.json``); None: the learner's own first point.
    start: tuple[tuple[str, float], ...] | None = None
    robot: str = DEFAULT_ROBOT  # a name of gait.robots.ROBOTS or a robot description file

    @classmethod
    def for_robot(cls, robot: str, **settings: Any) -> GaitConfig:
        """A configuration on ``robot`` whose domain, target and time limit default to the robot's own."""
        spec = robot_spec(robot)
        settings.setdefault("domain_path", spec.domain)
        settings.setdefault("target_m", spec.target_m)
        settings.setdefault("time_limit_s", spec.time_limit_s)
        return cls(robot=robot, **settings)

    @classmethod
    def from_json(cls, obj: Mapping[str, Any]) -> GaitConfig:
        """The configuration ``to_json`` wrote (other keys ignored), so a file's trials are replayed as run; a
        learner not recorded is the hill climber's, as in files from before learners had names. A bad value is a
        TypeError or ValueError."""
        known = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in obj.items() if k in known}
        values.setdefault("optimizer", "hill-climb")
        if isinstance(values.get("hill"), Mapping):
            values["hill"] = HillClimbConfig(**values["hill"])
        if "realism" in values:
            values["realism"] = RealismConfig.from_json(values["realism"])
        if isinstance(values.get("start"), Mapping):
            values["start"] = tuple((str(k), float(v)) for k, v in values["start"].items())
        return cls(**values)

    @classmethod
    def defaults_json(cls) -> dict[str, Any]:
        """What a file that does not record a setting had: the default, but for the learner — a file without one
        is the hill climber's (``to_json`` leaves it out, as files from before learners had names do)."""
        return dataclasses.asdict(cls(optimizer="hill-climb"))

    def to_json(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        # recorded only when not the defaults, so files written before these existed still resume
        if self.robot == DEFAULT_ROBOT:
            del d["robot"]
        if not self.realism.enabled:
            del d["realism"]
        if self.optimizer == "hill-climb":  # files from before learners had names are the hill climber's
            del d["optimizer"]
        if self.start is None:
            del d["start"]
        else:
            d["start"] = dict(self.start)
        return d


@dataclass(frozen=True)
class AttemptRecord:
    seed: int
    success: bool
    trials: int
    best_distance_m: float
    best_params: dict[str, float]
    distances_m: tuple[float, ...]  # each trial's distance, in order (the learning curve)
    mass_scale: float
    friction_scale: float
    wall_time_s: float
    restarts: int = 0

    def to_json(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["distances_m"] = list(self.distances_m)
        return d


@dataclass(frozen=True, eq=False)
class GaitProblem:
    """What learning needs before the first trial: the domain, its looping plan and the plan's constraints
    (bounds and the learner's parameter space)."""

    domain: Domain
    plan: LoopPlan
    constraints: PlanConstraints


_PROBLEMS: dict[tuple[str, int, float, bool, bool, str], GaitProblem] = {}  # per process, a few configurations


def problem(config: GaitConfig, plan_time_limit_s: float | None = None) -> GaitProblem:
    """The problem of a configuration; cached per process (planning and solving take a few seconds). The loop
    search gives up after ``plan_time_limit_s`` (an error saying so); a problem found is the same whatever the
    limit, so the limit is not part of the cache's key. The robot is checked against the domain before planning
    (every quantity bound) and against the solved bounds after (every commanded joint inside its range)."""
    key = (config.domain_path, config.max_depth, config.margin, config.tie_prefix, config.symmetric, config.robot)
    if key not in _PROBLEMS:
        spec = robot_spec(config.robot)
        model = load_model(spec.scene)
        check_model(spec, model, spec.scene)
        domain = load_domain(config.domain_path)
        check_domain(spec, domain)
        plan = find_loop_plan(domain, max_depth=config.max_depth, time_limit_s=plan_time_limit_s)
        constraints = solve_plan(domain, plan, margin=config.margin, tie_prefix=config.tie_prefix,
                                 symmetric=config.symmetric)  # fmt: skip
        check_ranges(spec, model, constraints, domain)
        if len(_PROBLEMS) >= 4:
            _PROBLEMS.pop(next(iter(_PROBLEMS)))  # the oldest
        _PROBLEMS[key] = GaitProblem(domain, plan, constraints)
    return _PROBLEMS[key]


def attempt_perturbation(seed: int, config: GaitConfig) -> tuple[float, float]:
    """The attempt's (mass, friction) scales: fixed scales times a seeded random factor."""
    rng = np.random.default_rng([seed, 1])
    m, f = (1.0 + config.perturb_sd * rng.standard_normal(2)) if config.perturb_sd > 0 else (1.0, 1.0)
    return config.mass_scale * max(0.5, float(m)), config.friction_scale * max(0.2, float(f))


@lru_cache(maxsize=8)
def _robot(robot: str, mass_scale: float, friction_scale: float, realism: RealismConfig) -> Robot:
    spec = robot_spec(robot)
    return Robot(RobotConfig(robot=spec, mass_scale=mass_scale, friction_scale=friction_scale, realism=realism))


def controller_config(config: GaitConfig) -> ControllerConfig:
    """The trial as the configuration and its robot set it: target, time limit, the robot's joint speed."""
    speed = robot_spec(config.robot).default_speed_rad_s
    return ControllerConfig(target_m=config.target_m, time_limit_s=config.time_limit_s, default_speed=speed)


def build_runner(config: GaitConfig, seed: int) -> tuple[ParameterSpace, PlanController]:
    """The attempt's search space (constrained or the ablation box) and a plan controller on its robot."""
    p = problem(config)
    plan, constraints = p.plan, p.constraints
    space = constraints.space if config.constrained else constraints.space.box_space()
    robot = _robot(config.robot, *attempt_perturbation(seed, config), config.realism)
    robot.reseed(seed)  # the realism's trial k of this attempt draws from (seed, k), whatever ran before in the process
    return space, PlanController(robot, plan, constraints, controller_config(config))


def start_point(space: ParameterSpace, params: Mapping[str, float]) -> np.ndarray:
    """The free parameters of ``params`` (a run's ``best_params``) as a point of ``space``; a ValueError naming
    what is missing or infeasible."""
    missing = [n for n in space.free if n not in params]
    if missing:
        raise ValueError(f"the start lacks {len(missing)} free parameter(s) of this space: {', '.join(missing[:3])}"
                         + (" …" if len(missing) > 3 else ""))  # fmt: skip
    x = space.from_assignment(params)
    if not space.is_feasible(x):
        raise ValueError("the start is outside this space's constraints (learned with another domain or settings?)")
    return x


def search_settings(config: GaitConfig, space: ParameterSpace) -> SearchSettings:
    """What the learner of an attempt is given: the budget, the hill climber's settings and the start point (the
    configuration's ``start`` as a point of ``space``; a ValueError when it is not one)."""
    start = None if config.start is None else tuple(map(float, start_point(space, dict(config.start))))
    return SearchSettings(config.hill.max_trials, config.hill, start)


def run_attempt(seed: int, config: GaitConfig, on_trial: Callable[[Trial], None] | None = None) -> AttemptRecord:
    t0 = time.perf_counter()
    space, runner = build_runner(config, seed)
    mass, friction = attempt_perturbation(seed, config)

    def evaluate(x: np.ndarray) -> TrialOutcome:
        return runner.run(space.to_assignment(x))

    settings = search_settings(config, space)
    # the hill climber through the registry is Algorithm 2 with default_rng([seed, 0]), as before it was there
    result: ClimbResult = run_optimizer(config.optimizer, space, evaluate, seed, settings, on_trial)
    return AttemptRecord(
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
    )


def _attempt_job(job: tuple[int, GaitConfig]) -> dict[str, Any]:
    seed, config = job
    return run_attempt(seed, config).to_json()


def format_table(rows: dict[str, dict[str, Any]]) -> str:
    width = max(28, *(len(name) for name in rows))
    head = f"{'':{width}s} {'attempts':>8s} {'successes':>9s} {'min':>5s} {'max':>5s} {'mean':>6s} {'median':>6s}"
    lines = [head, "-" * len(head)]
    for name, r in rows.items():

        def cell(key: str, w: int, r: dict[str, Any] = r) -> str:
            v = r.get(key)
            return f"{'–':>{w}s}" if v is None else f"{v:>{w}.1f}" if isinstance(v, float) else f"{v:>{w}}"

        lines.append(
            f"{name:{width}s} {cell('attempts', 8)} {cell('successes', 9)} {cell('min', 5)} {cell('max', 5)}"
            f" {cell('mean', 6)} {cell('median', 6)}"
        )
    return "\n".join(lines)


def run_experiment(
    attempts: int,
    seed: int,
    config: GaitConfig,
    workers: int = 2,
    json_path: str | Path | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Attempt i uses seed ``seed + i`` (so ``gait learn --seed`` reproduces it alone). With ``json_path`` the
    finished attempts are kept in that file (:mod:`planlearn.gait.learning.results`): a rerun resumes them, and keeps
    every
    attempt the file has even when it asks for fewer or other seeds. The result holds the attempts asked for."""
    from tqdm import tqdm

    path = Path(json_path) if json_path else None
    with exclusive(path) if path else contextlib.nullcontext():  # one writer per file
        done = load_attempts(path, config.to_json(), GaitConfig.defaults_json()) if path else {}
        seeds = [seed + i for i in range(attempts)]
        todo = [(s, config) for s in seeds if s not in done]
        t0 = time.perf_counter()
        bar = tqdm(total=attempts, initial=attempts - len(todo), desc="attempts", disable=not progress, unit="att")
        with bar:
            for (s, _), rec in make_executor(workers).map_unordered(_attempt_job, todo):
                done[s] = rec
                if path:
                    save_attempts(path, config.to_json(), done)  # after each attempt: an interruption keeps it
                bar.update(1)
    records = [done[s] for s in seeds]
    out = {"config": config.to_json(), "seed": seed, "attempts": records, "summary": summarise(records)}
    out["wall_time_s"] = time.perf_counter() - t0
    return out
