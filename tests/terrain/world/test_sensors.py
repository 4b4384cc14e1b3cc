"""The range imager sees terrain only, in the robot frame, with a known step where it is; the attitude sensor."""

import math
from dataclasses import replace

import numpy as np
import pytest

from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.sensors import AttitudeSensor, RangeImagerConfig, pixel_directions
from planlearn.terrain.world.stepfield import StepField


def _floor_z(rover: Rover) -> float:
    """The floor's height in the chassis frame while the rover stands level on it."""
    return -float(rover.sim.body_pos("chassis")[2])


def test_pixel_directions_span_the_field_of_view() -> None:
    config = RangeImagerConfig(width_px=5, height_px=4, hfov_deg=40.0, vfov_deg=30.0)
    dirs = pixel_directions(config).reshape(4, 5, 3)
    assert np.allclose(np.linalg.norm(dirs, axis=-1), 1.0)
    edge_h = math.degrees(math.atan2(-dirs[0, -1, 1], dirs[0, -1, 0]))  # rightmost column: y < 0
    edge_v = math.degrees(math.atan2(-dirs[-1, 0, 2], dirs[-1, 0, 0] * math.cos(math.radians(edge_h))))
    assert 15 < edge_h < 20 and 10 < edge_v < 15  # pixel centres sit inside the ±20° × ±15° frame
    assert dirs[0, 0, 1] > 0 and dirs[0, 0, 2] > 0, "row 0 is the top, column 0 the left"


def test_tilting_the_imager_up_sees_farther_and_leaves_the_physics_alone() -> None:
    flat = StepField(np.zeros((12, 12)))
    level, tilted = Rover(flat), Rover(flat, RoverConfig(imager=RangeImagerConfig(tilt_up_deg=10.0)))
    near, far = level.range_image().points_m[:, 0], tilted.range_image().points_m[:, 0]
    # 45° down with a 39.6° frame: the top row meets the floor ~1.4 m ahead; 35° down: ~2.4 m (0.69 m mast)
    assert 1.2 < near.max() < 1.6 and 2.1 < far.max() < 2.7 and far.min() > near.min()
    for rover in (level, tilted):
        rover.apply("forward")
    np.testing.assert_array_equal(level.sim.snapshot().state, tilted.sim.snapshot().state)


def test_flat_floor_only_floor_points_and_the_robot_masked() -> None:
    rover = Rover(StepField(np.zeros((12, 12))))
    image = rover.range_image()
    assert image.range_m.shape == (36, 44) and image.points_m.shape == (int(image.valid.sum()), 3)
    assert 0.6 < image.valid.mean() < 0.95, "most pixels see terrain; the lowest rows see the rover's nose"
    assert image.valid[:20].all(), "the upper rows all see the floor"
    # Every return lies on the floor plane: nothing of the rover (all above the floor) is among the points.
    np.testing.assert_allclose(image.points_m[:, 2], _floor_z(rover), atol=2e-3)
    assert image.points_m[:, 0].min() > 0.2, "the imager looks ahead of the nose"
    assert np.nanmax(image.range_m) <= rover.config.imager.max_range_m
    assert np.isnan(image.range_m[~image.valid]).all()


def test_range_image_shows_a_step_at_the_right_distance() -> None:
    heights = np.zeros((12, 12))
    heights[3:, :] = 0.10  # a step up at x = 0.30 m, all the way across
    rover = Rover(StepField(heights))
    image = rover.range_image()
    x_step = 0.30 - float(rover.sim.body_pos("chassis")[0])  # the step face in the robot frame
    floor, top = _floor_z(rover), _floor_z(rover) + 0.10
    pts = image.points_m[np.abs(image.points_m[:, 1]) < 0.3]
    on_floor = np.isclose(pts[:, 2], floor, atol=2e-3)
    on_top = np.isclose(pts[:, 2], top, atol=2e-3)
    on_face = np.isclose(pts[:, 0], x_step, atol=2e-3) & ~on_floor & ~on_top
    assert on_floor.sum() > 50 and on_top.sum() > 50 and on_face.sum() > 5
    assert on_floor.sum() + on_top.sum() + on_face.sum() == len(pts), "every point is floor, face or top"
    assert pts[on_floor, 0].max() <= x_step + 1e-6 < pts[on_top, 0].min() + 0.02
    assert pts[on_top, 0].min() >= x_step - 1e-6


def test_points_turn_with_the_robot() -> None:
    rover = Rover(StepField(np.zeros((12, 12))))
    rover.place(-0.6, 0.0, pitch_rad=math.radians(10))  # nose down 10°: the floor ahead tilts up in its frame
    pts = rover.range_image().points_m
    slope = np.polyfit(pts[:, 0], pts[:, 2], 1)[0]
    assert slope == pytest.approx(math.tan(math.radians(10)), abs=0.01)


def test_noise_is_seeded() -> None:
    rover = Rover(StepField(np.zeros((12, 12))), RoverConfig(imager=RangeImagerConfig(noise_sd_m=0.01)))
    a, b = rover.range_image(np.random.default_rng(1)), rover.range_image(np.random.default_rng(1))
    np.testing.assert_array_equal(a.range_m, b.range_m)
    exact = Rover(StepField(np.zeros((12, 12))), replace(rover.config, imager=RangeImagerConfig())).range_image()
    both = a.valid & exact.valid
    assert 0.005 < np.std(a.range_m[both] - exact.range_m[both]) < 0.015


def test_attitude_sensor_reads_the_imu() -> None:
    rover = Rover(StepField(np.zeros((12, 12))))
    rover.place(0.5, 0.0, yaw_rad=1.0, pitch_rad=-0.2, roll_rad=0.3)
    attitude = AttitudeSensor(rover.sim).read()
    assert (attitude.pitch_rad, attitude.roll_rad) == pytest.approx((-0.2, 0.3), abs=1e-6)
    assert rover.pose().yaw_rad == pytest.approx(1.0, abs=1e-6)
