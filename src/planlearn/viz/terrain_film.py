"""Filming a controller driving the rover over a step field, through the evaluation's own drive loop.

:func:`record_terrain_run` drives any controller (a built-in or your own) with
:func:`~planlearn.terrain.control.evaluate.run_controller` — the loop evaluation uses, so a filmed run is the
evaluated run — and films frames within each one-second action: the rover applies a whole action in one call, so
each action is replayed step by step from the snapshot taken before it on a second ``MjData`` of the same model,
which reproduces the rover's physics bit for bit (``replay_exact`` checks it). The envisaging rover is filmed with
its own map as an inset, growing as it drives.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from planlearn.sim import require_names
from planlearn.sim.render import FollowCamera
from planlearn.sim.simulation import STATE_SPEC
from planlearn.terrain.control.controllers import Controller, EnvisageController
from planlearn.terrain.control.evaluate import DriveResult, run_controller
from planlearn.terrain.control.evaluation import Run
from planlearn.terrain.control.policies import DrivenRun
from planlearn.terrain.world.rover import Outcome, Pose, Rover, RoverConfig, RoverSnapshot
from planlearn.terrain.world.stepfield import StepField
from planlearn.viz.map_inset import map_panel, paste_top_right
from planlearn.viz.video import ROVER_CAMERA, VideoConfig, VideoInfo, VideoRecorder

DEFAULT_VIDEO = VideoConfig()  # frozen: one shared default


@dataclass(frozen=True)
class TerrainRun:
    """A controller's filmed (or traced) run on one field.

    Attributes:
        controller: the controller's name.
        run: the run as an evaluation records it (outcome, actions, path, the controller's figures).
        driven: every outcome of the run, the start's first.
        video: the film (None when only traced).
        replay_exact: the filmed replay of each action ended in the rover's own state, bit for bit.
    """

    controller: str
    run: Run
    driven: DrivenRun
    video: VideoInfo | None = None
    replay_exact: bool = True

    @property
    def outcome(self) -> Outcome:
        return self.driven.final

    @property
    def actions(self) -> tuple[str, ...]:
        return self.driven.actions

    @property
    def poses(self) -> tuple[Pose, ...]:
        return self.driven.poses

    def path_xy(self) -> np.ndarray:
        """(n, 2) x, y of the poses, m."""
        return np.array([(p.x_m, p.y_m) for p in self.poses]).reshape(-1, 2)


def record_terrain_run(
    controller: Controller,
    field: StepField,
    out: str | Path | None,
    *,
    field_id: str = "",
    rover_config: RoverConfig | None = None,
    max_actions: int | None = None,
    video: VideoConfig = DEFAULT_VIDEO,
    camera: FollowCamera = ROVER_CAMERA,
) -> TerrainRun:
    """Drive ``controller`` on ``field`` until the run ends (or ``max_actions``) and film it.

    Args:
        controller: any controller (a built-in of ``planlearn.terrain.control.controllers`` or your own).
        field: the step field.
        out: the video file (``.mp4`` or ``.gif``); None only traces the run (no GL needed).
        field_id: the field's name (per-field random streams are seeded from it, as evaluation seeds them).
        rover_config: the rover's configuration.
        max_actions: stop after this many actions.
        video: frame size, rate and captions.
        camera: the following camera.

    Returns:
        The run, its poses and the film's figures.

    Raises:
        NoPathError: the controller could not start (the instructor found no path).
        RenderUnavailableError: no off-screen OpenGL here (only with ``out``).
    """
    rover = Rover(field, rover_config or RoverConfig())
    if out is None:
        return _finished(controller, run_controller(controller, rover, field_id, max_actions=max_actions))
    film = _RunFilm(rover, controller, out, video, camera)
    try:
        result = run_controller(controller, rover, field_id, on_action=film.on_action, max_actions=max_actions,
                                on_start=lambda: film.recorder.observe(rover.sim.data))  # fmt: skip
        info = film.recorder.finish() if result.driven is not None else None
    finally:
        film.recorder.abort()
    return _finished(controller, result, info, film.exact)


def _finished(controller: Controller, result: DriveResult, video: VideoInfo | None = None,
              exact: bool = True) -> TerrainRun:  # fmt: skip
    if result.no_path is not None or result.driven is None:
        raise result.no_path or RuntimeError("the run did not start")
    return TerrainRun(controller.name, result.run, result.driven, video, exact)


class _RunFilm:
    """The frames of a terrain run: each action replayed step by step on a shadow ``MjData`` from the snapshot
    taken before it (the rover applies a whole action in one call)."""

    def __init__(
        self, rover: Rover, controller: Controller, out: str | Path, video: VideoConfig, camera: FollowCamera
    ) -> None:
        self.rover, self.controller = rover, controller
        self.actions: list[str] = []
        self.exact = True
        model = rover.sim.model
        (self._chassis,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, ["chassis"])
        self._shadow = mujoco.MjData(model)
        overlay = self._map_inset if isinstance(controller, EnvisageController) else None
        self.recorder = VideoRecorder(out, model, camera, video, self._caption, overlay)

    def _map_inset(self, frame: np.ndarray, data: mujoco.MjData) -> np.ndarray:
        """The rover's own map so far (it is updated at each decision), about a third of the frame tall, its legend
        under it (unless the legend would be wider than two fifths of the frame)."""
        assert isinstance(self.controller, EnvisageController) and self.controller.policy is not None
        xy = (float(data.xpos[self._chassis, 0]), float(data.xpos[self._chassis, 1]))
        panel = map_panel(self.controller.policy.map, xy, frame.shape[0] // 3, max_width_px=frame.shape[1] * 2 // 5)
        return paste_top_right(frame, panel)

    def _caption(self, data: mujoco.MjData) -> str:
        x = float(data.xpos[self._chassis, 0]) - self.rover.start_x_m
        last = self.actions[-1] if self.actions else "start"
        head = f"{self.controller.name}   t = {data.time:5.1f} s   advanced {x:+.2f} m"
        return f"{head}\naction {len(self.actions)}: {last}"

    def on_action(self, before: RoverSnapshot, action: str, outcome: Outcome) -> None:
        sim, shadow = self.rover.sim, self._shadow
        self.actions.append(action)
        mujoco.mj_setState(sim.model, shadow, np.array(before.sim.state), STATE_SPEC)
        shadow.ctrl[:] = sim.data.ctrl  # the action's wheel speeds (the state held the previous ones)
        for _ in range(round((sim.time - before.sim.time) / sim.timestep)):
            mujoco.mj_step(sim.model, shadow)
            self.recorder.observe(shadow)
        self.exact = self.exact and bool(np.array_equal(shadow.qpos, sim.data.qpos))
