"""Filming the robots: one plan-executor trial of the biped, or a controller driving the rover over a step field.

Built on :mod:`planlearn.viz.video` (importing it first also picks the headless GL back-end before MuJoCo loads):
:func:`record_gait_trial` films one trial of the plan controller on the biped; :func:`record_terrain_run` films a
controller driving the rover, frames within each one-second action.
"""

from __future__ import annotations

from planlearn.viz.video import prefer_headless_gl

prefer_headless_gl()  # importing planlearn.viz.video already chose the GL back-end; this keeps it before mujoco

import zlib  # noqa: E402
from collections.abc import Callable, Mapping, Sequence  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import TYPE_CHECKING, Any  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from planlearn.errors import PlanlearnError  # noqa: E402
from planlearn.gait.robot import Biped, BipedConfig  # noqa: E402
from planlearn.sim import require_names  # noqa: E402
from planlearn.viz.video import (  # noqa: E402
    BIPED_CAMERA,
    ROVER_CAMERA,
    FollowCamera,
    VideoConfig,
    VideoInfo,
    VideoRecorder,
)

if TYPE_CHECKING:
    from planlearn.gait.experiment import GaitConfig
    from planlearn.gait.hillclimb import TrialOutcome
    from planlearn.terrain.features import FeatureConfig
    from planlearn.terrain.instructor import InstructorConfig
    from planlearn.terrain.rover import Outcome, Pose, Rover, RoverConfig
    from planlearn.terrain.stepfield import StepField
    from planlearn.terrain.tree import TreeModel


DEFAULT_VIDEO = VideoConfig()  # frozen: one shared default


# ---- gait trials -------------------------------------------------------------------------------------------
class _FilmedBiped(Biped):
    """A biped that calls ``on_tick()`` after every reset and control tick: how a recorder sees a plan trial.

    ``PlanController`` has no per-tick hook; the controller only calls ``reset()`` and ``tick()``, so overriding
    those is enough and leaves the physics untouched (the hook only reads the state).
    """

    def __init__(self, config: BipedConfig | None = None) -> None:
        self.on_tick: Callable[[], None] | None = None  # before Biped.__init__, which calls reset()
        super().__init__(config)

    def reset(self) -> None:
        super().reset()
        if self.on_tick is not None:
            self.on_tick()

    def tick(self) -> None:
        super().tick()
        if self.on_tick is not None:
            self.on_tick()


@dataclass(frozen=True)
class GaitVideo:
    outcome: TrialOutcome
    video: VideoInfo


def reference_assignment(config: GaitConfig | None = None) -> dict[str, float]:
    """The hand-tuned reference gait as a full assignment of the plan's parameters."""
    from planlearn.gait.analysis import reference_point
    from planlearn.gait.experiment import GaitConfig, problem

    constraints = problem(config or GaitConfig()).constraints
    space = constraints.space
    return space.to_assignment(reference_point(space.free))


def record_gait_trial(
    out: str | Path,
    assignment: Mapping[str, float] | None = None,
    *,
    seed: int = 0,
    config: GaitConfig | None = None,
    video: VideoConfig = DEFAULT_VIDEO,
    camera: FollowCamera = BIPED_CAMERA,
) -> GaitVideo:
    """Film one trial of the plan on the biped of attempt ``seed`` (its mass and friction perturbation).

    ``assignment`` gives the plan's parameters, e.g. an attempt's ``best_params``; ``None`` runs the hand-tuned
    reference gait. The trial is the one learning would run: same plan, robot, target and time limit, and the
    same outcome (filming only reads the state).
    """
    from planlearn.gait.controller import PlanController
    from planlearn.gait.experiment import GaitConfig, attempt_perturbation, problem

    config = config or GaitConfig()
    gait = problem(config)
    plan, constraints = gait.plan, gait.constraints
    if assignment is None:
        assignment = reference_assignment(config)
    mass, friction = attempt_perturbation(seed, config)
    biped = _FilmedBiped(BipedConfig(mass_scale=mass, friction_scale=friction))
    runner = PlanController(biped, plan, constraints, target_m=config.target_m, time_limit_s=config.time_limit_s)

    def caption(data: mujoco.MjData) -> str:
        action = runner.log[-1][0] if runner.log else "stand"
        return f"t = {data.time:5.2f} s   walked {max(0.0, biped.progress()):.3f} m\n{action}"

    with VideoRecorder(out, biped.model, camera, video, caption) as rec:
        biped.on_tick = lambda: rec.observe(biped.data)
        outcome = runner.run(assignment)
        biped.on_tick = None
        info = rec.finish()
    return GaitVideo(outcome, info)


# ---- terrain runs ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TerrainRun:
    """A controller's run on one field: its actions, the tracked pose before the first and after each action."""

    controller: str
    actions: tuple[str, ...]
    poses: tuple[Pose, ...]
    outcome: Outcome
    video: VideoInfo | None = None
    replay_exact: bool = True  # the filmed replay of each action ended in the rover's own state, bit for bit

    def path_xy(self) -> np.ndarray:
        """(n, 2) x, y of the poses, m."""
        return np.array([(p.x_m, p.y_m) for p in self.poses]).reshape(-1, 2)

    def to_json(self) -> dict[str, Any]:
        """The form of a path in evaluate's JSON (``path``: [x, y, yaw] per pose; ``action_sequence``)."""
        return {
            "controller": self.controller,
            "outcome": "success" if self.outcome.success else "failure",
            "reason": self.outcome.status.value,
            "action_sequence": list(self.actions),
            "path": [[round(p.x_m, 4), round(p.y_m, 4), round(p.yaw_rad, 4)] for p in self.poses],
        }


Controller = str | Sequence[str] | Callable[["Rover"], str]


class InstructorFailedError(PlanlearnError):
    """The instructor's search found no path on the field, so there is no run to show."""


def _policy(
    controller: Controller,
    rover: Rover,
    model: TreeModel | None,
    instructor: InstructorConfig | None,
    features: FeatureConfig | None,
    seed: int,
    field_id: str,
) -> tuple[str, Callable[[Rover], str]]:
    """(name, policy) for a controller name of ``planlearn.terrain.evaluate.CONTROLLERS``, actions or a callable."""
    from planlearn.terrain.rover import ACTION_NAMES

    if callable(controller):
        return getattr(controller, "__name__", "policy"), controller
    if not isinstance(controller, str):
        actions = list(controller)
        unknown = sorted(set(actions) - set(ACTION_NAMES))
        if unknown:
            raise ValueError(f"unknown actions {unknown}; known: {', '.join(ACTION_NAMES)}")
        queue = iter(actions)
        return "actions", lambda _: next(queue)
    if controller == "tree":
        from planlearn.terrain.evaluate import TreePolicy

        if model is None:
            raise ValueError("the tree controller needs a model (--model MODEL.json)")
        return "tree", TreePolicy(model, features)
    if controller == "instructor":
        from planlearn.terrain.instructor import Instructor, InstructorConfig

        found = Instructor(instructor or InstructorConfig()).search(rover)
        if not found.found:
            raise InstructorFailedError(
                f"the instructor found no path ({found.status} after {found.expanded} "
                "expansions); raise --budget or choose another field"
            )
        return "instructor", _policy(found.actions, rover, model, instructor, features, seed, field_id)[1]
    if controller == "always-forward":
        return "always-forward", lambda _: "forward"
    if controller == "random":
        # evaluate's seeding, so the same field id and seed give the run it scored
        rng = np.random.default_rng([seed, zlib.crc32(field_id.encode())])
        return "random", lambda _: ACTION_NAMES[int(rng.integers(len(ACTION_NAMES)))]
    raise ValueError(f"unknown controller {controller!r}; known: tree, instructor, always-forward, random")


def record_terrain_run(
    field: StepField,
    controller: Controller,
    out: str | Path | None,
    *,
    model: TreeModel | None = None,
    rover_config: RoverConfig | None = None,
    instructor: InstructorConfig | None = None,
    features: FeatureConfig | None = None,
    seed: int = 0,
    field_id: str = "",
    max_actions: int | None = None,
    video: VideoConfig = DEFAULT_VIDEO,
    camera: FollowCamera = ROVER_CAMERA,
) -> TerrainRun:
    """Drive ``controller`` on ``field`` until the run ends (or ``max_actions``); film it to ``out`` (``None``: only
    trace the poses, no GL needed).

    ``controller``: ``"tree"`` (needs ``model``), ``"instructor"`` (searches first, then drives its path),
    ``"always-forward"``, ``"random"`` (evaluate's seeding from ``seed`` and ``field_id``), a sequence of action
    names, or a callable ``policy(rover) -> action``. The rover runs each one-second action in one call; to show
    frames within it, the action is replayed from the snapshot taken before it on a second ``MjData`` of the same
    model, step by step, which reproduces the rover's physics bit for bit (``replay_exact`` checks it).
    """
    from planlearn.sim.simulation import STATE_SPEC
    from planlearn.terrain.rover import Rover, RoverConfig

    rover = Rover(field, rover_config or RoverConfig())
    name, policy = _policy(controller, rover, model, instructor, features, seed, field_id)
    outcome = rover.reset()
    actions: list[str] = []
    poses = [outcome.pose]
    exact = True
    sim_model = rover.sim.model
    (chassis,) = require_names(sim_model, mujoco.mjtObj.mjOBJ_BODY, ["chassis"])

    def caption(data: mujoco.MjData) -> str:
        x = float(data.xpos[chassis, 0]) - rover.start_x_m
        last = actions[-1] if actions else "start"
        return f"{name}   t = {data.time:5.1f} s   advanced {x:+.2f} m\naction {len(actions)}: {last}"

    rec = VideoRecorder(out, sim_model, camera, video, caption) if out is not None else None
    shadow = mujoco.MjData(sim_model) if rec is not None else None
    try:
        if rec is not None:
            rec.observe(rover.sim.data)
        while not outcome.done and (max_actions is None or len(actions) < max_actions):
            action = policy(rover)
            before = rover.sim.snapshot()
            outcome = rover.apply(action)
            actions.append(action)
            poses.append(outcome.pose)
            if rec is not None and shadow is not None:
                mujoco.mj_setState(sim_model, shadow, np.array(before.state), STATE_SPEC)
                shadow.ctrl[:] = rover.sim.data.ctrl  # the action's wheel speeds (the state held the previous ones)
                for _ in range(round((rover.sim.time - before.time) / rover.sim.timestep)):
                    mujoco.mj_step(sim_model, shadow)
                    rec.observe(shadow)
                exact = exact and bool(np.array_equal(shadow.qpos, rover.sim.data.qpos))
        info = rec.finish() if rec is not None else None
    finally:
        if rec is not None:
            rec.abort()
    return TerrainRun(name, tuple(actions), tuple(poses), outcome, info, exact)
