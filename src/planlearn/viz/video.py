"""Videos of what the robots did: frames at a fixed rate of *simulated* time, captioned, to ``.mp4`` / ``.gif``.

* :class:`VideoRecorder` joins the renderer of :mod:`planlearn.sim.render` (which also chooses the GL back-end,
  at the first frame) and :class:`~planlearn.viz.writer.VideoWriter`: call ``observe(data)`` after every step or
  tick, and it writes every frame whose time has come, so a video lasts as long as the simulated run (played at
  ``fps``) whatever the step size.
* :data:`BIPED_CAMERA` and :data:`ROVER_CAMERA` follow each robot; :class:`VideoConfig` sets size, rate, quality.
* Filming a gait trial or a terrain run on top of these is :mod:`planlearn.viz.filming`.

Speed: under software GL (Mesa's llvmpipe) the shadow map dominates a frame: MuJoCo's default 4096² map costs
about four times the rest of the frame at 640×480, so :class:`VideoConfig` renders shadows with a 1024² map
(``shadow_size``); ``python -m planlearn.bench --only video`` measures frames per second.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

import mujoco
import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.sim.render import FollowCamera, FrameConfig, Renderer
from planlearn.viz.writer import VIDEO_SUFFIXES, VideoWriter

# From behind and to the right: the biped walks (+x) away to the right with both legs in view.
BIPED_CAMERA = FollowCamera("torso", distance_m=0.9, elevation_deg=-12.0, azimuth_deg=65.0, smoothing_s=0.25)
# Above and behind the rover's right shoulder, high enough to see the posts ahead of it.
ROVER_CAMERA = FollowCamera(
    "chassis", distance_m=3.0, elevation_deg=-32.0, azimuth_deg=25.0, lookat_offset_m=(0.4, 0.0, 0.0), smoothing_s=0.25
)


@dataclass(frozen=True)
class VideoConfig:
    """Frame size, frame rate in simulated time, and rendering quality."""

    width: int = knob(640, low=16, high=8192)  # H.264's largest frames (level 6.2) are 8192 wide
    """The frame's width (pixels, even)."""
    height: int = knob(480, low=16, high=8192)
    """The frame's height (pixels, even)."""
    fps: float | None = knob(None, low=1.0, high=240.0)  # ffmpeg and players take whole-ish rates; < 1 is a typo
    """Frames per simulated second (None: 30 for .mp4, 20 for .gif)."""
    shadows: bool = True
    """Render shadows (off: faster frames)."""
    shadow_size: int = knob(1024, low=1, high=16384)  # GL's usual largest texture side
    """The shadow map's texels per side (more: sharper shadows, slower frames)."""
    reflections: bool = True
    """Render the floor's reflections."""
    caption: bool = True
    """Caption the frames, top left: the time, the distance and the current action."""
    hold_end_s: float = knob(1.0, low=0.0, high=60.0)  # a minute of a still frame is plenty to see it
    """The last frame is held this long, so the end state can be seen (seconds of video)."""
    crf: int = knob(23, low=0, high=51)
    """The H.264 quality of an .mp4 (its constant rate factor: lower is better and larger; 18 looks lossless)."""

    def __post_init__(self) -> None:
        check_knobs(self)
        FrameConfig(self.width, self.height)  # validates the size

    @property
    def frame(self) -> FrameConfig:
        """What the renderer needs of this: size, shadows, reflections."""
        return FrameConfig(self.width, self.height, self.shadows, self.shadow_size, self.reflections)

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
        overlay: Callable[[np.ndarray, mujoco.MjData], np.ndarray] | None = None,
    ) -> None:
        if Path(out).suffix.lower() not in VIDEO_SUFFIXES:  # before the GL context, which takes a while
            raise ValueError(f"{out}: a video must end in {' or '.join(VIDEO_SUFFIXES)}")
        self.config = config
        self.fps = config.frame_rate(out)
        self.caption = caption if config.caption else None
        self.overlay = overlay  # drawn on every rendered frame after the caption (e.g. the rover's own map)
        self._renderer = Renderer(model, camera, config.frame)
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
        if self.overlay is not None:
            frame = self.overlay(frame, data)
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
