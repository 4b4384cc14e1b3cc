"""The paper's terrain representation (Figure 2): features of regions around and ahead of the rover.

The terrain the range imager sees is divided into regions of differing size and shape (rectangles on the ground
plane of the robot's heading frame, some overlapping; the layout is drawn in ``docs/figures/regions.png``). For
each region, from the range points that fall in it:

* a plane of best fit (total least squares: the normal is the eigenvector of the points' covariance with the
  smallest eigenvalue) gives the **mean height** relative to the robot, the **tilt** (angle between the normal and
  vertical) and the **heading** of the normal projected onto the horizontal plane, relative to the forward axis
  (0: the plane falls away ahead, +π/2: it falls away to the left);
* the point that deviates most from that plane gives its **x, y, z**.

Plus the attitude sensor's pitch and roll, and (not in Figure 2; ``FeatureConfig.tracker``) three readings of the
laser tracker: lateral offset, heading and the previous action's advance. Frame: the points come in the chassis
frame; they are levelled with the measured pitch and roll into the *heading frame* (x forward and horizontal, z up
along gravity), so heights and tilts are relative to gravity while x and y stay tied to the robot. Heights are
measured from the rover's wheel plane at rest (``base_height_m`` below the chassis origin): flat ground under a
level rover reads 0.

Missing values are NaN: a region with fewer than ``min_points`` returns gets NaN for all six of its features, and
the normal's heading is NaN when the plane is within ``flat_tilt_rad`` of level (its direction is then noise); when
no point is farther than ``flat_deviation_m`` from the plane, the centroid stands in for the deviant point. The
learners handle NaN (``planlearn.terrain.learning.trees``). Everything is vectorised over points and regions at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planlearn.terrain.world.rover import Pose
from planlearn.terrain.world.sensors import Attitude, RangeImage


@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle in the heading frame: ``x`` forward of and ``y`` left of the chassis origin."""

    name: str
    """The region's name, the prefix of its features (``region_near_left.…``)."""
    x_m: tuple[float, float]
    """Its near and far edges, forward of the chassis origin (metres)."""
    y_m: tuple[float, float]
    """Its right and left edges, left of the chassis origin (metres)."""
    why: str = ""
    """What the region tells a controller, in words."""

    @property
    def area_m2(self) -> float:
        """The region's area on the ground (square metres)."""
        return (self.x_m[1] - self.x_m[0]) * (self.y_m[1] - self.y_m[0])


REGIONS: dict[str, Region] = {
    r.name: r
    for r in (
        Region("near_left", (0.30, 0.55), (0.10, 0.32), "left wheels' track, next action"),
        Region("near_centre", (0.30, 0.55), (-0.10, 0.10), "between the tracks, under the chassis next"),
        Region("near_right", (0.30, 0.55), (-0.32, -0.10), "right wheels' track, next action"),
        Region("mid_left", (0.55, 0.80), (0.10, 0.32), "left track, the action after"),
        Region("mid_centre", (0.55, 0.80), (-0.10, 0.10), "between the tracks, the action after"),
        Region("mid_right", (0.55, 0.80), (-0.32, -0.10), "right track, the action after"),
        Region("left_flank", (0.30, 1.00), (0.32, 0.60), "outside the left track: where a left turn goes"),
        Region("right_flank", (0.30, 1.00), (-0.60, -0.32), "outside the right track: where a right turn goes"),
        Region("far", (0.80, 1.30), (-0.60, 0.60), "the terrain two actions ahead and more"),
        Region("ahead", (0.30, 1.30), (-0.60, 0.60), "everything in view: hill, valley or flat"),
    )
}
"""The regions by name, the default layout. The imager sees the ground from about 0.31 m to 1.2 m ahead of the chassis
origin (the front tyres reach 0.26 m), ±0.36 m wide nearest and ±0.55 m farthest. The tyres run at y = ±0.16 … ±0.24 m,
so the near and middle bands are split into the two wheel tracks and the gap between them, where a pillar or hole
decides the next action; the flanks lie outside the tracks (what a turn would drive onto); the far band and the whole
view give the general layout — hill, valley, flat — that sets the longer-range strategy (§2)."""

# Per-region features: suffix → meaning (docs/terrain.md has the table).
REGION_FEATURES: dict[str, str] = {
    "mean_height_m": "mean height of the region's points above the robot's wheel plane (plane of best fit's centroid)",
    "normal_tilt_rad": "angle between the plane's normal and vertical",
    "normal_heading_rad": "angle of the normal projected on the ground, from forward (0: falls away ahead; NaN: level)",
    "deviant_x_m": "x of the point farthest from the plane",
    "deviant_y_m": "y of that point",
    "deviant_z_m": "height of that point above the wheel plane",
}
# A seventh per region (``FeatureConfig.deviation``, not in the paper's six): how far the region's highest point
# rises above the plane. What blocks the rover is a post sticking up (a hole under a 0.2 m wheel hardly matters),
# and the most-deviating point is often a hole or a step edge instead; nor can a tree compute a distance from the
# plane out of the coordinates. Measured (docs/terrain.md, on rubble fields): as a detector of a pillar in a region,
# this has a ROC AUC of 0.72–0.84, the signed deviation of the most-deviating point 0.56–0.72.
DEVIATION_FEATURE = "rise_m"
ATTITUDE_FEATURES: dict[str, str] = {
    "attitude.pitch_rad": "pitch of the chassis, nose down > 0",
    "attitude.roll_rad": "roll of the chassis, left side up > 0",
}
# Not in Figure 2: from the laser tracker the paper's robot also carries (§2). The course is defined in the field's
# frame, so a controller needs to know which way is ahead and how near a side it is; and the previous action's
# advance is the only cue to being blocked by something too close to see (the imager's view starts ahead of the
# tyres). docs/terrain.md measures the tree with and without them.
TRACKER_FEATURES: dict[str, str] = {
    "tracker.y_m": "lateral offset from the course's centre line, left > 0",
    "tracker.yaw_rad": "heading relative to the course direction, left > 0",
    "tracker.advance_m": "distance moved along the heading by the previous action (NaN before the first)",
}


@dataclass(frozen=True)
class FeatureConfig:
    """Which regions, how many points a region needs, and the frame conventions."""

    regions: tuple[Region, ...] = field(default_factory=lambda: tuple(REGIONS.values()))
    """The regions, in the order their features come (the default: ``REGIONS``)."""
    min_points: int = 12
    """Fewer returns than this in a region: its features are NaN."""
    inlier_band_m: float = 0.03
    """The plane is fitted to the points within this of the region's median height (metres; 0: to all its points,
    plain least squares). A post standing in a region otherwise drags the plain fit into a steep ramp between the
    floor and the post top (one 10 cm post in near_left tilted it 37° and made a floor point the "deviant" one), so
    the post no longer stands out. With the band, the plane is the region's dominant surface."""
    base_height_m: float = 0.14
    """The chassis origin above the wheel plane at rest (metres; models/rover.xml): heights are measured from it."""
    flat_tilt_rad: float = math.radians(0.5)
    """A plane this close to level has no heading (NaN) (radians)."""
    flat_deviation_m: float = 0.005
    """No point deviates from the plane by more than this (metres): none stands out, and the "deviant" is the
    centroid, so that the three features are not the arbitrary argmax of rounding noise on flat ground."""
    level: bool = True
    """Level the points with the measured pitch and roll (the heading frame); False: the chassis frame."""
    tracker: bool = True
    """Append the tracker's three features (``TRACKER_FEATURES``)."""
    deviation: bool = True
    """Add ``rise_m``, how far the highest point rises above the plane, to each region's six."""


def feature_names(config: FeatureConfig = FeatureConfig()) -> tuple[str, ...]:
    """The features' names, in the order ``FeatureExtractor.extract`` returns them.

    Args:
        config: which regions and features.

    Returns:
        Region by region (``region_near_left.mean_height_m`` …), pitch and roll, then the tracker's.
    """
    suffixes = [*REGION_FEATURES, *([DEVIATION_FEATURE] if config.deviation else [])]
    names = [f"region_{r.name}.{suffix}" for r in config.regions for suffix in suffixes]
    return (*names, *ATTITUDE_FEATURES, *(TRACKER_FEATURES if config.tracker else ()))


def tracker_features(pose: Pose, previous: Pose | None) -> list[float]:
    advance = math.nan
    if previous is not None:
        advance = (pose.x_m - previous.x_m) * math.cos(previous.yaw_rad) + (pose.y_m - previous.y_m) * math.sin(
            previous.yaw_rad
        )
    yaw = math.remainder(pose.yaw_rad, math.tau)
    return [pose.y_m, yaw, advance]


def _levelling(attitude: Attitude) -> np.ndarray:
    """Rotation chassis → heading frame: R_y(pitch) · R_x(roll) (the ZYX Euler angles without the yaw)."""
    cp, sp = math.cos(attitude.pitch_rad), math.sin(attitude.pitch_rad)
    cr, sr = math.cos(attitude.roll_rad), math.sin(attitude.roll_rad)
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return ry @ rx


class FeatureExtractor:
    """Turns a range image and the attitude into the feature vector; the region bounds are cached as arrays.

    Args:
        config: which regions, how many points a region needs, and the frame conventions.

    Attributes:
        config: the configuration.
        names: the features' names, in the order ``extract`` returns them.
    """

    def __init__(self, config: FeatureConfig = FeatureConfig()) -> None:
        self.config = config
        self.names = feature_names(config)
        bounds = np.array([(*r.x_m, *r.y_m) for r in config.regions], dtype=np.float64).reshape(-1, 4)
        self._x0, self._x1, self._y0, self._y1 = (bounds[:, i : i + 1] for i in range(4))  # (R, 1) each

    def points(self, image: RangeImage, attitude: Attitude) -> np.ndarray:
        """The image's points in the heading frame (levelled unless ``config.level`` is off).

        Args:
            image: a range image.
            attitude: the chassis' pitch and roll when it was taken.

        Returns:
            The points (metres), shape (n, 3), heights above the wheel plane.
        """
        pts = image.points_m @ _levelling(attitude).T if self.config.level else np.array(image.points_m)
        pts[:, 2] += self.config.base_height_m
        return pts

    def membership(self, points: np.ndarray) -> np.ndarray:
        """Which points fall in which region.

        Args:
            points: points in the heading frame (metres), shape (n, 3), as ``points`` gives them.

        Returns:
            A bool array of shape (regions, n).
        """
        x, y = points[:, 0], points[:, 1]
        return (x >= self._x0) & (x < self._x1) & (y >= self._y0) & (y < self._y1)

    def extract(
        self, image: RangeImage, attitude: Attitude, pose: Pose | None = None, previous: Pose | None = None
    ) -> np.ndarray:
        """The feature vector of one moment.

        Args:
            image: the range image now.
            attitude: the chassis' pitch and roll now.
            pose: the tracked pose now (needed with the tracker features on).
            previous: the tracked pose before the last action; None at the start.

        Returns:
            The features (float64, NaN where missing), in ``names`` order.

        Raises:
            ValueError: the tracker features are on and ``pose`` is None.
        """
        pts = self.points(image, attitude)
        n_regions = len(self.config.regions)
        out = np.full((n_regions, len(REGION_FEATURES) + self.config.deviation), np.nan)
        if len(pts):
            self._fit(pts, self.membership(pts), out)
        parts: list[np.ndarray | list[float]] = [out.reshape(-1), [attitude.pitch_rad, attitude.roll_rad]]
        if self.config.tracker:
            if pose is None:
                raise ValueError("tracker features need the tracked pose")
            parts.append(tracker_features(pose, previous))
        return np.concatenate(parts)

    def _fit(self, pts: np.ndarray, member: np.ndarray, out: np.ndarray) -> None:
        counts = member.sum(axis=1)
        ok = counts >= self.config.min_points
        if not ok.any():
            return
        member = member[ok]  # (R', N)
        n = counts[ok].astype(np.float64)
        mean_height = (member @ pts[:, 2]) / n
        fit = self._inliers(pts[:, 2], member) if self.config.inlier_band_m > 0 else member
        m = fit.astype(np.float64)
        k = m.sum(axis=1)[:, None]
        origin = pts.mean(axis=0)  # centre first: second moments of points ~1 m away would lose digits
        q = pts - origin
        centroid = (m @ q) / k  # (R', 3) of the points the plane is fitted to
        second = (m @ (q[:, :, None] * q[:, None, :]).reshape(-1, 9)).reshape(-1, 3, 3) / k[:, :, None]
        cov = second - centroid[:, :, None] * centroid[:, None, :]
        _, vecs = np.linalg.eigh(cov)  # eigenvalues ascending: column 0 is the normal of the best plane
        normal = vecs[:, :, 0]
        normal *= np.where(normal[:, 2] < 0, -1.0, 1.0)[:, None]  # point it up
        tilt = np.arccos(np.clip(normal[:, 2], -1.0, 1.0))
        heading = np.where(tilt > self.config.flat_tilt_rad, np.arctan2(normal[:, 1], normal[:, 0]), np.nan)
        # Distance of every point from every region's plane; points outside a region cannot be its deviant.
        signed = q @ normal.T - np.einsum("ij,ij->i", centroid, normal)[None, :]  # (N, R'), + above the plane
        dist = np.abs(signed)
        dist[~member.T] = -1.0
        worst = np.argmax(dist, axis=0)
        columns = np.arange(len(worst))
        deviant = pts[worst]  # (R', 3)
        rise = np.where(member.T, signed, -np.inf).max(axis=0)
        none_stands_out = dist[worst, columns] < self.config.flat_deviation_m
        deviant[none_stands_out] = centroid[none_stands_out] + origin
        cols = [mean_height, tilt, heading, deviant]
        out[ok] = np.column_stack([*cols, rise] if self.config.deviation else cols)

    def _inliers(self, z: np.ndarray, member: np.ndarray) -> np.ndarray:
        """Per region, the points within ``inlier_band_m`` of its median height (all of them where too few are)."""
        med = np.nanmedian(np.where(member, z[None, :], np.nan), axis=1)
        inliers = member & (np.abs(z[None, :] - med[:, None]) <= self.config.inlier_band_m)
        enough = inliers.sum(axis=1) >= max(3, self.config.min_points // 2)
        return np.where(enough[:, None], inliers, member)

    def region_of(self, name: str) -> Region:
        """A region of the configuration by name.

        Args:
            name: the region's name (``near_left``).

        Returns:
            The region.

        Raises:
            KeyError: no region has that name.
        """
        for r in self.config.regions:
            if r.name == name:
                return r
        raise KeyError(f"no region named {name!r}; regions: {', '.join(r.name for r in self.config.regions)}")


def extract(
    image: RangeImage,
    attitude: Attitude,
    pose: Pose | None = None,
    previous: Pose | None = None,
    config: FeatureConfig = FeatureConfig(),
) -> np.ndarray:
    """One-off convenience; keep a ``FeatureExtractor`` for repeated use."""
    return FeatureExtractor(config).extract(image, attitude, pose, previous)
