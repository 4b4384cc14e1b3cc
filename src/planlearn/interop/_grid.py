"""What the importers share: snapping heights to the field's height unit and building the ``StepField``."""

from __future__ import annotations

import numpy as np

from planlearn.terrain.world.stepfield import StepField

# As planlearn.terrain.world.stepfield stores generated heights: 3 × 0.05 is written 0.15 and the CSV round-trips.
_HEIGHT_DECIMALS = 9


def quantise(heights_m: np.ndarray, unit_m: float | None) -> np.ndarray:
    """Heights snapped to the nearest multiple of ``unit_m`` (only rounded to 1e-9 m for ``None``), never below
    the floor."""
    h = np.clip(np.asarray(heights_m, dtype=np.float64), 0.0, None)
    if unit_m is None:
        return np.round(h, _HEIGHT_DECIMALS)
    if not unit_m > 0:
        raise ValueError(f"the height unit must be positive, got {unit_m}")
    return np.round(np.round(h / unit_m) * unit_m, _HEIGHT_DECIMALS)


def to_field(heights_m: np.ndarray, post_width_m: float, unit_m: float | None) -> StepField:
    return StepField(quantise(heights_m, unit_m), post_width_m)
