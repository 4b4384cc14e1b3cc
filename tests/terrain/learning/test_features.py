"""Figure 2's features: known heights and angles on synthetic planes and steps, NaN for empty regions."""

import math

import numpy as np
import pytest

from planlearn.terrain.learning.features import (
    REGION_FEATURES,
    REGIONS,
    FeatureConfig,
    FeatureExtractor,
    feature_names,
    tracker_features,
)
from planlearn.terrain.world.rover import Pose, Rover
from planlearn.terrain.world.sensors import Attitude, RangeImage
from planlearn.terrain.world.stepfield import StepField

LEVEL = Attitude(0.0, 0.0)
BASE = FeatureConfig().base_height_m
NO_TRACKER = FeatureConfig(tracker=False)


def image(points: np.ndarray) -> RangeImage:
    """A range image holding just these chassis-frame points (the features only read the points)."""
    n = len(points)
    return RangeImage(np.ones((1, n)), np.asarray(points, dtype=np.float64), np.ones((1, n), dtype=bool))


def grid(x: tuple[float, float], y: tuple[float, float], z, step: float = 0.02) -> np.ndarray:
    """Points on a grid over a rectangle; ``z(x, y)`` gives their chassis-frame height."""
    xs, ys = np.meshgrid(np.arange(x[0] + step / 2, x[1], step), np.arange(y[0] + step / 2, y[1], step))
    xs, ys = xs.ravel(), ys.ravel()
    return np.column_stack([xs, ys, z(xs, ys)])


def inside(region: str, points: np.ndarray) -> np.ndarray:
    r = REGIONS[region]
    x, y = points[:, 0], points[:, 1]
    return points[(x >= r.x_m[0]) & (x < r.x_m[1]) & (y >= r.y_m[0]) & (y < r.y_m[1])]


def features_of(points: np.ndarray, attitude: Attitude = LEVEL, config: FeatureConfig = NO_TRACKER) -> dict:
    ex = FeatureExtractor(config)
    return dict(zip(ex.names, ex.extract(image(points), attitude), strict=True))


def test_names_come_from_one_registry() -> None:
    names = feature_names()
    assert len(names) == len(set(names)) == len(REGIONS) * (len(REGION_FEATURES) + 1) + 2 + 3
    assert names[0] == "region_near_left.mean_height_m"
    assert "region_far.normal_tilt_rad" in names and names[-5:-3] == ("attitude.pitch_rad", "attitude.roll_rad")
    assert len(feature_names(NO_TRACKER)) == len(names) - 3
    paper = feature_names(FeatureConfig(tracker=False, deviation=False))
    assert len(paper) == len(REGIONS) * 6 + 2, "the paper's six per region, pitch and roll"
    areas = {round(r.area_m2, 4) for r in REGIONS.values()}
    assert len(areas) >= 4, "regions of differing size"


def test_flat_ground_reads_zero_height_and_tilt() -> None:
    f = features_of(grid((0.3, 1.3), (-0.6, 0.6), lambda x, y: np.full_like(x, -BASE)))
    for region in REGIONS:
        assert f[f"region_{region}.mean_height_m"] == pytest.approx(0.0, abs=1e-12)
        assert f[f"region_{region}.normal_tilt_rad"] == pytest.approx(0.0, abs=1e-6)
        assert math.isnan(f[f"region_{region}.normal_heading_rad"]), "a level plane has no heading"
        assert f[f"region_{region}.deviant_z_m"] == pytest.approx(0.0, abs=1e-12)
        assert f[f"region_{region}.rise_m"] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(("slope_deg", "rises_to", "heading_deg"), [(10, "left", -90), (20, "ahead", 180)])
def test_inclined_plane_gives_its_tilt_and_heading(slope_deg: float, rises_to: str, heading_deg: float) -> None:
    t = math.tan(math.radians(slope_deg))
    z = (lambda x, y: t * y - BASE) if rises_to == "left" else (lambda x, y: t * (x - 0.425) - BASE)
    f = features_of(grid((0.3, 0.55), (0.10, 0.32), z))  # exactly the near_left region
    assert f["region_near_left.normal_tilt_rad"] == pytest.approx(math.radians(slope_deg), abs=1e-9)
    heading = math.degrees(f["region_near_left.normal_heading_rad"])
    assert abs(math.remainder(heading - heading_deg, 360)) < 1e-6, "the normal leans to where the plane falls away"
    pts = inside("near_left", grid((0.3, 0.55), (0.10, 0.32), z))
    assert f["region_near_left.mean_height_m"] == pytest.approx(pts[:, 2].mean() + BASE, abs=1e-12)


def test_step_the_deviant_point_is_the_post_top() -> None:
    floor = grid((0.3, 0.55), (-0.10, 0.10), lambda x, y: np.full_like(x, -BASE))
    post = np.array([[0.45, 0.03, 0.10 - BASE]])  # one return from the top of a 10 cm post
    f = features_of(np.vstack([floor, post]))
    got = [f[f"region_near_centre.deviant_{a}_m"] for a in "xyz"]
    assert got == pytest.approx([0.45, 0.03, 0.10])
    assert f["region_near_centre.rise_m"] == pytest.approx(0.10), "the post top rises 10 cm above the floor's plane"
    assert f["region_near_centre.normal_tilt_rad"] == pytest.approx(0.0, abs=1e-9), "the plane is the floor's"
    hole = features_of(np.vstack([floor, [[0.45, 0.03, -0.10 - BASE]]]))
    assert hole["region_near_centre.deviant_z_m"] == pytest.approx(-0.10) and hole["region_near_centre.rise_m"] < 1e-9
    plain = features_of(np.vstack([floor, post]), config=FeatureConfig(tracker=False, inlier_band_m=0.0))
    assert 0.09 < plain["region_near_centre.rise_m"] < 0.10, "plain least squares: the post drags the plane up a bit"
    assert f["region_near_centre.mean_height_m"] == pytest.approx(0.10 / (len(inside("near_centre", floor)) + 1))


def test_regions_without_enough_points_are_missing_not_a_crash() -> None:
    pts = grid((0.3, 0.55), (-0.10, 0.10), lambda x, y: np.full_like(x, -BASE))
    f = features_of(pts)
    assert not math.isnan(f["region_near_centre.mean_height_m"])
    for suffix in (*REGION_FEATURES, "rise_m"):
        assert math.isnan(f[f"region_near_left.{suffix}"]) and math.isnan(f[f"region_far.{suffix}"])
    few = features_of(pts[: FeatureConfig().min_points - 1])
    assert all(math.isnan(v) for k, v in few.items() if k.startswith("region_"))
    empty = features_of(np.empty((0, 3)))
    assert all(math.isnan(v) for k, v in empty.items() if k.startswith("region_"))
    assert empty["attitude.pitch_rad"] == 0.0


def test_points_are_levelled_with_the_attitude() -> None:
    rover = Rover(StepField(np.zeros((12, 12))))
    rover.place(-0.6, 0.0, pitch_rad=math.radians(8), roll_rad=math.radians(-5))
    f = features_of(rover.range_image().points_m, rover.attitude())
    for region in REGIONS:
        assert f[f"region_{region}.normal_tilt_rad"] < math.radians(0.2), "the floor is level in the heading frame"
        assert abs(f[f"region_{region}.mean_height_m"]) < 0.02
    assert f["attitude.pitch_rad"] == pytest.approx(math.radians(8), abs=1e-3)


def test_tracker_features() -> None:
    y, yaw, advance = tracker_features(Pose(1.0, 0.2, 0.1), Pose(0.7, 0.2, 0.0))
    assert (y, yaw, advance) == pytest.approx((0.2, 0.1, 0.3))
    assert math.isnan(tracker_features(Pose(0, 0, 0), None)[2])
    with pytest.raises(ValueError, match="tracked pose"):
        FeatureExtractor().extract(image(np.zeros((0, 3))), LEVEL)


def test_features_of_a_real_frame_are_fast() -> None:
    rover = Rover(StepField(np.full((12, 12), 0.05)))
    ex = FeatureExtractor()
    frame, attitude = rover.range_image(), rover.attitude()
    x = ex.extract(frame, attitude, rover.pose(), None)
    assert x.shape == (len(ex.names),) and np.isfinite(x[:6]).sum() >= 5
