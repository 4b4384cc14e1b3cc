"""Videos of what the robots did: MuJoCo's off-screen renderer, a camera that follows the robot, ``.mp4`` / ``.gif``.

* :class:`FrameRenderer` draws ``(height, width, 3)`` uint8 frames of a model with a free camera whose look-at point
  follows one body (by name), smoothed so that the biped's sway does not shake the picture.
* :class:`VideoWriter` streams frames to the ``ffmpeg`` binary that the ``imageio-ffmpeg`` wheel ships: H.264 for
  ``.mp4``, a per-frame palette for ``.gif``; the file appears only when complete (written beside, then renamed).
* :class:`VideoRecorder` joins the two at a fixed rate of *simulated* time: call ``observe(data)`` after every
  step or tick, and it writes every frame whose time has come, so a video lasts as long as the simulated run
  (played at ``fps``) whatever the step size.
* Filming a gait trial or a terrain run on top of these is :mod:`planlearn.viz.filming`.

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
from collections.abc import Callable, Sequence  # noqa: E402
from dataclasses import dataclass, replace  # noqa: E402
from pathlib import Path  # noqa: E402
from types import TracebackType  # noqa: E402
from typing import TYPE_CHECKING, Any  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from planlearn.errors import RenderUnavailableError  # noqa: E402 - also importable from here
from planlearn.gait.robot import Biped  # noqa: E402
from planlearn.sim import require_names  # noqa: E402
from planlearn.viz.writer import VIDEO_SUFFIXES, VideoDependencyError, VideoWriter  # noqa: E402, F401

if TYPE_CHECKING:
    pass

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
    from planlearn.viz.filming import record_gait_trial, record_terrain_run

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
