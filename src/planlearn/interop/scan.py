"""A simulated range scan of a step field: the rover's range imager from several poses around the field.

The rover is placed (not driven) at each pose and its SR-3000-like imager (``planlearn.terrain.world.sensors``, ray
casting by ``mj_multiRay`` on the field's MuJoCo scene) takes a frame; the returns are moved into the world
frame and pooled. This is the test bed of ``planlearn.interop.pointcloud``: scan a generated field, write the
points as PLY, reconstruct, compare.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.errors import PlanlearnError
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


@dataclass(frozen=True)
class ScanConfig:
    """A range scan of a field: the rover standing at a ring of poses around it, its imager at full resolution.

    Raises:
        ValueError: a setting out of its range (the message names it).
    """

    per_side: int = knob(3, low=1, high=20)
    """Rover poses along each of the field's four sides."""
    standoff_m: float = knob(0.45, above=0.0, high=2.0)
    """How far outside the field the rover stands (metres; the imager sees from 0.3 to 7.5 m, 45° down)."""
    noise_sd_m: float = knob(0.01, low=0.0, high=0.5)
    """The imager's range noise, its standard deviation (metres; the SR-3000's is about 1 cm)."""
    seed: int = knob(0, low=0, high=2**32 - 1)
    """Seeds the range noise."""

    def __post_init__(self) -> None:
        check_knobs(self)

    def imager(self) -> RangeImagerConfig:
        """The full-resolution imager with this scan's noise."""
        return replace(FULL_RESOLUTION, noise_sd_m=self.noise_sd_m)


def scan(field: StepField, config: ScanConfig = ScanConfig()) -> np.ndarray:
    """World-frame points ``(n, 3)`` of a range scan of ``field`` from the ring of poses ``config`` describes.

    Raises:
        PlanlearnError: the imager saw none of the field from any pose (the rover stands too far off).
    """
    poses = ring_poses(field, config.per_side, config.standoff_m)
    points = scan_field(field, poses, config.imager(), seed=config.seed)
    on_field = (points[:, 0] >= 0) & (points[:, 0] <= field.length_m) & (np.abs(points[:, 1]) <= field.width_m / 2)
    if not on_field.any():
        raise PlanlearnError(f"the scan saw none of the field from {len(poses)} poses {config.standoff_m:g} m off "
                             "it: stand nearer (standoff_m)")  # fmt: skip
    return points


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
