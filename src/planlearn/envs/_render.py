"""Off-screen ``rgb_array`` frames for the environments: MuJoCo's renderer with a camera that tracks one body.

The GL back-end is chosen by MuJoCo when it is first imported, from ``MUJOCO_GL``; with no display, the default
(GLFW) cannot make a context, so headless machines need ``MUJOCO_GL=egl`` (or ``osmesa``) in the environment
before anything imports ``mujoco``. The renderer is made on the first frame, never at construction, so that an
environment without GL still trains; only ``render()`` then fails, with :class:`RenderUnavailableError`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np

from planlearn.errors import RenderUnavailableError
from planlearn.sim import require_names

__all__ = ["CameraConfig", "RenderUnavailableError", "TrackingRenderer"]  # the error's old home: still importable


@dataclass(frozen=True)
class CameraConfig:
    """Frame size and where the tracking camera sits relative to the tracked body."""

    width: int = 640
    height: int = 480
    distance_m: float = 1.0
    elevation_deg: float = -20.0
    azimuth_deg: float = 120.0


class TrackingRenderer:
    """Renders ``rgb_array`` frames (height, width, 3) uint8 of a model, following ``body``."""

    def __init__(self, body: str, camera: CameraConfig) -> None:
        self.body = body
        self.camera = camera
        self._renderer: mujoco.Renderer | None = None
        self._model: mujoco.MjModel | None = None

    def render(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        if self._renderer is None or self._model is not model:  # the rover compiles a new model per field
            self.close()
            self._renderer = self._make(model)
            self._model = model
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        (cam.trackbodyid,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, [self.body])
        cam.distance = self.camera.distance_m
        cam.elevation = self.camera.elevation_deg
        cam.azimuth = self.camera.azimuth_deg
        self._renderer.update_scene(data, camera=cam)
        return self._renderer.render()

    def _make(self, model: mujoco.MjModel) -> mujoco.Renderer:
        c = self.camera
        # The off-screen buffer is sized from the model's visual options when the context is made; raising them
        # only affects rendering, never the physics.
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), c.width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), c.height)
        try:
            return mujoco.Renderer(model, c.height, c.width)
        except Exception as exc:  # the GL back-ends fail with assorted types (FatalError, AttributeError, OSError)
            backend = os.environ.get("MUJOCO_GL") or "glfw (default)"
            raise RenderUnavailableError(
                f"cannot make an OpenGL context for off-screen rendering with MUJOCO_GL={backend}: {exc}. "
                "On a machine without a display, set MUJOCO_GL=egl (needs libEGL) or MUJOCO_GL=osmesa (needs "
                "libOSMesa) in the environment before Python imports mujoco."
            ) from exc

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        self._renderer, self._model = None, None
