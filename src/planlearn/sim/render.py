"""Off-screen frames of a model: the one choice of GL back-end, and the one renderer (videos and environments).

**The back-end** is chosen here, once per process, when the first frame is asked for — never at import, so it
does not matter what imported ``mujoco`` first. ``MUJOCO_GL``, when set, is obeyed (``egl``, ``osmesa``, ``glfw``;
``disable`` turns rendering off). When it is unset, a Linux machine without a display (no ``DISPLAY`` or
``WAYLAND_DISPLAY``) uses EGL, or OSMesa where only libOSMesa is installed; anywhere else MuJoCo's own default
(GLFW, CGL on macOS) is used.
A back-end that cannot make a context raises :class:`~planlearn.errors.RenderUnavailableError` naming the
variable and the system package to install; the failure is remembered, so later frames fail the same way
instead of touching a broken GL stack again (MuJoCo's context creation without a current GL context aborts the
interpreter). ``planlearn check-gl`` tests every headless back-end in fresh processes.

**The renderer** draws ``(height, width, 3)`` uint8 frames with MuJoCo's C rendering API (``mjv_updateScene``,
``mjr_render``, ``mjr_readPixels``) in a GL context of the chosen back-end, from a free camera whose look-at point
follows one body, optionally smoothed in simulated time so that a biped's sway does not shake the picture.
Rendering only reads the simulation: the physics is untouched (the model's visual buffer size and shadow map
are set, which MuJoCo never reads while stepping).
"""

from __future__ import annotations

import ctypes.util
import math
import os
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from types import TracebackType
from typing import Any

import mujoco
import numpy as np

from planlearn.errors import RenderUnavailableError
from planlearn.sim.model import require_names

HEADLESS_BACKENDS = ("egl", "osmesa")
# The system libraries each headless back-end loads (Debian/Ubuntu package names; PyOpenGL comes with mujoco).
GL_PACKAGES: dict[str, str] = {"egl": "libegl1 libgl1-mesa-dri", "osmesa": "libosmesa6"}
_OFF = ("disable", "disabled", "off", "false", "0")


# ---- the back-end ----------------------------------------------------------------------------------------------
def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def gl_help(exc: BaseException | str, backend: str | None = None) -> str:
    """What failed and exactly what to do about it."""
    shown = backend or (os.environ.get("MUJOCO_GL") or "").lower() or "unset"
    egl = f"MUJOCO_GL=egl (needs libEGL and a Mesa driver: apt-get install {GL_PACKAGES['egl']})"
    osmesa = f"MUJOCO_GL=osmesa (needs libOSMesa: apt-get install {GL_PACKAGES['osmesa']})"
    if shown == "egl":
        advice = f"EGL could not start: apt-get install {GL_PACKAGES['egl']}, or try {osmesa}."
    elif shown == "osmesa":
        advice = f"OSMesa could not start: apt-get install {GL_PACKAGES['osmesa']}, or try {egl}."
    else:
        advice = f"On a machine without a display, set {egl} or {osmesa}."
    return (
        f"cannot make an OpenGL context for off-screen rendering (GL back-end: {shown}): {exc}. {advice} "
        "`planlearn check-gl` tests each back-end."
    )


def _context_class(backend: str) -> Callable[[int, int], Any]:
    """MuJoCo's GL context class of a back-end ("default": the one MuJoCo picks without ``MUJOCO_GL``)."""
    if backend == "egl":
        from mujoco.egl import GLContext as EGLContext  # sets PYOPENGL_PLATFORM=egl unless it is set otherwise

        return EGLContext
    if backend == "osmesa":
        from mujoco.osmesa import GLContext as OSMesaContext

        return OSMesaContext
    if sys.platform == "linux" and not has_display():
        raise RuntimeError("GLFW needs a display, and there is none (DISPLAY and WAYLAND_DISPLAY are unset)")
    if backend == "glfw":
        from mujoco.glfw import GLContext as GLFWContext

        return GLFWContext
    from mujoco.rendering.classic import gl_context

    return gl_context.GLContext


_LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}


def _candidates() -> tuple[str, ...]:
    """The back-end to use: ``MUJOCO_GL``'s, else (headless Linux) the first headless one whose library is
    installed, else MuJoCo's default. One only: a GL stack that fails to load leaves PyOpenGL unusable for
    another in this process, so a fallback must be chosen before anything is loaded."""
    chosen = (os.environ.get("MUJOCO_GL") or "").lower().strip()
    if chosen in _OFF:
        return ()
    if chosen:
        return (chosen,)
    if sys.platform != "linux" or has_display():
        return ("default",)
    installed = [b for b in HEADLESS_BACKENDS if ctypes.util.find_library(_LIBRARIES[b])]
    return tuple((installed or list(HEADLESS_BACKENDS))[:1])


@dataclass(frozen=True)
class _Choice:
    backend: str
    make: Callable[[int, int], Any] | None  # None: no back-end works here
    why: str


_CHOICE: list[_Choice] = []  # at most one: made at the first frame, kept for the process


def gl_backend() -> str:
    """The back-end this process renders with (choosing it now if no frame was rendered yet); raises
    :class:`RenderUnavailableError` when none works."""
    if not _CHOICE:
        _CHOICE.append(_choose())
    choice = _CHOICE[0]
    if choice.make is None:
        raise RenderUnavailableError(choice.why)
    return choice.backend


def _choose() -> _Choice:
    if (os.environ.get("MUJOCO_GL") or "").lower().strip() in _OFF:
        return _Choice("disabled", None, gl_help("rendering is turned off (MUJOCO_GL=" + os.environ["MUJOCO_GL"] + ")"))
    failures: list[tuple[str, Exception]] = []
    for backend in _candidates():
        try:
            make = _context_class(backend)
            context = make(16, 16)  # a probe: a back-end that loads can still fail to make a context
            context.make_current()
            context.free()
        except Exception as exc:  # the GL stacks fail with assorted types (ImportError, OSError, EGLError, ...)
            failures.append((backend, exc))
            continue
        return _Choice(backend, make, "")
    if not failures:  # pragma: no cover - _candidates is never empty unless rendering is off
        return _Choice("none", None, gl_help("no GL back-end to try"))
    tried = "; ".join(f"{b}: {type(e).__name__}: {e}" for b, e in failures)
    return _Choice(failures[0][0], None, gl_help(tried, failures[0][0] if len(failures) == 1 else None))


def probe_gl(backend: str, timeout_s: float = 60.0) -> str | None:
    """Whether a frame renders with ``MUJOCO_GL=backend``: ``None`` if it does, else the error. Runs in a fresh
    interpreter, so that this process's own choice is not disturbed."""
    script = (
        "import mujoco\n"
        "from planlearn.sim.render import FollowCamera, FrameConfig, Renderer\n"
        'm = mujoco.MjModel.from_xml_string(\'<mujoco><worldbody><body name="b"><geom size=".1"/></body>'
        "</worldbody></mujoco>')\n"
        "with Renderer(m, FollowCamera('b'), FrameConfig(16, 16)) as r:\n"
        "    r.render(mujoco.MjData(m))\n"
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
    for backend in HEADLESS_BACKENDS:
        why = probe_gl(backend)
        verdict = "works" if why is None else f"fails ({why}); apt-get install {GL_PACKAGES[backend]}"
        out.append(f"MUJOCO_GL={backend}: {verdict}")
    chosen = os.environ.get("MUJOCO_GL") or f"(unset: {' then '.join(_candidates()) or 'none'})"
    out.append(f"this process: MUJOCO_GL={chosen}")
    return "\n".join(out)


def gl_renderer_name() -> str:
    """The OpenGL renderer string (e.g. llvmpipe: software rendering on the CPU), or "unknown renderer"."""
    try:
        model = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body name="b"/></worldbody></mujoco>')
        with Renderer(model, FollowCamera("b"), FrameConfig(16, 16)) as r:
            return r.gl_renderer()
    except Exception:
        return "unknown renderer"


# ---- the renderer ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FollowCamera:
    """A free camera looking at one body (by name) from a fixed direction, so the robot stays in the picture."""

    body: str
    distance_m: float = 1.0
    elevation_deg: float = -20.0
    azimuth_deg: float = 120.0  # MuJoCo's convention: the viewing direction, 90 looks along +y (x to the right)
    lookat_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)  # added to the body's position
    smoothing_s: float = 0.0  # time constant of the look-at point's lag (simulated s); 0 locks it to the body


@dataclass(frozen=True)
class FrameConfig:
    """Frame size and rendering quality."""

    width: int = 640
    height: int = 480
    shadows: bool = True
    shadow_size: int = 1024  # shadow-map texels per side; MuJoCo's default 4096 quarters the frame rate under llvmpipe
    reflections: bool = True

    def __post_init__(self) -> None:
        if self.width < 16 or self.height < 16 or self.width % 2 or self.height % 2:
            raise ValueError(f"frame size must be even and at least 16×16, got {self.width}×{self.height}")


class Renderer:
    """Frames of one model from a camera following ``camera.body``. Closing it frees the GL context."""

    def __init__(self, model: mujoco.MjModel, camera: FollowCamera, frame: FrameConfig = FrameConfig()) -> None:
        self.model, self.camera, self.frame = model, camera, frame
        (self._body,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, [camera.body])
        make = _context_maker()
        # The off-screen buffer is sized from the model's visual options when the MuJoCo context is made.
        vis = model.vis
        vis.global_.offwidth = max(int(vis.global_.offwidth), frame.width)
        vis.global_.offheight = max(int(vis.global_.offheight), frame.height)
        vis.quality.shadowsize = frame.shadow_size
        try:
            self._gl = make(frame.width, frame.height)
            self._gl.make_current()
        except Exception as exc:  # pragma: no cover - the probe at the first frame made one of these already
            raise RenderUnavailableError(gl_help(exc)) from exc
        self._scene = mujoco.MjvScene(model, maxgeom=10_000)
        self._option = mujoco.MjvOption()
        self._context: mujoco.MjrContext | None = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = frame.shadows
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = frame.reflections
        self._rect = mujoco.MjrRect(0, 0, frame.width, frame.height)
        self._pixels = np.empty((frame.height, frame.width, 3), dtype=np.uint8)
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._cam.distance = camera.distance_m
        self._cam.elevation = camera.elevation_deg
        self._cam.azimuth = camera.azimuth_deg
        self._offset = np.array(camera.lookat_offset_m, dtype=np.float64)
        self._lookat: np.ndarray | None = None
        self._time = 0.0

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """The frame of ``data``'s current state (a new array each call)."""
        if self._context is None:
            raise RuntimeError("the renderer is closed")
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
        self._gl.make_current()
        catbit = mujoco.mjtCatBit.mjCAT_ALL.value
        mujoco.mjv_updateScene(self.model, data, self._option, None, self._cam, catbit, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._context)
        return np.flipud(self._pixels).copy()  # OpenGL's rows run bottom-up

    def gl_renderer(self) -> str:
        """The OpenGL renderer string of this context."""
        from OpenGL import GL

        self._gl.make_current()
        name = GL.glGetString(GL.GL_RENDERER)
        return name.decode() if isinstance(name, bytes) else str(name)

    def close(self) -> None:
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
            self._gl.free()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def _context_maker() -> Callable[[int, int], Any]:
    gl_backend()  # chooses once, or raises the remembered failure
    make = _CHOICE[0].make
    assert make is not None
    return make
