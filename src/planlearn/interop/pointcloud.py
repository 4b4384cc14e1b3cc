"""A step field reconstructed from a point cloud: the post grid recovered from a 3D range scan.

The paper builds its simulated step fields from 3D range images of real ones; this is that step.

1. **Frame.** The cloud's points are moved into the field's frame (``PostGrid``): x along the rows from row 0's
   leading edge, y across with the centre line at 0, z up from the floor. The grid says where that frame is in
   the cloud's frame (origin and yaw) and how many posts of what width it holds.
2. **Binning.** Each point falls into the post whose square contains it. Only points in the central
   ``inner_fraction`` (60 %) of a post's square count: a post's vertical sides lie on the square's edges, and
   range noise pushes points of a taller neighbour's side a centimetre or two into this square, where they
   would lift its height (a scanner's "mixed pixels" at depth edges likewise).
3. **Height.** A post's height is a percentile of its remaining points' heights, the median by default: inside
   the central square the only surface is the post's top, so the median is unbiased under range noise and
   ignores outliers on either side up to half the points. ``percentile=90`` suits a scanner whose stray points
   fall mostly below the surface (at a bias of about 1.3 noise sd upwards). A post with fewer than
   ``min_points`` points is unseen. (Measured on simulated scans with 1 cm range noise, docs/interop.md: the
   median over the central 60 % put 99–100 % of seen posts within half a unit; the 90th percentile over the
   central 80 %, 94–99 %.)
4. **Filling.** An unseen post (mostly shadowed by a taller neighbour) takes, by the default rule ``"nearest"``,
   the height of the nearest seen post (distance between post centres; ties go to the first in row-major
   order, as ``scipy.ndimage.distance_transform_edt`` resolves them). The shadow-caster is usually that
   neighbour, so the guess errs on the tall side — the cautious side for a robot. ``"floor"`` puts unseen posts
   at height 0, ``"error"`` refuses to guess.
5. **Quantising** (optional): heights snapped to the nearest multiple of the field's height unit.

The grid carries the field's ``FieldLimits``: a post taller than they admit (or further below the floor than a post
can be tall) is a ``ReconstructionError`` saying which post, since it means a wrong frame or unit, not terrain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.interop._grid import HeightsOutOfLimits, check_unit, is_finite_number, is_whole_number, to_field
from planlearn.interop.ply import PointCloud
from planlearn.terrain.world.posts import post_cells
from planlearn.terrain.world.stepfield import DEFAULT_LIMITS, DEFAULT_POST_WIDTH_M, FieldLimits, StepField

FILL_RULES = ("nearest", "floor", "error")


@dataclass(frozen=True)
class PostGrid:
    """The post grid to recover, and where the field's frame sits in the cloud's frame."""

    rows: int
    cols: int
    post_width_m: float = DEFAULT_POST_WIDTH_M
    origin_m: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the field origin (row 0's edge, centre line, floor)
    yaw_rad: float = 0.0  # heading of the field's +x (direction of travel) in the cloud's frame
    limits: FieldLimits = DEFAULT_LIMITS  # what the recovered field may be (its size here, its heights later)

    def __post_init__(self) -> None:
        if not (is_whole_number(self.rows) and is_whole_number(self.cols) and self.rows >= 1 and self.cols >= 1):
            raise ValueError(
                f"the grid needs at least one row and column (whole numbers), got {self.rows} × {self.cols}"
            )
        self.limits.check_shape(self.rows, self.cols, "the grid")
        self.limits.check_post_width(self.post_width_m)
        if len(self.origin_m) != 3 or not all(map(is_finite_number, self.origin_m)):
            raise ValueError(
                f"the grid's origin must be three finite numbers (x, y, z in metres), got {self.origin_m!r}"
            )
        if not is_finite_number(self.yaw_rad):
            raise ValueError(f"the grid's yaw must be a finite number (radians), got {self.yaw_rad!r}")

    @classmethod
    def of(cls, field: StepField) -> PostGrid:
        """The grid of a field, in the field's own (world) frame."""
        return cls(field.rows, field.cols, field.post_width_m, limits=field.limits)

    def to_field_frame(self, points: np.ndarray) -> np.ndarray:
        """Cloud-frame points ``(n, 3)`` in the field's frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3) - np.asarray(self.origin_m)
        return np.column_stack([c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1], p[:, 2]])


@dataclass(frozen=True)
class ReconstructConfig:
    """How a post's points become its height, and what an unseen post gets."""

    percentile: float = knob(50.0, low=0.0, high=100.0)
    """A post's height: this percentile of its points' heights (50: the median)."""
    inner_fraction: float = knob(0.6, above=0.0, high=1.0)
    """Only points in this central part of a post's square count (the fraction of its width, centred)."""
    min_points: int = knob(3, low=1, high=100_000)  # a 10 cm post scanned every mm has 10 000 points
    """A post with fewer points than this is unseen."""
    fill: str = knob("nearest", choices=FILL_RULES)
    """The height of an unseen post: the nearest seen post's (nearest), the floor's (floor), or refused (error)."""
    unit_m: float | None = knob(None, above=0.0, high=10.0)  # as MapConfig.unit_m
    """Snap heights to the nearest multiple of this (the field's height unit, metres; None: heights as recovered)."""

    def __post_init__(self) -> None:
        if not (is_finite_number(self.percentile) and 0 <= self.percentile <= 100):
            raise ValueError(f"the percentile must be within 0 … 100, got {self.percentile!r}")
        if not (is_finite_number(self.inner_fraction) and 0 < self.inner_fraction <= 1):
            raise ValueError(f"the inner fraction must be within (0, 1], got {self.inner_fraction!r}")
        if not (is_whole_number(self.min_points) and self.min_points >= 1):
            raise ValueError(f"min points must be at least 1 (a whole number), got {self.min_points!r}")
        if self.fill not in FILL_RULES:
            raise ValueError(f"unknown fill rule {self.fill!r}; known: {', '.join(FILL_RULES)}")
        check_unit(self.unit_m)
        check_knobs(self)


@dataclass(frozen=True, eq=False)
class Reconstruction:
    field: StepField
    raw_heights_m: np.ndarray  # (rows, cols) the percentile heights before filling and quantising; NaN: unseen
    counts: np.ndarray  # (rows, cols) points that counted for each post
    seen: np.ndarray  # (rows, cols) bool: at least min_points

    @property
    def seen_fraction(self) -> float:
        return float(self.seen.mean())


class ReconstructionError(ValueError):
    """The cloud does not determine the grid (no points on it, or unseen posts under ``fill="error"``)."""


def _cell_percentiles(cell: np.ndarray, z: np.ndarray, n_cells: int, q: float) -> tuple[np.ndarray, np.ndarray]:
    """The q-th percentile (linear interpolation, as ``np.percentile``) of z in every cell, and the counts."""
    order = np.lexsort((z, cell))
    cell, z = cell[order], z[order]
    counts = np.bincount(cell, minlength=n_cells)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    out = np.full(n_cells, np.nan)
    has = counts > 0
    pos = starts[has] + (counts[has] - 1) * (q / 100.0)
    lo = np.floor(pos).astype(np.int64)
    hi = np.minimum(lo + 1, starts[has] + counts[has] - 1)
    frac = pos - lo
    with np.errstate(over="ignore", invalid="ignore"):  # heights near the float range: inf, refused by name later
        out[has] = z[lo] * (1 - frac) + z[hi] * frac
    return out, counts


def reconstruct(
    cloud: PointCloud | np.ndarray, grid: PostGrid, config: ReconstructConfig = ReconstructConfig()
) -> Reconstruction:
    """The step field a point cloud shows on ``grid``."""
    points = cloud.points if isinstance(cloud, PointCloud) else np.asarray(cloud, dtype=np.float64).reshape(-1, 3)
    w = grid.post_width_m
    half = config.inner_fraction / 2
    # Points far outside the float range of the grid's frame overflow to inf or NaN here; the comparisons drop them
    # (they lie on no post), and the cells are made integers only for the points kept.
    with np.errstate(over="ignore", invalid="ignore"):
        local = grid.to_field_frame(points[np.isfinite(points).all(axis=1)])
    keep, cells = post_cells(local[:, 0], local[:, 1], (grid.rows, grid.cols), w, half)
    n_cells = grid.rows * grid.cols
    heights, counts = _cell_percentiles(cells, local[keep, 2], n_cells, config.percentile)
    shape = (grid.rows, grid.cols)
    heights, counts = heights.reshape(shape), counts.reshape(shape)
    seen = counts >= config.min_points
    raw = np.where(seen, heights, np.nan)
    if not seen.any():
        raise ReconstructionError(
            f"no post has {config.min_points} or more points: {int(keep.sum())} of {len(points)} points fell "
            "inside the grid; check its origin, yaw and size against the cloud's frame"
        )
    if seen.all() or config.fill == "floor":
        filled = np.where(seen, raw, 0.0)
    elif config.fill == "error":
        raise ReconstructionError(f"{int((~seen).sum())} of {n_cells} posts are unseen (fill rule 'error')")
    else:
        from scipy.ndimage import distance_transform_edt

        _, (ri, ci) = distance_transform_edt(~seen, return_indices=True)
        filled = raw[ri, ci]
    deepest = -grid.limits.max_height_m
    with np.errstate(invalid="ignore"):
        sunk = seen & (raw < deepest)
    if sunk.any():  # clipping it to the floor would hide a wrong frame: no post is this far below the floor
        r, c = (int(i) for i in np.argwhere(sunk)[0])
        raise ReconstructionError(
            f"the post at row {r}, column {c} would be {float(raw[r, c])!r} m, further below the floor than a post "
            f"may be tall ({grid.limits.max_height_m!r} m, FieldLimits.max_height_m): check the grid's origin (z is "
            "the floor) and the cloud's units (metres)"
        )
    try:
        field = to_field(filled, w, config.unit_m, grid.limits)
    except HeightsOutOfLimits as exc:
        raise ReconstructionError(f"{exc}: check the grid's origin and the cloud's units (metres)") from None
    raw.setflags(write=False)
    counts.setflags(write=False)
    seen.setflags(write=False)
    return Reconstruction(field, raw, counts, seen)


# ---- how well it worked -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HeightError:
    """Recovered against true heights, over all posts and over the seen ones."""

    posts: int
    seen_fraction: float
    seen_within_half_unit: float  # of the seen posts, the fraction within half a height unit
    all_within_half_unit: float  # of all posts (unseen ones filled)
    seen_max_abs_m: float
    seen_rms_m: float
    unit_m: float

    def markdown(self) -> str:
        return (
            "| posts | seen | seen within ½ unit | all within ½ unit | max error (seen) | RMS error (seen) |\n"
            "|---|---|---|---|---|---|\n"
            f"| {self.posts} | {100 * self.seen_fraction:.1f} % | {100 * self.seen_within_half_unit:.1f} % |"
            f" {100 * self.all_within_half_unit:.1f} % | {1000 * self.seen_max_abs_m:.1f} mm |"
            f" {1000 * self.seen_rms_m:.1f} mm |"
        )


def compare(result: Reconstruction, truth: StepField, unit_m: float) -> HeightError:
    """How far a reconstruction's heights (filled; quantised if it was) are from the true field's."""
    if result.field.heights_m.shape != truth.heights_m.shape:
        raise ValueError(f"grids differ: {result.field.heights_m.shape} vs {truth.heights_m.shape}")
    err = np.abs(result.field.heights_m - truth.heights_m)
    ok = err <= unit_m / 2 + 1e-9
    seen = result.seen
    seen_err = err[seen]
    return HeightError(
        posts=int(err.size),
        seen_fraction=float(seen.mean()),
        seen_within_half_unit=float(ok[seen].mean()),
        all_within_half_unit=float(ok.mean()),
        seen_max_abs_m=float(seen_err.max()),
        seen_rms_m=float(np.sqrt(np.mean(seen_err**2))),
        unit_m=unit_m,
    )
