"""Videos of what the robots did: MuJoCo's off-screen renderer, a camera that follows the robot, ``.mp4`` / ``.gif``.

* :class:`FrameRenderer` draws ``(height, width, 3)`` uint8 frames of a model with a free camera whose look-at point
  follows one body (by name), smoothed so that the biped's sway does not shake the picture.
* :class:`VideoWriter` streams frames to the ``ffmpeg`` binary that the ``imageio-ffmpeg`` wheel ships: H.264 for
  ``.mp4``, a per-frame palette for ``.gif``; the file appears only when complete (written beside, then renamed).
* :class:`VideoRecorder` joins the two at a fixed rate of *simulated* time: call ``observe(data)`` after every
  step or tick, and it writes every frame whose time has come, so a video lasts as long as the simulated run
  (played at ``fps``) whatever the step size.
* :func:`record_gait_trial` films one trial of the plan executor on the biped; :func:`record_terrain_run` films a
  controller driving the rover over a step field, frames within each one-second action.

GL back-end: MuJoCo chooses it when it is first imported, from ``MUJOCO_GL``. With no display the default (GLFW)
cannot make a context; importing this module first sets ``MUJOCO_GL=egl`` when nothing chose one
(:func:`prefer_headless_gl`), and a failure raises :class:`RenderUnavailableError` naming the variable and the
system package to install. ``python -m planlearn.viz.video --check`` says which back-ends work here.

Speed: under software GL (Mesa's llvmpipe) the shadow map dominates a frame: MuJoCo's default 4096² map costs
about four times the rest of the frame at 640×480, so :class:`VideoConfig` renders shadows with a 1024² map
(``shadow_size``); ``python -m planlearn.viz.video --bench`` measures frames per second.
"""

from __future__ import annotations

import os
import sys


def prefer_headless_gl(backend: str = "egl") -> str | None:
    """Choose a headless GL back-end when none is chosen, there is no display and MuJoCo is not imported yet.

    Returns the ``MUJOCO_GL`` in force (``None``: MuJoCo's default). Call it before anything imports ``mujoco``
    (the CLI's ``main`` is the place); later it can no longer change MuJoCo's choice, so it does nothing.
    """
    headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if "MUJOCO_GL" not in os.environ and headless and "mujoco" not in sys.modules and sys.platform == "linux":
        os.environ["MUJOCO_GL"] = backend
    return os.environ.get("MUJOCO_GL")


prefer_headless_gl()  # before the imports below bring in mujoco

import argparse  # noqa: E402
import math  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
import zlib  # noqa: E402
from collections.abc import Callable, Mapping, Sequence  # noqa: E402
from dataclasses import dataclass, replace  # noqa: E402
from pathlib import Path  # noqa: E402
from types import TracebackType  # noqa: E402
from typing import TYPE_CHECKING, Any  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from planlearn.errors import PlanlearnError, RenderUnavailableError  # noqa: E402 - also importable from here
from planlearn.gait.robot import Biped, BipedConfig  # noqa: E402
from planlearn.sim import require_names  # noqa: E402
from planlearn.viz.writer import VIDEO_SUFFIXES, VideoDependencyError, VideoWriter  # noqa: E402, F401

if TYPE_CHECKING:
    from planlearn.gait.experiment import GaitConfig
    from planlearn.gait.hillclimb import TrialOutcome
    from planlearn.terrain.features import FeatureConfig
    from planlearn.terrain.instructor import InstructorConfig
    from planlearn.terrain.rover import Outcome, Pose, Rover, RoverConfig
    from planlearn.terrain.stepfield import StepField
    from planlearn.terrain.tree import TreeModel

# The system libraries each headless back-end loads (Debian/Ubuntu package names; PyOpenGL comes with mujoco).
GL_PACKAGES: dict[str, str] = {
    "egl": "libegl1 libgl1-mesa-dri",
    "osmesa": "libosmesa6",
}


# ---- errors ------------------------------------------------------------------------------------------------
def gl_help(exc: BaseException | str) -> str:
    """What failed and exactly what to do about it, for the GL back-end in force."""
    backend = (os.environ.get("MUJOCO_GL") or "").lower()
    shown = backend or "unset, so GLFW, which needs a display"
    egl = f"MUJOCO_GL=egl (needs libEGL and a Mesa driver: apt-get install {GL_PACKAGES['egl']})"
    osmesa = f"MUJOCO_GL=osmesa (needs libOSMesa: apt-get install {GL_PACKAGES['osmesa']})"
    if backend == "egl":
        advice = f"EGL could not start: apt-get install {GL_PACKAGES['egl']}, or try {osmesa}."
    elif backend == "osmesa":
        advice = f"OSMesa could not start: apt-get install {GL_PACKAGES['osmesa']}, or try {egl}."
    else:
        advice = f"On a machine without a display, set {egl} or {osmesa}."
    return (
        f"cannot make an OpenGL context for off-screen rendering (MUJOCO_GL={shown}): {exc}. {advice} "
        "MuJoCo reads MUJOCO_GL when it is first imported, so set it in the environment before Python starts; "
        "`python -m planlearn.viz.video --check` tests each back-end."
    )


def probe_gl(backend: str, timeout_s: float = 60.0) -> str | None:
    """Whether MuJoCo can render off-screen with ``MUJOCO_GL=backend``: ``None`` if it can, else the error.

    Runs in a fresh interpreter, because MuJoCo fixes its back-end at import.
    """
    script = (
        "import mujoco\n"
        "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\".1\"/></worldbody></mujoco>')\n"
        "r = mujoco.Renderer(m, 16, 16)\n"
        "r.update_scene(mujoco.MjData(m))\n"
        "r.render()\n"
    )
    env = {**os.environ, "MUJOCO_GL": backend}
    env.pop("PYOPENGL_PLATFORM", None)  # mujoco sets the matching one itself
    try:
        proc = subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=timeout_s, check=False
        )
    except subprocess.TimeoutExpired:
        return f"timed out after {timeout_s:.0f} s"
    if proc.returncode == 0:
        return None
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else f"exit code {proc.returncode}"


def check_gl() -> str:
    """One line per headless back-end: whether it works here, and what to install when not."""
    out = []
    for backend in ("egl", "osmesa"):
        why = probe_gl(backend)
        if why is None:
            out.append(f"MUJOCO_GL={backend}: works")
        else:
            out.append(f"MUJOCO_GL={backend}: fails ({why}); apt-get install {GL_PACKAGES[backend]}")
    out.append(f"this process: MUJOCO_GL={os.environ.get('MUJOCO_GL') or '(unset: GLFW)'}")
    return "\n".join(out)


# ---- configuration -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FollowCamera:
    """A free camera looking at one body (by name) from a fixed direction, so the robot stays in the picture."""

    body: str
    distance_m: float = 1.0
    elevation_deg: float = -20.0
    azimuth_deg: float = 120.0  # MuJoCo's convention: the viewing direction, 90 looks along +y (x to the right)
    lookat_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)  # added to the body's position
    smoothing_s: float = 0.25  # time constant of the look-at point's lag (simulated s); 0 locks it to the body


# From behind and to the right: the biped walks (+x) away to the right with both legs in view.
BIPED_CAMERA = FollowCamera("torso", distance_m=0.9, elevation_deg=-12.0, azimuth_deg=65.0)
# Above and behind the rover's right shoulder, high enough to see the posts ahead of it.
ROVER_CAMERA = FollowCamera(
    "chassis", distance_m=3.0, elevation_deg=-32.0, azimuth_deg=25.0, lookat_offset_m=(0.4, 0.0, 0.0)
)


@dataclass(frozen=True)
class VideoConfig:
    """Frame size, frame rate in simulated time, and rendering quality."""

    width: int = 640
    height: int = 480
    fps: float | None = None  # frames per simulated second; None: 30 for .mp4, 20 for .gif (see frame_rate)
    shadows: bool = True
    shadow_size: int = 1024  # shadow-map texels per side; MuJoCo's default 4096 quarters the frame rate under llvmpipe
    reflections: bool = True
    caption: bool = True  # time, distance and the current action, top left
    hold_end_s: float = 1.0  # the last frame is held this long, so the end state can be seen
    crf: int = 23  # H.264 quality (lower is better and larger; 18 is visually lossless)

    def __post_init__(self) -> None:
        if self.width < 16 or self.height < 16 or self.width % 2 or self.height % 2:
            raise ValueError(f"frame size must be even and at least 16×16, got {self.width}×{self.height}")
        if self.fps is not None and not (0 < self.fps <= 240):
            raise ValueError(f"fps must be in (0, 240], got {self.fps}")
        if self.hold_end_s < 0:
            raise ValueError(f"hold_end_s must be ≥ 0, got {self.hold_end_s}")

    def frame_rate(self, path: str | Path) -> float:
        """The rate for this file: GIF frame delays are whole centiseconds, so its default is 20 (5 cs)."""
        if self.fps is not None:
            return float(self.fps)
        return 20.0 if Path(path).suffix.lower() == ".gif" else 30.0


@dataclass(frozen=True)
class VideoInfo:
    """What was written, and where the time went."""

    path: Path
    frames: int
    fps: float
    width: int
    height: int
    sim_s: float  # simulated time covered (first frame to last state)
    render_s: float  # wall time in MuJoCo's renderer (scene update, draw, pixel read-back)
    encode_s: float  # wall time handing frames to ffmpeg and waiting for it to finish
    rendered: int  # distinct frames rendered (a frame repeated across a long step is rendered once)

    @property
    def render_fps(self) -> float:
        return self.rendered / self.render_s if self.render_s > 0 else math.inf

    @property
    def duration_s(self) -> float:
        return self.frames / self.fps


# ---- rendering ---------------------------------------------------------------------------------------------
class FrameRenderer:
    """Frames of one model, the camera following ``camera.body``. Rendering never changes the physics."""

    def __init__(self, model: mujoco.MjModel, camera: FollowCamera, config: VideoConfig = VideoConfig()) -> None:
        self.model, self.camera, self.config = model, camera, config
        (self._body,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, [camera.body])
        # Visual options only affect rendering, never the physics: size the off-screen buffer (read when the GL
        # context is made) and the shadow map.
        vis = model.vis
        vis.global_.offwidth = max(int(vis.global_.offwidth), config.width)
        vis.global_.offheight = max(int(vis.global_.offheight), config.height)
        vis.quality.shadowsize = config.shadow_size
        try:
            self._renderer = mujoco.Renderer(model, config.height, config.width)
        except Exception as exc:  # the GL back-ends fail with assorted types (FatalError, ImportError, OSError)
            raise RenderUnavailableError(gl_help(exc)) from exc
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = config.shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = config.reflections
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._cam.distance = camera.distance_m
        self._cam.elevation = camera.elevation_deg
        self._cam.azimuth = camera.azimuth_deg
        self._offset = np.array(camera.lookat_offset_m, dtype=np.float64)
        self._lookat: np.ndarray | None = None
        self._time = 0.0

    def render(self, data: mujoco.MjData) -> np.ndarray:
        target = data.xpos[self._body] + self._offset
        t = float(data.time)
        if self._lookat is None or t < self._time or self.camera.smoothing_s <= 0:
            self._lookat = target.copy()
        else:
            # first-order lag in simulated time: the same video whatever the frame rate
            a = 1.0 - math.exp(-(t - self._time) / self.camera.smoothing_s)
            self._lookat += a * (target - self._lookat)
        self._time = t
        self._cam.lookat[:] = self._lookat
        self._renderer.update_scene(data, camera=self._cam)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _caption(frame: np.ndarray, text: str) -> np.ndarray:
    """``text`` in a light box at the top left (Pillow, which matplotlib already needs)."""
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img, "RGBA")
    try:
        font: Any = ImageFont.load_default(size=max(12, frame.shape[0] // 30))
    except TypeError:  # Pillow < 10.1 has one bitmap size only
        font = ImageFont.load_default()
    x0, y0, x1, y1 = draw.multiline_textbbox((8, 6), text, font=font)
    draw.rectangle((x0 - 4, y0 - 3, x1 + 4, y1 + 3), fill=(255, 255, 255, 170))
    draw.multiline_text((8, 6), text, fill=(0, 0, 0, 255), font=font)
    return np.asarray(img)


class VideoRecorder:
    """Frames of one simulation at a fixed rate of simulated time, into one file.

    ``observe(data)`` after every step or tick writes each frame whose time ``t0 + k/fps`` has come: the current
    state is rendered once and repeated if one step spans several frame times, so the video's clock is the
    simulation's. The first ``observe`` fixes ``t0`` and writes frame 0. ``finish()`` holds the last frame for
    ``hold_end_s`` and closes the file; leaving a ``with`` block without ``finish()`` discards it.
    """

    def __init__(
        self,
        out: str | Path,
        model: mujoco.MjModel,
        camera: FollowCamera,
        config: VideoConfig = VideoConfig(),
        caption: Callable[[mujoco.MjData], str] | None = None,
    ) -> None:
        if Path(out).suffix.lower() not in VIDEO_SUFFIXES:  # before the GL context, which takes a while
            raise ValueError(f"{out}: a video must end in {' or '.join(VIDEO_SUFFIXES)}")
        self.config = config
        self.fps = config.frame_rate(out)
        self.caption = caption if config.caption else None
        self._renderer = FrameRenderer(model, camera, config)
        try:
            self._writer = VideoWriter(out, config.width, config.height, self.fps, config.crf)
        except BaseException:
            self._renderer.close()
            raise
        self._t0: float | None = None
        self._t_last = 0.0
        self._next = 0  # index of the next frame to write
        self._last: np.ndarray | None = None
        self.render_s = self.encode_s = 0.0
        self.rendered = 0
        self.info: VideoInfo | None = None

    def _frame(self, data: mujoco.MjData) -> np.ndarray:
        t0 = time.perf_counter()
        frame = self._renderer.render(data)
        self.render_s += time.perf_counter() - t0
        self.rendered += 1
        if self.caption is not None:
            frame = _caption(frame, self.caption(data))
        return frame

    def _write(self, frame: np.ndarray, copies: int = 1) -> None:
        t0 = time.perf_counter()
        for _ in range(copies):
            self._writer.write(frame)
        self.encode_s += time.perf_counter() - t0

    def observe(self, data: mujoco.MjData) -> int:
        """Write the frames due by ``data.time``; returns how many."""
        t = float(data.time)
        if self._t0 is None:
            self._t0 = t
        self._t_last = t
        # the small tolerance keeps a frame on its tick when k/fps is a hair past the tick in floating point
        due = math.floor((t - self._t0) * self.fps + 1e-6) + 1 - self._next
        if due <= 0:
            return 0
        self._last = self._frame(data)
        self._write(self._last, due)
        self._next += due
        return due

    def finish(self) -> VideoInfo:
        if self.info is not None:
            return self.info
        try:
            if self._last is not None:
                self._write(self._last, round(self.config.hold_end_s * self.fps))
            t0 = time.perf_counter()
            frames = self._writer.frames
            path = self._writer.close()
            self.encode_s += time.perf_counter() - t0
        finally:
            self._renderer.close()
        c = self.config
        sim_s = self._t_last - (self._t0 or 0.0)
        self.info = VideoInfo(
            path, frames, self.fps, c.width, c.height, sim_s, self.render_s, self.encode_s, self.rendered
        )
        return self.info

    def abort(self) -> None:
        if self.info is None:
            self._writer.abort()
            self._renderer.close()

    def __enter__(self) -> VideoRecorder:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self.info is None:
            self.abort()


# ---- gait trials -------------------------------------------------------------------------------------------
class _FilmedBiped(Biped):
    """A biped that calls ``on_tick()`` after every reset and control tick: how a recorder sees a plan trial.

    ``PlanExecutor`` has no per-tick hook; the executor only calls ``reset()`` and ``tick()``, so overriding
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

    _, _, constraints = problem(config or GaitConfig())
    space = constraints.space
    return space.to_assignment(reference_point(space.free))


def record_gait_trial(
    out: str | Path,
    assignment: Mapping[str, float] | None = None,
    *,
    seed: int = 0,
    config: GaitConfig | None = None,
    video: VideoConfig = VideoConfig(),
    camera: FollowCamera = BIPED_CAMERA,
) -> GaitVideo:
    """Film one trial of the plan on the biped of attempt ``seed`` (its mass and friction perturbation).

    ``assignment`` gives the plan's parameters, e.g. an attempt's ``best_params``; ``None`` runs the hand-tuned
    reference gait. The trial is the one learning would run: same plan, robot, target and time limit, and the
    same outcome (filming only reads the state).
    """
    from planlearn.gait.executor import PlanExecutor
    from planlearn.gait.experiment import GaitConfig, attempt_perturbation, problem

    config = config or GaitConfig()
    _, plan, constraints = problem(config)
    if assignment is None:
        assignment = reference_assignment(config)
    mass, friction = attempt_perturbation(seed, config)
    biped = _FilmedBiped(BipedConfig(mass_scale=mass, friction_scale=friction))
    runner = PlanExecutor(biped, plan, constraints, target_m=config.target_m, time_limit_s=config.time_limit_s)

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
    video: VideoConfig = VideoConfig(),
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


# ---- benchmark ---------------------------------------------------------------------------------------------
def _render_rate(
    model: mujoco.MjModel, data: mujoco.MjData, camera: FollowCamera, config: VideoConfig, frames: int
) -> float:
    """Frames/s of render + read-back alone, the state advancing a little between frames."""
    with FrameRenderer(model, camera, config) as r:
        r.render(data)  # the first frame compiles shaders and uploads meshes
        t0 = time.perf_counter()
        for _ in range(frames):
            mujoco.mj_step(model, data, 2)
            r.render(data)
        return frames / (time.perf_counter() - t0)


def bench_video(frames: int = 60, trial_s: float = 4.0, actions: int = 4) -> str:
    """Markdown section: frames/s at 640×480 — MuJoCo's renderer alone per scene (against MuJoCo's default 4096²
    shadow map and with shadows off), and whole filmed runs, physics, captions and H.264 encoding included."""
    import tempfile

    from planlearn.gait.experiment import GaitConfig, problem
    from planlearn.terrain.rover import Rover
    from planlearn.terrain.stepfield import generate

    config = VideoConfig()
    biped = Biped()
    field = generate("random", 0)
    rover = Rover(field)
    scenes = {
        "biped (scene.xml)": (biped.model, biped.data, BIPED_CAMERA),
        "rover on a random step field": (rover.sim.model, rover.sim.data, ROVER_CAMERA),
    }
    variants = {
        "default: shadows (1024² map), reflections": config,
        "MuJoCo's default 4096² shadow map": replace(config, shadow_size=4096),
        "no shadows": replace(config, shadows=False),
    }
    rows = []
    for scene, (model, data, camera) in scenes.items():
        for variant, cfg in variants.items():
            rows.append(f"| {scene} | {variant} | {_render_rate(model, data, camera, cfg, frames):.1f} |")
    gait = GaitConfig(time_limit_s=trial_s)
    problem(gait)  # the plan and its bounds are cached per process: time the filming, not the planner
    video = replace(config, hold_end_s=0.0)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        info = record_gait_trial(Path(tmp) / "trial.mp4", config=gait, video=video).video
        runs.append((f"gait trial, reference gait, {trial_s:g} s simulated", info, time.perf_counter() - t0))
        t0 = time.perf_counter()
        run = record_terrain_run(field, "always-forward", Path(tmp) / "run.mp4", max_actions=actions, video=video)
        assert run.video is not None
        runs.append((f"terrain run, always-forward, {actions} actions", run.video, time.perf_counter() - t0))
    whole = "\n".join(
        f"| {what} | {i.frames} | {wall:.1f} | **{i.frames / wall:.1f}** | {i.render_fps:.1f} |"
        for what, i, wall in runs
    )
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    return (
        "## Video rendering (640×480)\n\n"
        "Command: `.venv/bin/python -m planlearn.viz.video --bench` "
        "(headless: `MUJOCO_GL=egl`, which the module sets when nothing chose a back-end)\n\n"
        f"GL: {os.environ.get('MUJOCO_GL') or 'default'} back-end, {_gl_renderer_name()} (software rendering on "
        f"the CPU); load average during the run {load} on {os.cpu_count()} cores (a shared machine: the figures "
        "move with the load).\n\n"
        f"MuJoCo's renderer alone (scene update, draw, pixel read-back), {frames} frames after a warm-up frame:\n\n"
        "| scene | rendering | frames/s |\n|---|---|---|\n" + "\n".join(rows) + "\n\n"
        "Whole filmed runs (`record_gait_trial`, `record_terrain_run`): 30 frames per simulated second, captions "
        "on, H.264 by ffmpeg in its own process; wall time from the robot's construction to the closed file:\n\n"
        "| run | frames | wall (s) | frames/s end to end | frames/s rendering alone |\n|---|---|---|---|---|\n"
        + whole
        + "\n\nTarget: ≥ 10 frames/s at 640×480. Under software GL the shadow map is most of a frame's cost, so "
        "`VideoConfig` renders shadows with a 1024² map instead of MuJoCo's default 4096² (`shadow_size`); "
        "`--no-shadows` is faster still.\n"
    )


def _gl_renderer_name() -> str:
    """The OpenGL renderer string (e.g. llvmpipe: software rendering on the CPU), or "unknown"."""
    try:
        from OpenGL import GL

        model = mujoco.MjModel.from_xml_string("<mujoco/>")
        with mujoco.Renderer(model, 16, 16):  # makes a context current
            name = GL.glGetString(GL.GL_RENDERER)
        return name.decode() if isinstance(name, bytes) else str(name)
    except Exception:
        return "unknown renderer"


# ---- command line ------------------------------------------------------------------------------------------
def add_video_config_options(p: argparse.ArgumentParser) -> None:
    """``--video-size WxH``, ``--video-fps``, ``--no-shadows``, ``--no-caption``."""
    p.add_argument("--video-size", default="640x480", metavar="WxH", help="frame size (default 640x480)")
    p.add_argument("--video-fps", type=float, default=None, help="frames per simulated second (30 mp4, 20 gif)")
    p.add_argument("--no-shadows", action="store_true", help="faster frames without shadows")
    p.add_argument("--no-caption", action="store_true", help="no time/action caption on the frames")


def video_config(args: argparse.Namespace) -> VideoConfig:
    try:
        w, h = (int(v) for v in str(args.video_size).lower().split("x"))
    except ValueError:
        raise SystemExit(f"--video-size must look like 640x480, got {args.video_size!r}") from None
    return VideoConfig(width=w, height=h, fps=args.video_fps, shadows=not args.no_shadows, caption=not args.no_caption)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Video back-end check and frame-rate benchmark.")
    p.add_argument("--check", action="store_true", help="test each headless GL back-end in a fresh process")
    p.add_argument("--bench", action="store_true", help="print the frames/s section for docs/BENCHMARKS.md")
    p.add_argument("--frames", type=int, default=60)
    args = p.parse_args(argv)
    if args.check or not args.bench:
        print(check_gl())
    if args.bench:
        print(bench_video(args.frames))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
