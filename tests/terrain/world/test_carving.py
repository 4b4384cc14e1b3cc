"""Free-space carving: the heights rays fly over bound the posts beneath them, and never cut a real post."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.terrain.world.carving import ray_ceilings
from planlearn.terrain.world.mapping import Footprint, MapConfig, TerrainMap, sense_into_map
from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.sensors import RangeImagerConfig
from planlearn.terrain.world.stepfield import generate

UNIT = 0.05


def test_a_ray_bounds_the_cells_it_flies_over_short_of_its_return() -> None:
    origin = np.array([0.0, 0.0, 0.5])
    point = np.array([[1.0, 0.0, 0.0]])  # down to the floor 1 m ahead, along the centre line
    cells, z = ray_ceilings(point, origin, (12, 6), 0.1, stride=1, margin_m=0.05, tolerance_m=0.0)
    rows, cols = cells // 6, cells % 6
    assert set(cols.tolist()) == {3} and rows.min() == 0  # the column just left of y = 0, from row 0 on
    # the ray's height falls linearly: 0.5 at x = 0, 0 at x = 1 m
    x = rows * 0.1
    assert np.all(z >= 0.5 * (1.0 - (x + 0.1)) - 1e-9) and np.all(z <= 0.5 * (1.0 - x) + 1e-9)
    assert z.min() > 0.5 * 0.05 / np.hypot(1.0, 0.5) - 1e-9  # nothing within the margin of the return
    off = ray_ceilings(np.array([[-1.0, 0.0, 0.0]]), np.array([-0.2, 0.0, 0.5]), (12, 6), 0.1, stride=1)
    assert off[0].size == 0  # behind the field: no cell of it under the ray
    empty = ray_ceilings(np.full((3, 3), np.nan), origin, (12, 6), 0.1)
    assert empty[0].size == 0 and empty[1].size == 0


def test_the_ceiling_caps_only_unknown_cells_and_a_copy_keeps_it() -> None:
    fp = Footprint(10, 4, 0.1)
    tmap = TerrainMap(fp, MapConfig(unit_m=UNIT, min_returns=1))
    far = np.array([[0.95 + 0.01 * i, 0.05, 0.0] for i in range(3)])  # floor returns in the last row
    tmap.integrate(far, origin_world=np.array([-0.5, 0.05, 0.4]))
    ceiling = tmap.ceiling_m
    assert np.isfinite(ceiling[:, 2]).sum() >= 8 and np.all(np.isinf(ceiling[:, 0]))
    assert np.all(np.diff(ceiling[:8, 2]) < 0)  # lower towards the returns
    highest = tmap.to_field("highest").heights_m  # the tallest known is the floor: nothing to cap
    assert np.all(highest == 0.0)
    tmap.integrate(np.array([[0.05, -0.15, 0.3]] * 2))  # a known 6-unit post, no origin: no carving
    capped = tmap.to_field("highest").heights_m
    assert capped[0, 0] == pytest.approx(0.3)  # known: as measured, whatever a ray says
    assert np.all(capped[:, 1] == pytest.approx(0.3))  # no ray over column 1: the pessimist's fill
    under = np.isfinite(ceiling[:, 2]) & ~tmap.known[:, 2]
    expected = np.minimum(0.3, np.floor(ceiling[:, 2] / UNIT + 1e-9) * UNIT)
    np.testing.assert_allclose(capped[under, 2], expected[under])
    assert np.all(capped[under, 2] < 0.3)
    np.testing.assert_array_equal(tmap.copy().ceiling_m, tmap.ceiling_m)
    uncarved = TerrainMap(fp, MapConfig(carve=False))
    uncarved.integrate(far, origin_world=np.array([-0.5, 0.05, 0.4]))
    assert np.all(np.isinf(uncarved.ceiling_m))


@pytest.mark.parametrize("pattern", ["rubble", "diagonal-hill-varied"])
def test_carving_a_noisy_imager_never_cuts_a_real_post(pattern: str) -> None:
    field = generate(pattern, 7)
    rover = Rover(field, RoverConfig(imager=RangeImagerConfig(noise_sd_per_m=0.01)))
    tmap = TerrainMap(Footprint.of(field), MapConfig(unit_m=UNIT))
    rng = np.random.default_rng(3)
    for x, y, yaw in [(-0.4, 0.0, 0.0), (0.3, 0.1, 0.2), (0.6, -0.2, -0.3), (0.9, 0.0, 0.0)]:
        rover.place(x, y, yaw)
        sense_into_map(tmap, rover, rng)
    ceiling = tmap.ceiling_m
    assert np.isfinite(ceiling).mean() > 0.3
    snapped = np.floor(ceiling / UNIT + 1e-9) * UNIT
    assert np.all(snapped >= np.asarray(field.heights_m) - 1e-9)
    for fill in ("floor", "highest", "neighbours"):
        assert np.all(tmap.to_field(fill).heights_m[tmap.known] == tmap.heights_m[tmap.known])
