"""The rover's own terrain map: fused from placed frames, unknown where unseen, never from the true field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planlearn.terrain.world.map_accuracy import map_accuracy
from planlearn.terrain.world.mapping import (
    Footprint,
    MapConfig,
    PoseNoise,
    TerrainMap,
    sense_into_map,
    tracked_chassis_pose,
)
from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.sensors import RangeImagerConfig
from planlearn.terrain.world.stepfield import StepField

UNIT = 0.05
NOISY = RoverConfig(imager=RangeImagerConfig(noise_sd_per_m=0.01))  # ~1 cm at 1 m, growing with range


def _post_field(height_m: float = 4 * UNIT, shape: tuple[int, int] = (8, 8), at: tuple[int, int] = (4, 4)) -> StepField:
    heights = np.zeros(shape)
    heights[at] = height_m
    return StepField(heights)


def _around(field: StepField, standoff_m: float = 0.45) -> list[tuple[float, float, float]]:
    """Poses outside the four edges of the field, facing it."""
    length, width = field.length_m, field.width_m
    return [
        (-standoff_m, 0.0, 0.0),
        (length + standoff_m, 0.0, math.pi),
        (length / 2, -width / 2 - standoff_m, math.pi / 2),
        (length / 2, width / 2 + standoff_m, -math.pi / 2),
    ]


def _mapped(field: StepField, config: MapConfig, seed: int = 0, rover_config: RoverConfig = NOISY) -> TerrainMap:
    rover = Rover(field, rover_config)
    tmap = TerrainMap(Footprint.of(field), config)
    rng = np.random.default_rng(seed)
    for pose in _around(field):
        rover.place(*pose)
        sense_into_map(tmap, rover, rng)
    return tmap


def _points(cells: dict[tuple[int, int], float], footprint: Footprint, per_cell: int = 5) -> np.ndarray:
    """Synthetic world points on the tops of the given cells, spread over each cell's centre."""
    w = footprint.post_width_m
    out = []
    for (r, c), h in cells.items():
        x, y = (r + 0.5) * w, (c + 0.5) * w - footprint.width_m / 2
        offsets = np.linspace(-0.2 * w, 0.2 * w, per_cell)
        out += [(x + d, y - d, h) for d in offsets]
    return np.array(out, dtype=np.float64)


def test_a_flat_field_maps_to_the_floor_wherever_seen() -> None:
    field = StepField(np.zeros((8, 8)))
    tmap = _mapped(field, MapConfig(unit_m=UNIT))
    known = tmap.known
    assert known.mean() > 0.5
    assert np.all(tmap.heights_m[known] == 0.0)
    assert np.all(np.isnan(tmap.heights_m[~known]))
    assert np.all(np.abs(tmap.raw_heights_m[known]) < UNIT / 2)


def test_a_tall_post_is_recovered_and_its_faces_do_not_raise_its_neighbours() -> None:
    field = _post_field()
    tmap = _mapped(field, MapConfig(unit_m=UNIT))
    assert tmap.known[4, 4] and abs(tmap.raw_heights_m[4, 4] - 4 * UNIT) < UNIT / 2
    neighbours = [(4 + dr, 4 + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
    seen = [cell for cell in neighbours if tmap.known[cell]]
    assert len(seen) >= 6
    assert all(tmap.heights_m[cell] == 0.0 for cell in seen)
    accuracy = map_accuracy(tmap, field, UNIT)
    assert accuracy.within == accuracy.seen and accuracy.too_high == accuracy.too_low == 0
    # the edge margin's reason, from the same frames: with every return counted, the post's faces (returns at every
    # height from the floor to its top, on the squares' edges) pull the post's median down and lift its neighbours
    no_margin = _mapped(field, MapConfig(unit_m=UNIT, edge_margin_m=0.0))
    assert abs(tmap.raw_heights_m[4, 4] - 4 * UNIT) < 0.005 < abs(no_margin.raw_heights_m[4, 4] - 4 * UNIT)
    lifted = max(no_margin.raw_heights_m[cell] for cell in neighbours)
    assert lifted > 0.005 > max(tmap.raw_heights_m[cell] for cell in neighbours)
    raised = _mapped(field, MapConfig(unit_m=UNIT, edge_margin_m=0.0, estimator="max"))
    assert map_accuracy(raised, field, UNIT).too_high > 0  # a max of the returns is lifted a whole unit


def test_unseen_cells_stay_unknown_and_each_assumption_fills_them_as_documented() -> None:
    fp = Footprint(4, 5, 0.1)
    tmap = TerrainMap(fp, MapConfig(unit_m=UNIT, min_returns=3))
    used = tmap.integrate(_points({(0, 0): 0.10, (0, 1): 0.05, (3, 4): 0.151}, fp))
    assert used == 15 and tmap.frames == 1
    assert tmap.integrate(_points({(2, 2): 0.2}, fp, per_cell=2)) == 2  # two returns: counted, not known
    known = np.zeros((4, 5), bool)
    known[0, 0] = known[0, 1] = known[3, 4] = True
    np.testing.assert_array_equal(tmap.known, known)
    assert tmap.returns[2, 2] == 2 and tmap.returns[1, 1] == 0
    assert tmap.heights_m[3, 4] == pytest.approx(0.15)  # snapped to the unit
    assert np.isnan(tmap.heights_m[2, 2]) and tmap.known_share == pytest.approx(3 / 20)

    floor = tmap.to_field("floor").heights_m
    np.testing.assert_array_equal(floor[~known], 0.0)
    highest = tmap.to_field("highest").heights_m
    np.testing.assert_allclose(highest[~known], 0.15)
    near = tmap.to_field("neighbours").heights_m
    assert near[1, 0] == pytest.approx(0.10) and near[1, 1] == pytest.approx(0.10)  # the taller of (0,0), (0,1)
    assert near[1, 2] == pytest.approx(0.05) and near[2, 3] == pytest.approx(0.15)
    assert near[2, 0] == 0.0 and near[1, 4] == 0.0 and near[3, 2] == 0.0  # no known neighbour: the floor
    for fill in ("floor", "highest", "neighbours"):
        made = tmap.to_field(fill).heights_m
        np.testing.assert_allclose(made[known], tmap.heights_m[known])
    nothing = TerrainMap(fp)
    assert np.all(nothing.to_field("highest").heights_m == 0) and not nothing.known.any()


def test_the_views_are_read_only_snapshots_and_a_copy_branches() -> None:
    fp = Footprint(3, 3, 0.1)
    tmap = TerrainMap(fp)
    tmap.integrate(_points({(1, 1): 0.1}, fp))
    before = tmap.heights_m
    with pytest.raises(ValueError):
        before[0, 0] = 1.0
    branch = tmap.copy()
    tmap.integrate(_points({(0, 0): 0.2}, fp))
    assert np.isnan(before[0, 0]) and np.isnan(branch.heights_m[0, 0]) and tmap.known[0, 0]


def test_the_map_never_reads_the_true_field() -> None:
    low, high = _post_field(1 * UNIT), _post_field(4 * UNIT)
    assert Footprint.of(low) == Footprint.of(high)  # the map is made from this only
    config = MapConfig(unit_m=UNIT)
    # the same points give the same map, whichever field the footprint came from
    fp = Footprint.of(low)
    points = _points({(4, 4): 0.2, (0, 0): 0.0}, fp)
    a, b = TerrainMap(Footprint.of(low), config), TerrainMap(Footprint.of(high), config)
    a.integrate(points)
    b.integrate(points)
    np.testing.assert_array_equal(a.heights_m, b.heights_m)
    # sensing goes through the rover's sensors only: a rover whose field cannot be read still maps
    rover = Rover(high, NOISY)
    rover.place(-0.45, 0.0, 0.0)

    class Sealed:
        def __getattr__(self, name: str) -> None:
            raise AssertionError(f"the map read the true field's {name}")

    rover.field = Sealed()  # type: ignore[assignment]
    sealed = TerrainMap(fp, config)
    sense_into_map(sealed, rover, np.random.default_rng(0))
    assert sealed.known[4, 4] and sealed.heights_m[4, 4] == pytest.approx(4 * UNIT)
    # different heights under the same footprint differ in the map only through the points
    low_map, high_map = _mapped(low, config), _mapped(high, config)
    assert low_map.heights_m[4, 4] == pytest.approx(UNIT) and high_map.heights_m[4, 4] == pytest.approx(4 * UNIT)


def test_seeded_noise_is_reproducible() -> None:
    field = _post_field()
    config = MapConfig(unit_m=None)
    one, two, other = _mapped(field, config, seed=3), _mapped(field, config, seed=3), _mapped(field, config, seed=4)
    np.testing.assert_array_equal(one.raw_heights_m, two.raw_heights_m)
    np.testing.assert_array_equal(one.returns, two.returns)
    assert not np.array_equal(one.raw_heights_m, other.raw_heights_m, equal_nan=True)


def test_range_dependent_noise_grows_with_range_and_the_constant_noise_draw_is_unchanged() -> None:
    field = StepField(np.zeros((12, 12)))
    exact = Rover(field).range_image()
    # the constant-sd draw is the one it always was: exact range + rng.normal(0, sd, pixels)
    constant = Rover(field, RoverConfig(imager=RangeImagerConfig(noise_sd_m=0.01))).range_image(
        np.random.default_rng(9)
    )
    draw = np.random.default_rng(9).normal(0.0, 0.01, size=exact.range_m.size).reshape(exact.range_m.shape)
    both = exact.valid & constant.valid
    np.testing.assert_allclose(constant.range_m[both], (exact.range_m + draw)[both], atol=1e-12)
    # 1 cm per metre: the residual grows with the range
    noisy = Rover(field, NOISY).range_image(np.random.default_rng(9))
    both = exact.valid & noisy.valid
    residual = (noisy.range_m - exact.range_m)[both]
    rng_m = exact.range_m[both]
    near, far = residual[rng_m < np.median(rng_m)], residual[rng_m >= np.median(rng_m)]
    assert 0.006 < near.std() < far.std() < 0.02


def test_the_tracked_pose_is_the_chassis_pose_and_pose_noise_perturbs_it() -> None:
    rover = Rover(_post_field())
    rover.place(0.2, -0.1, 0.7, pitch_rad=0.2, roll_rad=-0.15)
    position, rot = tracked_chassis_pose(rover)
    chassis = rover.sim.body_id("chassis")
    np.testing.assert_allclose(position, rover.sim.data.xpos[chassis], atol=1e-9)
    np.testing.assert_allclose(rot, rover.sim.data.xmat[chassis].reshape(3, 3), atol=1e-9)
    noise = PoseNoise(position_m=0.01, yaw_rad=0.01, tilt_rad=0.01)
    p1, r1 = tracked_chassis_pose(rover, np.random.default_rng(1), noise)
    p2, r2 = tracked_chassis_pose(rover, np.random.default_rng(1), noise)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(r1, r2)
    assert 0 < np.abs(p1 - position).max() < 0.1
    with pytest.raises(ValueError, match="seeded rng"):
        tracked_chassis_pose(rover, None, noise)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"estimator": "mean"}, r"MapConfig\.estimator must be one of median, max, got .mean."),
        ({"edge_margin_m": -0.01}, "edge_margin_m"),
        ({"edge_margin_m": math.nan}, "edge_margin_m"),
        ({"min_returns": 0}, "min_returns"),
        ({"min_returns": 1.5}, "min_returns"),
        ({"min_returns": True}, "min_returns"),
        ({"outlier_m": 0.0}, "outlier_m"),
        ({"unit_m": 0.0}, "unit_m"),
        ({"unit_m": math.inf}, "unit_m"),
    ],
)
def test_bad_map_configurations_are_refused(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        MapConfig(**kwargs)  # type: ignore[arg-type]


def test_other_bad_values_are_refused_with_a_clear_error() -> None:
    with pytest.raises(ValueError, match="under half the post width"):
        TerrainMap(Footprint(3, 3, 0.1), MapConfig(edge_margin_m=0.05))
    with pytest.raises(ValueError, match="at least one row"):
        Footprint(0, 3, 0.1)
    with pytest.raises(ValueError, match="post width"):
        Footprint(3, 3, 5.0)
    with pytest.raises(ValueError, match="unknown-cell assumption 'lowest'"):
        TerrainMap(Footprint(3, 3, 0.1)).to_field("lowest")
    with pytest.raises(ValueError, match=r"PoseNoise\.yaw_rad"):
        PoseNoise(yaw_rad=-1.0)
    with pytest.raises(ValueError, match="noise_sd_per_m"):
        RangeImagerConfig(noise_sd_per_m=-0.01)
    with pytest.raises(ValueError, match="noise_sd_m"):
        RangeImagerConfig(noise_sd_m=math.nan)
    tmap = TerrainMap(Footprint(3, 3, 0.1))
    with pytest.raises(ValueError, match="the map is of 3 × 3 posts"):
        map_accuracy(tmap, StepField(np.zeros((3, 4))), UNIT)
    with pytest.raises(ValueError, match="height unit"):
        map_accuracy(tmap, StepField(np.zeros((3, 3))), 0.0)


def test_points_off_the_field_and_non_finite_ones_are_dropped() -> None:
    fp = Footprint(2, 2, 0.1)
    tmap = TerrainMap(fp, MapConfig(edge_margin_m=0.0, min_returns=1))
    points = np.array([[-0.05, 0.0, 0.0], [0.25, 0.0, 0.1], [0.05, 0.15, 0.0], [np.nan, 0.0, 0.0],
                       [0.05, 0.05, np.inf], [0.05, -0.05, 0.07]])  # fmt: skip
    assert tmap.integrate(points) == 1
    assert tmap.known.sum() == 1 and tmap.raw_heights_m[0, 0] == pytest.approx(0.07)
    assert tmap.integrate(np.empty((0, 3))) == 0


def test_max_estimator_drops_outliers_first() -> None:
    fp = Footprint(1, 1, 0.1)
    z = [0.10, 0.101, 0.099, 0.102, 0.30]  # one stray return 20 cm up
    pts = np.array([[0.05, 0.0, h] for h in z])
    for estimator, expected in (("median", 0.101), ("max", 0.102)):
        tmap = TerrainMap(fp, MapConfig(estimator=estimator))
        tmap.integrate(pts)
        assert tmap.raw_heights_m[0, 0] == pytest.approx(expected)


@pytest.mark.slow
def test_driving_the_instructors_path_maps_the_seen_posts_within_half_a_unit() -> None:
    from planlearn.terrain.control.instructor import Instructor
    from planlearn.terrain.world.stepfield import FieldConfig, generate

    field = generate("rubble", 7003, FieldConfig())
    rover = Rover(field, NOISY)
    found = Instructor().search(rover)
    assert found.found
    rover.reset()
    tmap = TerrainMap(Footprint.of(field), MapConfig(unit_m=FieldConfig().unit_m))
    rng = np.random.default_rng(0)
    sense_into_map(tmap, rover, rng)
    for action in found.actions:
        rover.apply(action)
        sense_into_map(tmap, rover, rng)
    accuracy = map_accuracy(tmap, field, FieldConfig().unit_m)
    assert accuracy.seen_share > 0.6 and accuracy.within_share >= 0.95
    assert tmap.figures()["frames"] == len(found.actions) + 1
