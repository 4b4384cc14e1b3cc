"""The environments' ``rgb_array`` frames: a camera that follows one body, through :mod:`planlearn.sim.render`.

The renderer (and its GL context) is made at the first ``render()``, never at construction, so an environment
without GL still trains; it is made again when the model changes (the rover compiles a new scene per field).
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from planlearn.sim import Sim
from planlearn.sim.render import FollowCamera, FrameConfig, Renderer


@dataclass(frozen=True)
class CameraConfig:
    """Frame size and where the camera sits relative to the body it follows (``camera={...}`` in ``gym.make``)."""

    width: int = 640
    height: int = 480
    distance_m: float = 1.0
    elevation_deg: float = -20.0
    azimuth_deg: float = 120.0

    def __post_init__(self) -> None:
        FrameConfig(self.width, self.height)  # validates the size now, not at the first frame


class EnvCamera:
    """Frames of one body's surroundings for an environment's ``render()``."""

    def __init__(self, body: str, config: CameraConfig) -> None:
        self.body, self.config = body, config
        self._renderer: Renderer | None = None

    def render(self, render_mode: str | None, sim: Sim | None) -> np.ndarray | None:
        """The frame of ``sim``'s state (``None`` with a warning when the env has no render mode)."""
        if render_mode is None:
            gym.logger.warn("render() called without a render_mode; make the env with render_mode='rgb_array'")
            return None
        if sim is None:
            raise RuntimeError("call reset() before render()")
        model = sim.model
        if self._renderer is None or self._renderer.model is not model:
            self.close()
            c = self.config
            camera = FollowCamera(self.body, c.distance_m, c.elevation_deg, c.azimuth_deg)
            self._renderer = Renderer(model, camera, FrameConfig(c.width, c.height))
        return self._renderer.render(sim.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
