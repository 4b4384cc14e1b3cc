"""How a rover's map compares with the true field: the only place a map meets the truth (benchmarks and tests)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from planlearn.terrain.world.mapping import TerrainMap
from planlearn.terrain.world.stepfield import StepField

__all__ = ["FillAccuracy", "MapAccuracy", "fill_accuracy", "map_accuracy"]


@dataclass(frozen=True)
class MapAccuracy:
    """How a map's known cells compare with the true field's posts."""

    cells: int  # posts in the field
    seen: int  # known cells
    within: int  # known cells whose height is within half a unit of the true post
    too_high: int  # known cells more than half a unit above the true post (e.g. raised by a neighbour's face)
    too_low: int  # and below it
    max_abs_error_m: float  # over the known cells (NaN when none is)
    unit_m: float

    @property
    def seen_share(self) -> float:
        return self.seen / self.cells

    @property
    def within_share(self) -> float:
        """Of the seen posts, the share within half a height unit (NaN when none was seen)."""
        return self.within / self.seen if self.seen else math.nan


def _check(tmap: TerrainMap, truth: StepField, unit_m: float) -> None:
    """A ``ValueError`` unless the unit is a length and the map and the field have the same post grid."""
    finite = isinstance(unit_m, numbers.Real) and not isinstance(unit_m, bool) and math.isfinite(unit_m)
    if not (finite and unit_m > 0):
        raise ValueError(f"the height unit must be a finite number > 0 (metres), got {unit_m!r}")
    fp = tmap.footprint
    if (truth.rows, truth.cols, truth.post_width_m) != (fp.rows, fp.cols, fp.post_width_m):
        raise ValueError(
            f"the map is of {tmap.footprint.rows} × {tmap.footprint.cols} posts of {tmap.footprint.post_width_m:g} m, "
            f"the field {truth.rows} × {truth.cols} of {truth.post_width_m:g} m"
        )


def map_accuracy(tmap: TerrainMap, truth: StepField, unit_m: float) -> MapAccuracy:
    """The map's known heights (snapped if it was told the unit) against the true field's, within ``unit_m / 2``."""
    _check(tmap, truth, unit_m)
    est = tmap.heights_m
    known = np.isfinite(est)
    signed = est[known] - truth.heights_m[known]
    err = np.abs(signed)
    tolerance = unit_m / 2 + 1e-9
    return MapAccuracy(
        cells=int(est.size),
        seen=int(known.sum()),
        within=int((err <= tolerance).sum()),
        too_high=int((signed > tolerance).sum()),
        too_low=int((signed < -tolerance).sum()),
        max_abs_error_m=float(err.max()) if err.size else math.nan,
        unit_m=float(unit_m),
    )


@dataclass(frozen=True)
class FillAccuracy:
    """How a map's *unknown* cells, as ``TerrainMap.to_field`` fills them, compare with the true posts."""

    unseen: int  # unknown cells
    within: int  # filled within half a unit of the true post
    too_high: int
    too_low: int


def fill_accuracy(tmap: TerrainMap, truth: StepField, unit_m: float, unknown: str = "neighbours") -> FillAccuracy:
    """The unknown cells of the map filled by the ``unknown`` assumption (and the map's ceilings) against the truth."""
    _check(tmap, truth, unit_m)
    unseen = ~tmap.known
    signed = tmap.to_field(unknown).heights_m[unseen] - truth.heights_m[unseen]
    tolerance = unit_m / 2 + 1e-9
    return FillAccuracy(
        unseen=int(unseen.sum()),
        within=int((np.abs(signed) <= tolerance).sum()),
        too_high=int((signed > tolerance).sum()),
        too_low=int((signed < -tolerance).sum()),
    )
