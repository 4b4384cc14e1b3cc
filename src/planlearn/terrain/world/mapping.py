"""The rover's own terrain map: range-image returns placed in the world with the tracked pose, fused into a post grid.

What the rover knows in advance is the field's **footprint** (:class:`Footprint`): where the field lies (row 0's
leading edge at x = 0, the centre line at y = 0, the floor at z = 0 — the conventions of
:mod:`planlearn.terrain.world.stepfield`), how many rows and columns of posts it has and their width. That is what a
NIST course's operator knows (the pallets are laid on a surveyed floor, 4 × 4 in lumber on a known grid); it never
knows a post's height. Everything about heights comes from the imager's returns.

How a frame is fused (:meth:`TerrainMap.integrate`):

1. **Binning.** A world point falls into the post whose square contains it (one map cell per post). Points
   outside the field's footprint (the floor around it) are dropped.
2. **Edge margin.** A point within ``edge_margin_m`` of its square's edge is ignored. A post's vertical faces lie
   exactly on the squares' edges, and the imager sees them at every height from the lower top to the higher one;
   range noise (mostly along the ray, so mostly horizontal on a face) pushes those returns a centimetre or two
   into the neighbour's square, where they would raise a low neighbour or lower a tall post. Inside the margin
   the only surface is the post's own top.
3. **Estimate.** Each cell keeps every return; its height is the ``"median"`` (default: unbiased under symmetric
   range noise, ignores a minority of outliers either side) or the ``"max"`` of those within ``outlier_m`` of the
   median. A cell with ``min_returns`` returns is known; its height is snapped to ``unit_m`` if given, never below
   the floor; an unknown cell's is NaN, and :meth:`TerrainMap.to_field` fills it by a documented assumption.

4. **Ceilings.** Given the imager's position, every ray also caps the cells it flew over on its way to its return
   (:mod:`~planlearn.terrain.world.carving`): :meth:`TerrainMap.to_field` never fills an unknown cell above it. A
   ridge's far side, which the imager cannot see, is bounded by the rays that grazed the crest towards the floor.

:class:`TerrainMap` is a **mutable accumulator** (``copy()`` branches it); its properties return fresh read-only
arrays. :func:`sense_into_map` takes a frame from a :class:`Rover` and places it with the *tracked* pose
(:func:`tracked_chassis_pose`). :mod:`~planlearn.terrain.world.map_accuracy` is the only place a map meets the true
field. Measured choices: ``planlearn.bench.terrain_mapping`` and docs/terrain.md, "Mapping".
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.formats import JsonObject
from planlearn.terrain.world.carving import ray_ceilings
from planlearn.terrain.world.posts import post_cells
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.sensors import RangeImage
from planlearn.terrain.world.stepfield import DEFAULT_LIMITS, FieldLimits, StepField

ESTIMATORS = ("median", "max")
# What to_field puts in a cell the map has not seen: the floor (0), the tallest height the map has seen, or the
# tallest of its known 8-neighbours (the floor when none is known).
UNKNOWN_FILLS = ("floor", "highest", "neighbours")
_HEIGHT_DECIMALS = 9  # as stepfield stores heights: 3 × 0.05 is 0.15


def _finite(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _whole(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


# ---- what the rover knows in advance ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Footprint:
    """Where the field is and its post grid, without heights: rows along travel from x = 0, columns across
    centred on y = 0, posts ``post_width_m`` square (the :mod:`~planlearn.terrain.world.stepfield` frame)."""

    rows: int
    cols: int
    post_width_m: float
    limits: FieldLimits = field(default=DEFAULT_LIMITS, repr=False)

    def __post_init__(self) -> None:
        if not (_whole(self.rows) and _whole(self.cols) and self.rows >= 1 and self.cols >= 1):
            raise ValueError(f"a footprint needs at least one row and column (whole numbers), got {self.rows} × "
                             f"{self.cols}")  # fmt: skip
        self.limits.check_shape(self.rows, self.cols, "the footprint")
        self.limits.check_post_width(self.post_width_m, "the footprint's post width")

    @classmethod
    def of(cls, field: StepField) -> Footprint:
        """The footprint of a field: its shape, post width and limits only (never its heights)."""
        return cls(field.rows, field.cols, field.post_width_m, field.limits)

    @property
    def shape(self) -> tuple[int, int]:
        return self.rows, self.cols

    @property
    def width_m(self) -> float:
        return self.cols * self.post_width_m


@dataclass(frozen=True)
class MapConfig:
    """How range returns are fused into the map's cells (one cell per post)."""

    estimator: str = knob("median", choices=ESTIMATORS)
    """A known cell's height from its returns: their median, or their highest after outliers are dropped (max)."""
    edge_margin_m: float = knob(0.02, low=0.0, high=1.0)
    """Returns this close to a post square's edge are ignored (metres; 0: all count)."""
    min_returns: int = knob(2, low=1, high=10_000)
    """Returns a cell needs to be known."""
    outlier_m: float = knob(0.03, above=0.0, high=10.0)
    """With the max estimator: returns farther than this from the cell's median are dropped first (metres)."""
    unit_m: float | None = knob(None, above=0.0, high=10.0)
    """The height unit known cells are snapped to (metres; None: not snapped)."""
    carve: bool = True
    """Cap unknown cells at the heights the imager's rays flew over them."""

    def __post_init__(self) -> None:
        check_knobs(self)

    def check(self, footprint: Footprint) -> None:
        """A ``ValueError`` unless the margin leaves some of every post square to count."""
        if 2 * self.edge_margin_m >= footprint.post_width_m:
            raise ValueError(
                f"MapConfig.edge_margin_m {self.edge_margin_m:g} m leaves nothing of a {footprint.post_width_m:g} m "
                "post square (it must be under half the post width)"
            )


# ---- the map -----------------------------------------------------------------------------------------------------
class TerrainMap:
    """A height grid fused from world-frame points, one cell per post of ``footprint``; a mutable accumulator."""

    def __init__(self, footprint: Footprint, config: MapConfig = MapConfig()) -> None:
        config.check(footprint)
        self.footprint = footprint
        self.config = config
        n = footprint.rows * footprint.cols
        self._z: list[np.ndarray | None] = [None] * n  # every counted return's height, per cell (row-major)
        self._estimate = np.full(n, np.nan)  # the estimator's value per cell with any return
        self._count = np.zeros(n, dtype=np.int64)
        self._ceiling = np.full(n, np.inf)  # the least height a ray flew over per cell (carving.py)
        self.frames = 0  # integrate() calls

    def copy(self) -> TerrainMap:
        """An independent map with the same returns (for branching a plan off the current knowledge)."""
        out = TerrainMap(self.footprint, self.config)
        out._z = list(self._z)  # the arrays are never written in place: sharing them is safe
        out._estimate = self._estimate.copy()
        out._count = self._count.copy()
        out._ceiling = self._ceiling.copy()
        out.frames = self.frames
        return out

    # ---- fusing ----------------------------------------------------------------------------------------------
    def integrate(self, points_world: np.ndarray, origin_world: np.ndarray | None = None) -> int:
        """Fuse one frame's world-frame points ``(n, 3)``; the number of returns that counted (on the field and
        clear of the edge margin). Non-finite points are dropped. With the imager's position ``origin_world``, the
        rays also lower the ceilings of the cells they flew over (:mod:`~planlearn.terrain.world.carving`)."""
        fp, cfg = self.footprint, self.config
        pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
        self.frames += 1
        if origin_world is not None and cfg.carve:
            cells, z = ray_ceilings(pts, origin_world, fp.shape, fp.post_width_m)
            np.minimum.at(self._ceiling, cells, z)
        w = fp.post_width_m
        pts = pts[np.isfinite(pts).all(axis=1)]
        half = 0.5 - cfg.edge_margin_m / w if cfg.edge_margin_m > 0 else None  # from the square's centre, in posts
        keep, cells = post_cells(pts[:, 0], pts[:, 1], fp.shape, w, half)
        if not keep.any():
            return 0
        z = pts[keep, 2]
        order = np.argsort(cells, kind="stable")
        cells, z = cells[order], z[order]
        touched, starts = np.unique(cells, return_index=True)
        ends = np.append(starts[1:], len(cells))
        for cell, a, b in zip(touched.tolist(), starts.tolist(), ends.tolist(), strict=True):
            old = self._z[cell]
            new = z[a:b] if old is None else np.concatenate([old, z[a:b]])
            self._z[cell] = new
            self._estimate[cell] = self._estimate_of(new)
        self._count[touched] += ends - starts
        return len(z)

    def _estimate_of(self, z: np.ndarray) -> float:
        median = float(np.median(z))
        if self.config.estimator == "median":
            return median
        inliers = z[np.abs(z - median) <= self.config.outlier_m]
        return float(inliers.max()) if inliers.size else median  # empty only if the middle two are far apart

    # ---- reading ---------------------------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.footprint.shape

    @property
    def returns(self) -> np.ndarray:
        """``(rows, cols)`` returns that counted per cell."""
        return _frozen(self._count.reshape(self.shape).copy())

    @property
    def known(self) -> np.ndarray:
        """``(rows, cols)`` bool: the cell has at least ``min_returns`` returns."""
        return _frozen((self._count >= self.config.min_returns).reshape(self.shape))

    @property
    def raw_heights_m(self) -> np.ndarray:
        """The estimator's value per known cell, not snapped or clipped (NaN where unknown)."""
        known = self._count >= self.config.min_returns
        return _frozen(np.where(known, self._estimate, np.nan).reshape(self.shape))

    @property
    def heights_m(self) -> np.ndarray:
        """The height estimate per known cell: never below the floor, snapped to ``unit_m`` if given; NaN where
        unknown."""
        raw = self.raw_heights_m
        known = np.isfinite(raw)
        return _frozen(np.where(known, _snap(np.where(known, raw, 0.0), self.config.unit_m), np.nan))

    @property
    def ceiling_m(self) -> np.ndarray:
        """``(rows, cols)``: the least height (plus the tolerance) a ray flew over each cell at; inf where none did."""
        return _frozen(self._ceiling.reshape(self.shape).copy())

    @property
    def known_share(self) -> float:
        """Share of the field's posts that are known."""
        return float((self._count >= self.config.min_returns).mean())

    def to_field(self, unknown: str = "floor") -> StepField:
        """The map as a step field; unknown cells take the ``unknown`` assumption (one of :data:`UNKNOWN_FILLS`):

        - ``"floor"``: height 0 (the optimist's field: what it has not seen is open);
        - ``"highest"``: the tallest known height in the map (the pessimist's: anything unseen may be the worst
          seen), 0 if nothing is known;
        - ``"neighbours"``: the tallest of its known 8-neighbours — a cell is mostly unseen because a taller
          neighbour shadows it, so this errs on the tall side — and 0 where no neighbour is known.

        Every fill is capped by the cell's ceiling (snapped down to the unit): a ray flew over it there. Heights above
        the footprint's ``FieldLimits.max_height_m`` are clipped to it.
        """
        if unknown not in UNKNOWN_FILLS:
            raise ValueError(f"unknown-cell assumption {unknown!r}; known: {', '.join(UNKNOWN_FILLS)}")
        heights = np.array(self.heights_m)
        known = np.isfinite(heights)
        if unknown == "highest":
            heights[~known] = float(heights[known].max()) if known.any() else 0.0
        elif unknown == "neighbours":
            padded = np.pad(np.where(known, heights, -np.inf), 1, constant_values=-np.inf)
            rows, cols = self.shape
            around = np.max(
                [padded[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
                 for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)],
                axis=0,
            )  # fmt: skip
            heights[~known] = np.where(np.isfinite(around), around, 0.0)[~known]
        else:
            heights[~known] = 0.0
        ceiling = self.ceiling_m
        if self.config.unit_m is not None:  # a post under a ray is at most the whole unit below the ray's height
            ceiling = np.floor(ceiling / self.config.unit_m + 1e-9) * self.config.unit_m
        heights[~known] = np.minimum(heights, np.maximum(ceiling, 0.0))[~known]
        fp = self.footprint
        heights = np.minimum(heights, fp.limits.max_height_m)
        return StepField(heights, fp.post_width_m, fp.limits)

    def figures(self) -> JsonObject:
        """JSON-able figures of the map (no heights): frames, known share, returns."""
        return {"frames": self.frames, "known_share": round(self.known_share, 4), "returns": int(self._count.sum())}


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def _snap(heights_m: np.ndarray, unit_m: float | None) -> np.ndarray:
    h = np.clip(heights_m, 0.0, None)
    if unit_m is not None:
        h = np.round(h / unit_m) * unit_m
    return np.round(h, _HEIGHT_DECIMALS)


# ---- sensing from the rover ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PoseNoise:
    """Gaussian errors of the tracked pose, drawn afresh for every frame: position (each of x, y, z), heading,
    and pitch and roll (the attitude sensor). All 0 by default: the simulator's tracker and IMU are exact."""

    position_m: float = 0.0
    yaw_rad: float = 0.0
    tilt_rad: float = 0.0

    def __post_init__(self) -> None:
        for name in ("position_m", "yaw_rad", "tilt_rad"):
            value = getattr(self, name)
            if not (_finite(value) and value >= 0):
                raise ValueError(f"PoseNoise.{name} must be a finite number ≥ 0, got {value!r}")

    @property
    def zero(self) -> bool:
        return self.position_m == 0 and self.yaw_rad == 0 and self.tilt_rad == 0


def _rotation_zyx(yaw: float, pitch: float, roll: float) -> np.ndarray:
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])  # fmt: skip


def tracked_chassis_pose(
    rover: Rover, rng: np.random.Generator | None = None, noise: PoseNoise | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The chassis frame's world position ``(3,)`` and rotation ``(3, 3)`` as the rover's own sensors give it.

    - **Heading** from the tracker (``Rover.pose().yaw_rad``: the laser tracker's target on the chassis top).
    - **Pitch and roll** from the attitude sensor (``Rover.attitude()``, the IMU's ``framequat``).
    - **Position** from the tracker target's 3-D position (the ``tracker_pos`` sensor ``Rover.pose()`` reads its
      x and y from; a laser tracker measures the target in 3-D, and ``Pose`` only exposes the ground-plane part),
      moved from the target to the chassis origin by the mount's offset in ``models/rover.xml`` rotated by the
      sensed attitude.

    These are exact in the simulator (docs/terrain.md, "Sensors"), so without ``noise`` the chassis pose is the
    simulator's own up to rounding. ``noise`` perturbs every part per call, drawn from ``rng``.
    """
    sim = rover.sim
    model = sim.model
    site = sim.site_id("tracker")
    chassis = sim.body_id("chassis")
    imu = sim.site_id("imu")  # the attitude is the imu site's: it must be the chassis frame's (rover.xml: unrotated)
    if int(model.site_bodyid[site]) != chassis or not np.allclose(model.site_quat[imu], (1.0, 0.0, 0.0, 0.0)):
        raise ValueError("the tracker must be on the chassis and the imu site unrotated to place frames")
    offset = np.array(model.site_pos[site], dtype=np.float64)
    attitude = rover.attitude()
    yaw, pitch, roll = rover.pose().yaw_rad, attitude.pitch_rad, attitude.roll_rad
    target = np.array(sim.sensor("tracker_pos"), dtype=np.float64)
    if noise is not None and not noise.zero:
        if rng is None:
            raise ValueError("pose noise needs a seeded rng (reproducible runs)")
        target = target + rng.normal(0.0, noise.position_m, 3)
        yaw += float(rng.normal(0.0, noise.yaw_rad))
        pitch += float(rng.normal(0.0, noise.tilt_rad))
        roll += float(rng.normal(0.0, noise.tilt_rad))
    rot = _rotation_zyx(yaw, pitch, roll)
    return target - rot @ offset, rot


def sense_into_map(
    tmap: TerrainMap, rover: Rover, rng: np.random.Generator | None = None, pose_noise: PoseNoise | None = None
) -> int:
    """Take one range frame in the rover's current state (``rover.range_image(rng)``: the imager's noise is its
    ``RoverConfig.imager`` configuration's, drawn from ``rng``), place its points in the world with the tracked
    pose (:func:`tracked_chassis_pose`, then ``pose_noise`` from the same ``rng``) and fuse them; the returns that
    counted. Reads nothing of the field's heights."""
    frame = rover.range_image(rng)
    position, rot = tracked_chassis_pose(rover, rng, pose_noise)
    return fuse_frame(tmap, frame, position, rot)


def fuse_frame(tmap: TerrainMap, frame: RangeImage, position: np.ndarray, rot: np.ndarray) -> int:
    """Place a robot-frame range image in the world with the chassis pose (``position``, ``rot``: e.g.
    :func:`tracked_chassis_pose`'s) and fuse it, its rays' origin too when the frame has one; the returns counted."""
    origin = None if frame.origin_m is None else rot @ frame.origin_m + position
    return tmap.integrate(frame.points_m @ rot.T + position, origin)
