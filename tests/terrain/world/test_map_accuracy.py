"""A map against the true field: its seen posts, and its unseen ones as the model fills them."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.terrain.world.map_accuracy import fill_accuracy, map_accuracy
from planlearn.terrain.world.mapping import Footprint, MapConfig, TerrainMap
from planlearn.terrain.world.stepfield import StepField

UNIT = 0.05


def test_unseen_cells_are_scored_as_the_model_fills_them() -> None:
    truth = StepField(np.array([[0.1, 0.0, 0.0], [0.0, 0.0, 0.15]]))
    tmap = TerrainMap(Footprint.of(truth), MapConfig(unit_m=UNIT, min_returns=1))
    tmap.integrate(np.array([[0.05, -0.1, 0.1]]))  # the 2-unit post at (0, 0), seen; the rest unseen
    seen = map_accuracy(tmap, truth, UNIT)
    assert (seen.seen, seen.within) == (1, 1)
    # the neighbours of (0, 0) take its 0.1, three too high; (0, 2) and (1, 2) have no known neighbour: the floor
    fill = fill_accuracy(tmap, truth, UNIT)
    assert (fill.unseen, fill.within, fill.too_high, fill.too_low) == (5, 1, 3, 1)
    floor = fill_accuracy(tmap, truth, UNIT, "floor")  # the floor everywhere: right but for the 3-unit post
    assert (floor.within, floor.too_high, floor.too_low) == (4, 0, 1)
    with pytest.raises(ValueError, match="height unit"):
        fill_accuracy(tmap, truth, 0.0)
