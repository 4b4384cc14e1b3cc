"""A real depth camera's (or lidar's) point cloud as the range frame a planlearn controller reads.

A robot's driver publishes ``sensor_msgs/PointCloud2`` in its own layout (float32 x, y, z, often with colour or
intensity), in the sensor's frame — for a depth camera the *optical* frame of REP 103 (z forward, x right, y down).
:func:`camera_cloud_to_frame` reads any such cloud (:func:`~planlearn.ros.messages.cloud_to_points`), places it on
the chassis with the sensor's :class:`CameraMount` (tf2 is not among the wheels, so the mount is given, as the rover
file gives the simulated imager's), and resamples it onto the pixels of a planlearn imager
(:class:`~planlearn.terrain.world.sensors.RangeImagerConfig`): each pixel keeps its nearest return within the
imager's range, so the tree's range-image features see the grid they were trained on and the envisaging rover's map
gets the returns (one per pixel). A cloud already stamped in the chassis frame (``base_link``) is taken as it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from planlearn.ros.messages import cloud_to_points
from planlearn.terrain.world.sensors import (
    RangeImage,
    RangeImagerConfig,
    axis_quat,
    imager_mount,
    mul_quat,
    tilt_rotation,
)

if TYPE_CHECKING:
    from sensor_msgs.msg import PointCloud2

    from planlearn.terrain.world.rover import Rover

_OPTICAL_TO_BODY = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # optical (z fwd) → body (x fwd)


@dataclass(frozen=True)
class CameraMount:
    """Where the sensor sits on the chassis (``base_link``): its body frame (x forward, y left, z up) placed by
    ``position_m`` and turned by roll, pitch and yaw (radians; pitch positive nose down, as the rover's attitude).

    Attributes:
        position_m: the sensor's origin in ``base_link`` (metres).
        roll_rad: its roll.
        pitch_rad: its pitch (the simulated imager looks 45° down: ``math.radians(45)``).
        yaw_rad: its yaw.
        optical: the cloud is in the sensor's optical frame (z forward, x right, y down), as depth cameras publish.
    """

    position_m: tuple[float, float, float] = (-0.10, 0.0, 0.55)
    roll_rad: float = 0.0
    pitch_rad: float = math.radians(45)
    yaw_rad: float = 0.0
    optical: bool = True

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in (*self.position_m, self.roll_rad, self.pitch_rad, self.yaw_rad)):
            raise ValueError("a camera mount's position and angles must be finite")
        if max(abs(v) for v in self.position_m) > 10.0:
            raise ValueError(f"a camera mount more than 10 m from the chassis origin: {self.position_m}")

    def rotation(self) -> np.ndarray:
        """The sensor's orientation.

        Returns:
            Its body axes in ``base_link`` (3 × 3: the columns are its x, y and z)."""
        q = mul_quat(mul_quat(axis_quat((0, 0, 1), self.yaw_rad), axis_quat((0, 1, 0), self.pitch_rad)),
                     axis_quat((1, 0, 0), self.roll_rad))  # fmt: skip
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, q)
        return rot.reshape(3, 3)


def mount_of(rover: Rover, imager: RangeImagerConfig) -> tuple[np.ndarray, np.ndarray]:
    """The simulated imager's mount on a rover's model: its site's position and axes in the chassis frame."""
    return imager_mount(rover.sim, imager.site)


def resample(points_base: np.ndarray, origin: np.ndarray, axes: np.ndarray, imager: RangeImagerConfig) -> RangeImage:
    """Points in the chassis frame onto an imager's pixels: each pixel's nearest return within its range.

    Args:
        points_base: ``(n, 3)`` returns in ``base_link``.
        origin: the sensor's position in ``base_link``.
        axes: the sensor's body axes in ``base_link`` (columns x, y, z).
        imager: the pixels, field of view and range limits to resample onto (its ``tilt_up_deg`` re-aims them).

    Returns:
        The range frame (range per pixel, NaN where no return fell; the kept returns; the origin).
    """
    h, w = imager.height_px, imager.width_px
    d = (np.asarray(points_base, dtype=np.float64) - origin) @ axes  # into the sensor's frame
    if imager.tilt_up_deg:  # the rays were lifted by this much: bring the points down the same way
        d = d @ tilt_rotation(imager.tilt_up_deg)
    rng = np.linalg.norm(d, axis=1)
    ahead = (d[:, 0] > 1e-9) & (rng >= imager.min_range_m) & (rng <= imager.max_range_m)
    d, rng, kept_base = d[ahead], rng[ahead], np.asarray(points_base, dtype=np.float64)[ahead]
    u = (-d[:, 1] / d[:, 0]) / math.tan(math.radians(imager.hfov_deg) / 2)  # -1 … 1 left to right
    v = (-d[:, 2] / d[:, 0]) / math.tan(math.radians(imager.vfov_deg) / 2)  # -1 … 1 top to bottom
    inside = (np.abs(u) < 1) & (np.abs(v) < 1)
    col = np.floor((u[inside] + 1) / 2 * w).astype(np.intp)
    row = np.floor((v[inside] + 1) / 2 * h).astype(np.intp)
    pixel, rng, kept_base = row * w + col, rng[inside], kept_base[inside]
    order = np.lexsort((rng, pixel))  # by pixel, nearest first
    first = np.ones(len(order), dtype=bool)
    first[1:] = pixel[order][1:] != pixel[order][:-1]
    chosen = order[first]
    range_m = np.full(h * w, np.nan)
    range_m[pixel[chosen]] = rng[chosen]
    valid = np.isfinite(range_m)
    points = np.empty((h * w, 3))
    points[pixel[chosen]] = kept_base[chosen]
    return RangeImage(range_m.reshape(h, w), points[valid], valid.reshape(h, w), np.array(origin, dtype=np.float64))


def camera_cloud_to_frame(msg: PointCloud2, mount: CameraMount, imager: RangeImagerConfig,
                          base_frame: str = "base_link") -> RangeImage:  # fmt: skip
    """A robot's cloud as a planlearn range frame (see the module's docstring).

    Args:
        msg: the cloud, any layout with float x, y and z.
        mount: where its sensor sits on the chassis (its ``position_m`` is the rays' origin).
        imager: the pixels to resample onto.
        base_frame: the chassis frame's name: a cloud in it is not moved by the mount.

    Returns:
        The range frame.

    Raises:
        ValueError: a cloud without float x, y and z fields, or shorter than its layout.
    """
    points = cloud_to_points(msg)
    origin = np.array(mount.position_m, dtype=np.float64)
    axes = mount.rotation()
    if msg.header.frame_id != base_frame:
        sensor = points @ _OPTICAL_TO_BODY.T if mount.optical else points
        points = sensor @ axes.T + origin
    return resample(points, origin, axes, imager)
