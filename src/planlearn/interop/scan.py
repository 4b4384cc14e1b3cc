"""A simulated range scan of a step field: the rover's range imager from several poses around the field.

The rover is placed (not driven) at each pose and its SR-3000-like imager (``planlearn.terrain.world.sensors``, ray
casting by ``mj_multiRay`` on the field's MuJoCo scene) takes a frame; the returns are moved into the world
frame and pooled. This is the test bed of ``planlearn.interop.pointcloud``: scan a generated field, write the
points as PLY, reconstruct, compare.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.sensors import RangeImagerConfig
from planlearn.terrain.world.stepfield import StepField

# The SR-3000 at its full 176 × 144 pixels (the rover's default is a quarter of that per axis): a scan for
# mapping is taken standing still, where the full frame costs nothing.
FULL_RESOLUTION = RangeImagerConfig(width_px=176, height_px=144)


@dataclass(frozen=True)
class ScanPose:
    """Where the rover stands for one frame (world frame; yaw 0 faces +x)."""

    x_m: float
    y_m: float
    yaw_rad: float


def ring_poses(field: StepField, per_side: int = 3, standoff_m: float = 0.45) -> list[ScanPose]:
    """Poses ``standoff_m`` outside each of the field's four edges, ``per_side`` along each, facing inward."""
    if per_side < 1:
        raise ValueError(f"per_side must be at least 1, got {per_side}")
    length, width = field.length_m, field.width_m
    along = [(k + 0.5) / per_side for k in range(per_side)]
    poses = []
    for t in along:
        x, y = t * length, -width / 2 + t * width
        poses += [
            ScanPose(-standoff_m, y, 0.0),  # before row 0, looking along the rows
            ScanPose(length + standoff_m, y, math.pi),  # past the last row, looking back
            ScanPose(x, -width / 2 - standoff_m, math.pi / 2),  # on the right (−y) side, looking left
            ScanPose(x, width / 2 + standoff_m, -math.pi / 2),  # on the left side, looking right
        ]
    return poses


def scan_field(
    field: StepField,
    poses: Sequence[ScanPose] | None = None,
    imager: RangeImagerConfig = FULL_RESOLUTION,
    seed: int = 0,
) -> np.ndarray:
    """World-frame points ``(n, 3)`` of the imager's returns from every pose (its noise seeded by ``seed``)."""
    rover = Rover(field, RoverConfig(imager=imager))
    rng = np.random.default_rng(seed)
    chassis = rover.sim.body_id("chassis")
    data = rover.sim.data
    clouds = []
    for pose in ring_poses(field) if poses is None else poses:
        rover.place(pose.x_m, pose.y_m, pose.yaw_rad)
        frame = rover.range_image(rng)
        rot = data.xmat[chassis].reshape(3, 3)
        clouds.append(frame.points_m @ rot.T + data.xpos[chassis])  # chassis frame → world
    return np.vstack(clouds) if clouds else np.empty((0, 3))
