"""A depth camera's cloud, in its own frame and layout, becomes the range frame the simulated imager gives."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("sensor_msgs.msg", reason="the ROS 2 message wheels (planlearn[ros]) are not installed")

import planlearn as pl
from planlearn.ros.depth import _OPTICAL_TO_BODY, CameraMount, camera_cloud_to_frame, mount_of, resample
from planlearn.ros.messages import points_to_cloud
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.sensors import RangeImagerConfig


@pytest.fixture(scope="module")
def rover() -> Rover:
    return Rover(pl.fields(1, seed=3, pattern="rubble")[0].load())


def test_the_default_mount_is_the_simulated_imagers(rover: Rover) -> None:
    origin, axes = mount_of(rover, rover.config.imager)
    mount = CameraMount()
    assert np.allclose(mount.position_m, origin, atol=1e-12)
    assert np.allclose(mount.rotation(), axes, atol=1e-5)  # the MJCF's euler is rounded to 0.7854 rad


@pytest.mark.parametrize("optical", [True, False])
def test_a_cameras_cloud_in_its_own_frame_gives_back_the_imagers_frame(rover: Rover, optical: bool) -> None:
    frame = rover.range_image()
    origin, axes = mount_of(rover, rover.config.imager)
    in_sensor = (frame.points_m - origin) @ axes
    cloud = points_to_cloud(in_sensor @ _OPTICAL_TO_BODY if optical else in_sensor, "camera_link")
    back = camera_cloud_to_frame(cloud, CameraMount(optical=optical), rover.config.imager)
    assert np.array_equal(back.valid, frame.valid)  # every return lands on its own pixel
    assert np.nanmax(np.abs(back.range_m - frame.range_m)) < 1e-5  # float32 in the cloud
    assert np.abs(back.points_m - frame.points_m).max() < 1e-4
    assert np.array_equal(back.origin_m, np.array(CameraMount().position_m))


def test_a_cloud_in_base_link_is_not_moved(rover: Rover) -> None:
    frame = rover.range_image()
    back = camera_cloud_to_frame(points_to_cloud(frame.points_m, "base_link"), CameraMount(), rover.config.imager)
    assert np.array_equal(back.valid, frame.valid)


def test_each_pixel_keeps_its_nearest_return_within_range() -> None:
    imager = RangeImagerConfig(width_px=4, height_px=2, hfov_deg=90, vfov_deg=90, min_range_m=0.5, max_range_m=5.0)
    axes, origin = np.eye(3), np.zeros(3)
    ahead = np.array([[2.0, 0.3, 0.3], [1.0, 0.15, 0.15], [0.2, 0.01, 0.01], [9.0, 1.0, 1.0], [-1.0, 0.0, 0.0]])
    frame = resample(ahead, origin, axes, imager)
    assert frame.valid.sum() == 1  # the nearer of two on one ray; too near, too far and behind dropped
    assert math.isclose(float(np.nanmin(frame.range_m)), float(np.linalg.norm(ahead[1])))
    assert np.array_equal(frame.points_m, ahead[1:2])


def test_a_mount_far_off_the_chassis_or_not_finite_is_refused() -> None:
    with pytest.raises(ValueError, match="10 m"):
        CameraMount(position_m=(0.0, 0.0, 50.0))
    with pytest.raises(ValueError, match="finite"):
        CameraMount(pitch_rad=math.nan)
