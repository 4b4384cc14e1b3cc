"""Filming the robots: one plan-controller trial of a gait robot, or a controller driving the rover over a step field.

Built on :mod:`planlearn.viz.video`: :func:`record_gait_trial` films one trial of the plan controller on the
configuration's robot (the biped by default);
:func:`record_terrain_run` films a controller of :mod:`planlearn.terrain.control.policies` driving the rover, through
the same run loop as the evaluation (``drive_run``), frames within each one-second action.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.learning.controller import PlanController
from planlearn.gait.learning.experiment import GaitConfig, attempt_perturbation, controller_config, problem
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.robots.registry import robot_spec
from planlearn.gait.robots.robot import Robot, RobotConfig
from planlearn.sim import require_names
from planlearn.sim.render import FollowCamera
from planlearn.sim.simulation import STATE_SPEC
from planlearn.terrain.control.envisage import EnvisageConfig, EnvisagePolicy
from planlearn.terrain.control.evaluate import path_json
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.control.policies import ActionSequence, Policy, PolicyOptions, drive_run, make_controller
from planlearn.terrain.learning.features import FeatureConfig
from planlearn.terrain.learning.trees import TreeModel
from planlearn.terrain.world.mapping import TerrainMap
from planlearn.terrain.world.rover import Outcome, Pose, Rover, RoverConfig, RoverSnapshot
from planlearn.terrain.world.stepfield import StepField
from planlearn.viz.map_inset import map_image, paste_top_right
from planlearn.viz.video import BIPED_CAMERA, ROVER_CAMERA, VideoConfig, VideoInfo, VideoRecorder

DEFAULT_VIDEO = VideoConfig()  # frozen: one shared default


# ---- gait trials -------------------------------------------------------------------------------------------
class _FilmedRobot(Robot):
    """A robot that calls ``on_tick()`` after every reset and control tick: how a recorder sees a plan trial.

    ``PlanController`` has no per-tick hook; the controller only calls ``reset()`` and ``tick()``, so overriding
    those is enough and leaves the physics untouched (the hook only reads the state).
    """

    def __init__(self, config: RobotConfig | None = None) -> None:
        self.on_tick: Callable[[], object] | None = None  # before Robot.__init__, which calls reset()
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
    """Film one trial of the plan on the robot of attempt ``seed`` (its mass and friction perturbation).

    ``assignment`` gives the plan's parameters, e.g. an attempt's ``best_params``; ``None`` runs the hand-tuned
    reference gait. The trial is the one learning would run: same plan, robot, target and time limit, and the
    same outcome (filming only reads the state).
    """
    config = config or GaitConfig()
    gait = problem(config)
    plan, constraints = gait.plan, gait.constraints
    if assignment is None:
        assignment = reference_assignment(config)
    mass, friction = attempt_perturbation(seed, config)
    biped = _FilmedRobot(RobotConfig(robot=robot_spec(config.robot), mass_scale=mass, friction_scale=friction))
    runner = PlanController(biped, plan, constraints, controller_config(config))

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
    start: Outcome
    outcomes: tuple[Outcome, ...]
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
            "path": path_json(self.start, self.outcomes),
        }


Controller = str | Sequence[str] | Callable[[Rover], str]


def _policy(controller: Controller, rover: Rover, options: PolicyOptions) -> tuple[str, Policy]:
    """(name, policy) for a controller name of the registry, a sequence of actions, or a callable."""
    if isinstance(controller, str):
        return controller, make_controller(controller, rover, options)
    if callable(controller):
        return getattr(controller, "__name__", "policy"), controller
    return "actions", ActionSequence(list(controller))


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
    envisage: EnvisageConfig | None = None,
) -> TerrainRun:
    """Drive ``controller`` on ``field`` until the run ends (or ``max_actions``); film it to ``out`` (``None``: only
    trace the poses, no GL needed).

    ``controller``: a name of ``planlearn.terrain.control.policies.CONTROLLERS`` — ``"tree"`` (needs ``model``),
    ``"instructor"`` (searches first, then drives its path; ``NoPathError`` when it finds none),
    ``"always-forward"``, ``"random"`` (seeded from ``seed`` and ``field_id``, as evaluation seeds it) —, a sequence
    of action names, or a callable ``policy(rover) -> action``. The rover runs each one-second action in one call;
    to show frames within it, the action is replayed from the snapshot taken before it on a second ``MjData`` of
    the same model, step by step, which reproduces the rover's physics bit for bit (``replay_exact`` checks it).
    ``"envisage"`` (its settings: ``envisage``) is filmed with its own map as an inset, growing as it drives.
    """
    rover = Rover(field, rover_config or RoverConfig())
    options = PolicyOptions(model, instructor or InstructorConfig(), features or FeatureConfig(), seed, field_id,
                            envisage or EnvisageConfig())  # fmt: skip
    name, policy = _policy(controller, rover, options)
    start = rover.reset()
    if out is None:
        run = drive_run(rover, policy, start, max_actions=max_actions)
        return TerrainRun(name, run.actions, run.poses, run.final, run.start, run.outcomes)
    film = _RunFilm(rover, name, out, video, camera, policy.map if isinstance(policy, EnvisagePolicy) else None)
    try:
        film.recorder.observe(rover.sim.data)
        run = drive_run(rover, policy, start, on_action=film.on_action, max_actions=max_actions)
        info = film.recorder.finish()
    finally:
        film.recorder.abort()
    return TerrainRun(name, run.actions, run.poses, run.final, run.start, run.outcomes, info, film.exact)


class _RunFilm:
    """The frames of a terrain run: each action replayed step by step on a shadow ``MjData`` from the snapshot
    taken before it (the rover applies a whole action in one call)."""

    def __init__(
        self,
        rover: Rover,
        name: str,
        out: str | Path,
        video: VideoConfig,
        camera: FollowCamera,
        terrain_map: TerrainMap | None = None,
    ) -> None:
        self.rover, self.name, self.map = rover, name, terrain_map
        self.actions: list[str] = []
        self.exact = True
        model = rover.sim.model
        (self._chassis,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, ["chassis"])
        self._shadow = mujoco.MjData(model)
        overlay = self._map_inset if terrain_map is not None else None
        self.recorder = VideoRecorder(out, model, camera, video, self._caption, overlay)

    def _map_inset(self, frame: np.ndarray, data: mujoco.MjData) -> np.ndarray:
        """The rover's own map so far (it is updated at each decision), about a third of the frame tall."""
        assert self.map is not None
        xy = (float(data.xpos[self._chassis, 0]), float(data.xpos[self._chassis, 1]))
        return paste_top_right(frame, map_image(self.map, xy, frame.shape[0] // 3))

    def _caption(self, data: mujoco.MjData) -> str:
        x = float(data.xpos[self._chassis, 0]) - self.rover.start_x_m
        last = self.actions[-1] if self.actions else "start"
        return f"{self.name}   t = {data.time:5.1f} s   advanced {x:+.2f} m\naction {len(self.actions)}: {last}"

    def on_action(self, before: RoverSnapshot, action: str, outcome: Outcome) -> None:
        sim, shadow = self.rover.sim, self._shadow
        self.actions.append(action)
        mujoco.mj_setState(sim.model, shadow, np.array(before.sim.state), STATE_SPEC)
        shadow.ctrl[:] = sim.data.ctrl  # the action's wheel speeds (the state held the previous ones)
        for _ in range(round((sim.time - before.sim.time) / sim.timestep)):
            mujoco.mj_step(sim.model, shadow)
            self.recorder.observe(shadow)
        self.exact = self.exact and bool(np.array_equal(shadow.qpos, sim.data.qpos))
