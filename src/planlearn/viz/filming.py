"""Filming a gait robot: one plan-controller trial (:func:`record_gait_trial`), on the configuration's robot (the biped
by default), built on :mod:`planlearn.viz.video`. A terrain run is filmed by :mod:`planlearn.viz.terrain_film`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import mujoco

from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.learning.attempt import attempt_perturbation, controller_config
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.controller import PlanController
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.robots.registry import robot_spec
from planlearn.gait.robots.robot import Robot, RobotConfig
from planlearn.sim.render import FollowCamera
from planlearn.viz.video import BIPED_CAMERA, VideoConfig, VideoInfo, VideoRecorder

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


def reference_assignment(config: GaitConfig | None = None, gait_problem: GaitProblem | None = None) -> dict[str, float]:
    """The hand-tuned reference gait as a full assignment of the plan's parameters (``gait_problem``: the
    configuration's solved problem; None: solved here)."""
    space = (gait_problem or problem(config or GaitConfig())).constraints.space
    return space.to_assignment(reference_point(space.free))


def record_gait_trial(
    out: str | Path,
    assignment: Mapping[str, float] | None = None,
    *,
    seed: int = 0,
    config: GaitConfig | None = None,
    video: VideoConfig = DEFAULT_VIDEO,
    camera: FollowCamera = BIPED_CAMERA,
    gait_problem: GaitProblem | None = None,
) -> GaitVideo:
    """Film one trial of the plan on the robot of attempt ``seed`` (its mass and friction perturbation).

    The trial is the one learning would run: same plan, robot, target and time limit, and the same outcome
    (filming only reads the state).

    Args:
        out: the video file (``.mp4`` or ``.gif``).
        assignment: the plan's parameters, e.g. an attempt's ``best_params``; None: the hand-tuned reference gait.
        seed: the attempt whose robot is filmed.
        config: the configuration; None: the default.
        video: the video's size, rate and captions.
        camera: the camera that follows the robot.
        gait_problem: the configuration's solved problem; None: solved here.

    Returns:
        The trial's outcome and the video written.
    """
    config = config or GaitConfig()
    gait = gait_problem or problem(config)
    plan, constraints = gait.plan, gait.constraints
    if assignment is None:
        assignment = reference_assignment(config, gait)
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
