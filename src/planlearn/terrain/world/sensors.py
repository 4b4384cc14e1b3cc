"""The rover's sensors as the paper has them: a 3D range imager on a mast and an attitude sensor (§2).

The range imager is simulated by ray casting (``mujoco.mj_multiRay``, no GL), modelled on a SwissRanger SR-3000
time-of-flight camera (176 × 144 pixels, 47.5° × 39.6° field of view, 7.5 m unambiguous range; see docs/terrain.md).
Rays that first meet the rover's own body are dropped — the real camera sees its robot's nose and the software
masks it — so the rover never appears among the terrain points, and the terrain it hides is not seen either.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import mujoco
import numpy as np

from planlearn.sim import Sim
from planlearn.terrain.world.scene import TERRAIN_GROUP

ROBOT_GROUP = 1  # geom group of the rover's geoms (models/rover.xml)


@dataclass(frozen=True)
class RangeImagerConfig:
    """Resolution, field of view and range; the default is the SR-3000 at a quarter of its resolution per axis.

    Raises:
        ValueError: a noise that is not a finite number ≥ 0.
    """

    width_px: int = 44
    """Pixels across the image."""
    height_px: int = 36
    """Pixels down the image."""
    hfov_deg: float = 47.5
    """The horizontal field of view (degrees)."""
    vfov_deg: float = 39.6
    """The vertical field of view (degrees)."""
    min_range_m: float = 0.3
    """Returns nearer than this are dropped (metres)."""
    max_range_m: float = 7.5
    """Returns farther than this are dropped (metres; the SR-3000's unambiguous range)."""
    noise_sd_m: float = 0.0
    """Gaussian range noise, its standard deviation (metres; the SR-3000's is about 1 cm at 1 m); 0: exact."""
    noise_sd_per_m: float = 0.0
    """Range-dependent noise: the standard deviation is ``noise_sd_m + noise_sd_per_m · range`` (metres per metre of
    range; 0: off). A time-of-flight camera's phase noise grows as its return weakens with range (Lange & Seitz 2001,
    IEEE J. Quantum Electron. 37(3): the sd is inversely proportional to the demodulation amplitude, which falls with
    distance); linear in range is the shot-noise-limited case. 0.01 (with ``noise_sd_m`` 0) is the SR-3000's ~1 cm at
    1 m, 1.5 cm at 1.5 m."""
    site: str = "range_imager"
    """The MJCF site of the imager: the optical axis is the site's +x, image rows run down, columns to the right."""
    tilt_up_deg: float = 0.0
    """Re-aims the imager on its mount: the optical axis pitched this much up from the site's axis (degrees; the
    site points 45° down in models/rover.xml). A site carries no mass, so the physics and recorded paths are
    unchanged."""

    def __post_init__(self) -> None:
        for name in ("noise_sd_m", "noise_sd_per_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value < 0:
                raise ValueError(f"RangeImagerConfig.{name} must be a finite number ≥ 0, got {value!r}")


@dataclass(frozen=True, eq=False)
class RangeImage:
    """One frame: radial range per pixel (NaN: no return) and the returns as points in the robot frame. Read-only."""

    range_m: np.ndarray
    """Radial range per pixel (metres), shape (height_px, width_px); NaN where there was no return."""
    points_m: np.ndarray
    """The returns as points (metres), shape (n, 3), in the robot frame (x forward, y left, z up), in row-major order
    of the valid pixels."""
    valid: np.ndarray
    """Which pixels have a return, shape (height_px, width_px), bool."""
    origin_m: np.ndarray | None = None
    """The imager's own position in the same robot frame, where every ray began (metres); None for frames made
    elsewhere."""

    def __post_init__(self) -> None:
        for array in (self.range_m, self.points_m, self.valid, *(() if self.origin_m is None else (self.origin_m,))):
            array.setflags(write=False)


def pixel_directions(config: RangeImagerConfig) -> np.ndarray:
    """Unit ray directions in the sensor frame, (height·width, 3), for a pinhole camera (uniform in tan angle)."""
    u = (np.arange(config.width_px) + 0.5) / config.width_px * 2 - 1  # -1 … 1, left to right
    v = (np.arange(config.height_px) + 0.5) / config.height_px * 2 - 1  # -1 … 1, top to bottom
    tu = math.tan(math.radians(config.hfov_deg) / 2) * u
    tv = math.tan(math.radians(config.vfov_deg) / 2) * v
    tv_grid, tu_grid = np.meshgrid(tv, tu, indexing="ij")
    dirs = np.stack([np.ones_like(tu_grid), -tu_grid, -tv_grid], axis=-1).reshape(-1, 3)
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    if config.tilt_up_deg:
        dirs = dirs @ tilt_rotation(config.tilt_up_deg).T
    return dirs


def tilt_rotation(tilt_up_deg: float) -> np.ndarray:
    """The rotation that re-aims an imager's rays ``tilt_up_deg`` up (``RangeImagerConfig.tilt_up_deg``).

    Args:
        tilt_up_deg: the tilt (degrees, positive up).

    Returns:
        3 × 3, about the sensor's y (left) axis by minus the tilt, which lifts +x towards +z."""
    a = math.radians(tilt_up_deg)
    return np.array([[math.cos(a), 0.0, -math.sin(a)], [0.0, 1.0, 0.0], [math.sin(a), 0.0, math.cos(a)]])


def imager_mount(sim: Sim, site: str, frame_body: str = "chassis") -> tuple[np.ndarray, np.ndarray]:
    """Where an imager's site is on the rover in the current state, computed as :class:`RangeImager` places a
    frame's origin.

    Args:
        sim: the rover's simulation (``mj_forward`` run).
        site: the imager's MJCF site.
        frame_body: the body whose frame the mount is in.

    Returns:
        The site's position and its axes (3 × 3, columns x, y, z) in ``frame_body``'s frame."""
    data = sim.data
    site_id, body = sim.site_id(site), sim.body_id(frame_body)
    body_rot = data.xmat[body].reshape(3, 3)
    return (data.site_xpos[site_id] - data.xpos[body]) @ body_rot, body_rot.T @ data.site_xmat[site_id].reshape(3, 3)


class RangeImager:
    """Casts one ray per pixel from the mast's sensor site; points come back in the frame of ``frame_body``."""

    def __init__(self, sim: Sim, config: RangeImagerConfig = RangeImagerConfig(), frame_body: str = "chassis") -> None:
        self.sim = sim
        self.config = config
        model = sim.model
        self._site = sim.site_id(config.site)
        self._frame_body = sim.body_id(frame_body)
        self._dirs_sensor = pixel_directions(config)
        n = len(self._dirs_sensor)
        robot_root = model.body_rootid[self._frame_body]
        self._is_robot = model.body_rootid[model.geom_bodyid] == robot_root  # per geom: part of the rover?
        self._groups = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        self._groups[[TERRAIN_GROUP, ROBOT_GROUP]] = 1  # the rover is cast against so that it occludes
        self._vec = np.empty((n, 3))
        self._dist = np.empty(n)
        self._geomid = np.empty(n, dtype=np.int32)

    def capture(self, rng: np.random.Generator | None = None) -> RangeImage:
        """A frame of the current state (``mj_forward`` must have run, as after ``Rover.apply``)."""
        cfg, data = self.config, self.sim.data
        origin = data.site_xpos[self._site].copy()
        np.matmul(self._dirs_sensor, data.site_xmat[self._site].reshape(3, 3).T, out=self._vec)
        mujoco.mj_multiRay(
            self.sim.model, data, origin, self._vec.reshape(-1), self._groups, 1, -1,
            self._geomid, self._dist, None, len(self._dist), cfg.max_range_m,
        )  # fmt: skip
        dist = self._dist.copy()
        if cfg.noise_sd_per_m > 0:  # the sd grows with the true range (misses, dist -1, get the constant part)
            sd = cfg.noise_sd_m + cfg.noise_sd_per_m * np.maximum(dist, 0.0)
            dist += sd * (rng or np.random.default_rng()).standard_normal(size=dist.shape)
        elif cfg.noise_sd_m > 0:  # the original draw, unchanged, so that recorded noisy frames reproduce
            dist += (rng or np.random.default_rng()).normal(0.0, cfg.noise_sd_m, size=dist.shape)
        hit = self._geomid >= 0
        valid = hit & ~self._is_robot[np.where(hit, self._geomid, 0)]
        valid &= (dist >= cfg.min_range_m) & (dist <= cfg.max_range_m)
        world = origin + dist[valid, None] * self._vec[valid]
        body_pos = data.xpos[self._frame_body]
        body_rot = data.xmat[self._frame_body].reshape(3, 3)
        points = (world - body_pos) @ body_rot  # row vectors: R^T (p - x)
        shape = (cfg.height_px, cfg.width_px)
        origin_robot = (origin - body_pos) @ body_rot
        return RangeImage(np.where(valid, dist, np.nan).reshape(shape), points, valid.reshape(shape), origin_robot)


# ---- attitude ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Attitude:
    """REP 103 angles of the chassis: pitch > 0 is nose down, roll > 0 is left side up."""

    pitch_rad: float
    """Pitch (radians, positive nose down)."""
    roll_rad: float
    """Roll (radians, positive left side up)."""


def euler_zyx(quat: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll), ZYX Euler angles of a unit quaternion (w, x, y, z)."""
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=np.float64))
    r = mat.reshape(3, 3)
    pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    return math.atan2(r[1, 0], r[0, 0]), pitch, math.atan2(r[2, 1], r[2, 2])


def mul_quat(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The product ``a ⊗ b`` of two quaternions (w, x, y, z)."""
    out = np.empty(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


def axis_quat(axis: tuple[float, float, float], angle_rad: float) -> np.ndarray:
    """The quaternion (w, x, y, z) of a rotation by ``angle_rad`` about ``axis``."""
    out = np.empty(4)
    mujoco.mju_axisAngle2Quat(out, np.array(axis, dtype=np.float64), angle_rad)
    return out


class AttitudeSensor:
    """Pitch and roll from the IMU's orientation sensor (``framequat`` on the ``imu`` site)."""

    def __init__(self, sim: Sim, sensor: str = "imu_quat") -> None:
        self._quat = sim.sensor(sensor)

    def read(self) -> Attitude:
        _, pitch, roll = euler_zyx(self._quat)
        return Attitude(pitch, roll)
