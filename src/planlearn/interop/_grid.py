"""What the importers share: snapping heights to the field's height unit, checking them against the field's limits
and building the ``StepField``."""

from __future__ import annotations

import math
import numbers

import numpy as np

from planlearn.terrain.world.stepfield import DEFAULT_LIMITS, FieldLimits, StepField

# As planlearn.terrain.world.stepfield stores generated heights: 3 × 0.05 is written 0.15 and the CSV round-trips.
_HEIGHT_DECIMALS = 9


def is_finite_number(value: object) -> bool:
    """A real number (not a bool, which is one to Python) that is neither NaN nor infinite."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def is_whole_number(value: object) -> bool:
    """An integer (numpy's too), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_unit(unit_m: float | None) -> None:
    """A ``ValueError`` unless the height unit is ``None`` or a finite number > 0."""
    if unit_m is not None and not (is_finite_number(unit_m) and unit_m > 0):
        raise ValueError(f"the height unit must be a finite number > 0 (metres), got {unit_m!r}")


def quantise(heights_m: np.ndarray, unit_m: float | None) -> np.ndarray:
    """Heights snapped to the nearest multiple of ``unit_m`` (only rounded to 1e-9 m for ``None``), never below
    the floor. A height too large for the arithmetic (rounding to 1e-9 m multiplies by 1e9) becomes ``inf``."""
    check_unit(unit_m)
    h = np.clip(np.asarray(heights_m, dtype=np.float64), 0.0, None)
    with np.errstate(over="ignore", invalid="ignore"):  # such heights are refused by name (to_field)
        if unit_m is None:
            return np.round(h, _HEIGHT_DECIMALS)
        return np.round(np.round(h / unit_m) * unit_m, _HEIGHT_DECIMALS)


class HeightsOutOfLimits(ValueError):
    """A post's height is refused by the field's limits; each importer re-raises it naming its input."""


def to_field(
    heights_m: np.ndarray, post_width_m: float, unit_m: float | None, limits: FieldLimits = DEFAULT_LIMITS
) -> StepField:
    """The field of the heights, quantised; ``HeightsOutOfLimits`` names the first refused post (row-major)."""
    given = np.asarray(heights_m, dtype=np.float64)
    heights = quantise(given, unit_m)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(heights) | (heights > limits.max_height_m)  # never below the floor: quantise clips
    if bad.any():
        row, col = (int(i) for i in np.argwhere(bad)[0])
        # a finite height that the rounding overflowed is reported as given, not as inf
        value = heights[row, col] if np.isfinite(heights[row, col]) else given[row, col]
        count = int(bad.sum())
        also = f"; so would {count - 1} more" if count > 1 else ""
        raise HeightsOutOfLimits(f"the post at row {row}, column {col} would be {limits.height_problem(value)}{also}")
    return StepField(heights, post_width_m, limits)
