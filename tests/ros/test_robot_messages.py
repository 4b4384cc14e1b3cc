"""What a rover senses as the ROS 2 messages a robot publishes, and back: each conversion's round trip through the
real message classes and through DDS's serialisation (skipped without the ``planlearn[ros]`` wheels)."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np
import pytest

import planlearn as pl
from planlearn.formats import JsonObject
from planlearn.ros import messages as m
from planlearn.ros import robot_messages as rm
from planlearn.ros.sensed import Sensed, sensed_from
from planlearn.terrain.control.envisage import REALISTIC_IMAGER
from planlearn.terrain.world.mapping import Footprint, TerrainMap
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.sensors import RangeImage

WHY = "the ROS 2 message wheels are not installed (pip install 'planlearn[ros]')"
sensor_msgs = pytest.importorskip("sensor_msgs.msg", reason=WHY)
nav_msgs = pytest.importorskip("nav_msgs.msg", reason=WHY)
std_msgs = pytest.importorskip("std_msgs.msg", reason=WHY)
rosgraph_msgs = pytest.importorskip("rosgraph_msgs.msg", reason=WHY)
serialization = pytest.importorskip("rclpy.serialization", reason=WHY)


def through_dds(msg: Any) -> Any:
    """The message as a subscriber gets it: serialised to CDR and back."""
    return serialization.deserialize_message(serialization.serialize_message(msg), type(msg))


@pytest.fixture(scope="module")
def rover() -> Rover:
    """A rover on rubble, two actions in (moving, wheels turned)."""
    rover = Rover(pl.fields(1, seed=7, pattern="rubble")[0].load())
    rover.apply("forward")
    rover.apply("forward-left")
    return rover


@pytest.fixture(scope="module")
def frame(rover: Rover) -> RangeImage:
    """A noisy frame (values no round number hits) with pixels that have no return (the rover's own nose)."""
    frame = rover.frame(REALISTIC_IMAGER, np.random.default_rng(3))
    assert (~frame.valid).any() and frame.valid.any()
    return frame


@pytest.fixture(scope="module")
def sensed(rover: Rover, frame: RangeImage) -> Sensed:
    return sensed_from(rover, frame)


def same_frame(a: RangeImage, b: RangeImage) -> None:
    assert np.array_equal(a.range_m, b.range_m, equal_nan=True)
    assert np.array_equal(np.isnan(a.range_m), np.isnan(b.range_m))
    assert np.array_equal(a.valid, b.valid) and a.valid.dtype == b.valid.dtype == np.bool_
    assert a.points_m.shape == b.points_m.shape and np.array_equal(a.points_m, b.points_m)


# ---- the range frame ↔ an organised cloud --------------------------------------------------------------------------
def test_a_frame_is_an_organised_cloud(frame: RangeImage) -> None:
    msg = rm.frame_to_cloud(frame, 12.5)
    height, width = REALISTIC_IMAGER.height_px, REALISTIC_IMAGER.width_px
    assert (msg.height, msg.width, msg.point_step, msg.row_step) == (height, width, 32, 32 * width)
    f = type(msg.fields[0])
    assert [(x.name, x.offset, x.datatype, x.count) for x in msg.fields] == [
        ("x", 0, f.FLOAT64, 1), ("y", 8, f.FLOAT64, 1), ("z", 16, f.FLOAT64, 1), ("range", 24, f.FLOAT64, 1),
    ]  # fmt: skip
    assert not msg.is_bigendian and not msg.is_dense, "some pixels have no return"
    assert len(msg.data) == 32 * height * width
    assert (msg.header.frame_id, msg.header.stamp.sec, msg.header.stamp.nanosec) == ("base_link", 12, 500_000_000)
    table = np.frombuffer(bytes(msg.data), dtype="<f8").reshape(height, width, 4)
    assert np.isnan(table[~frame.valid]).all(), "no return: every field NaN"
    assert np.array_equal(table[frame.valid, :3], frame.points_m)  # the image's own pixel, row-major


def test_a_frame_round_trips_bit_for_bit(frame: RangeImage) -> None:
    assert frame.origin_m is not None
    back = rm.cloud_to_frame(rm.frame_to_cloud(frame, 1.0), frame.origin_m)
    same_frame(back, frame)
    assert back.origin_m is not None and np.array_equal(back.origin_m, frame.origin_m)
    assert rm.cloud_to_frame(rm.frame_to_cloud(frame, 1.0), None).origin_m is None


def test_a_frame_survives_dds_bit_for_bit(frame: RangeImage) -> None:
    msg = through_dds(rm.frame_to_cloud(frame, 3.25, "chassis"))
    assert (msg.header.frame_id, m.stamp_seconds(msg)) == ("chassis", 3.25)
    same_frame(rm.cloud_to_frame(msg, frame.origin_m), frame)


def test_a_frame_with_every_pixel_returned_is_dense(frame: RangeImage) -> None:
    full = RangeImage(np.full((2, 3), 1.5), np.arange(18, dtype=np.float64).reshape(6, 3), np.ones((2, 3), bool))
    msg = rm.frame_to_cloud(full, 0.0)
    assert msg.is_dense and (msg.height, msg.width) == (2, 3)
    same_frame(rm.cloud_to_frame(msg, None), full)


def test_a_cloud_of_another_layout_is_refused(frame: RangeImage) -> None:
    with pytest.raises(ValueError, match="x, y, z, range"):
        rm.cloud_to_frame(m.points_to_cloud(frame.points_m, "base_link"), None)  # float32 x, y, z
    renamed = rm.frame_to_cloud(frame, 0.0)
    renamed.fields[3].name = "intensity"
    with pytest.raises(ValueError, match="x, y, z, range"):
        rm.cloud_to_frame(renamed, None)
    float32 = rm.frame_to_cloud(frame, 0.0)
    float32.fields[0].datatype = type(float32.fields[0]).FLOAT32
    with pytest.raises(ValueError, match="float64"):
        rm.cloud_to_frame(float32, None)


def test_a_cloud_with_data_of_the_wrong_length_is_refused(frame: RangeImage) -> None:
    short = rm.frame_to_cloud(frame, 0.0)
    short.data = bytes(short.data)[:-32]
    with pytest.raises(ValueError, match="does not hold"):
        rm.cloud_to_frame(short, None)
    padded = rm.frame_to_cloud(frame, 0.0)
    padded.row_step += 8  # rows said to be padded, the data not
    with pytest.raises(ValueError, match="does not hold"):
        rm.cloud_to_frame(padded, None)


# ---- the chassis ↔ Odometry, JointState, Imu -------------------------------------------------------------------
def assert_same_sensed(back: Sensed, sensed: Sensed, frame: RangeImage, joints: bool = True) -> None:
    assert abs(back.stamp_s - sensed.stamp_s) < 1e-9, "to the nanosecond"
    assert back.position_m == sensed.position_m and back.orientation_wxyz == sensed.orientation_wxyz
    assert back.linear_mps == sensed.linear_mps and back.angular_radps == sensed.angular_radps
    if joints:
        assert dict(back.wheel_angle_rad) == dict(sensed.wheel_angle_rad)
        assert dict(back.wheel_speed_radps) == dict(sensed.wheel_speed_radps)
    same_frame(back.frame, frame)
    assert back.sim_state is None


def test_the_messages_give_back_what_was_sensed(sensed: Sensed, frame: RangeImage) -> None:
    odometry, joints = rm.sensed_to_odometry(sensed), rm.sensed_to_joints(sensed)
    assert (odometry.header.frame_id, odometry.child_frame_id) == ("odom", "base_link")
    assert list(joints.name) == list(sensed.wheel_angle_rad) and len(joints.name) == 4
    cloud = rm.frame_to_cloud(frame, sensed.stamp_s)
    assert odometry.header.stamp == joints.header.stamp == cloud.header.stamp
    back = rm.messages_to_sensed(odometry, cloud, frame.origin_m, joints)
    assert_same_sensed(back, sensed, frame)
    assert back.frame.origin_m is not None and frame.origin_m is not None
    assert np.array_equal(back.frame.origin_m, frame.origin_m)


def test_the_messages_survive_dds(sensed: Sensed, frame: RangeImage) -> None:
    odometry, joints = through_dds(rm.sensed_to_odometry(sensed)), through_dds(rm.sensed_to_joints(sensed))
    cloud = through_dds(rm.frame_to_cloud(frame, sensed.stamp_s))
    assert_same_sensed(rm.messages_to_sensed(odometry, cloud, None, joints), sensed, frame)


def test_the_stamp_is_kept_to_the_nanosecond(sensed: Sensed, frame: RangeImage) -> None:
    stamped = dataclasses.replace(sensed, stamp_s=123.456789012)
    odometry = rm.sensed_to_odometry(stamped)
    assert (odometry.header.stamp.sec, odometry.header.stamp.nanosec) == (123, 456_789_012)
    back = rm.messages_to_sensed(odometry, rm.frame_to_cloud(frame, 123.456789012), None)
    assert abs(back.stamp_s - 123.456789012) < 1e-9


def test_without_joints_the_wheels_are_unknown(sensed: Sensed, frame: RangeImage) -> None:
    back = rm.messages_to_sensed(rm.sensed_to_odometry(sensed), rm.frame_to_cloud(frame, sensed.stamp_s), None)
    assert_same_sensed(back, sensed, frame, joints=False)
    assert not back.wheel_angle_rad and not back.wheel_speed_radps


def test_joints_without_velocities_give_angles_alone(sensed: Sensed, frame: RangeImage) -> None:
    joints = rm.sensed_to_joints(sensed)
    joints.velocity = []
    back = rm.messages_to_sensed(rm.sensed_to_odometry(sensed), rm.frame_to_cloud(frame, 0.0), None, joints)
    assert dict(back.wheel_angle_rad) == dict(sensed.wheel_angle_rad) and not back.wheel_speed_radps


@pytest.mark.parametrize("field", ["name", "position", "velocity"])
def test_joints_of_mismatched_lengths_are_refused(sensed: Sensed, frame: RangeImage, field: str) -> None:
    joints = rm.sensed_to_joints(sensed)
    if field == "name":
        joints.name = [*joints.name, "extra"]
    else:
        setattr(joints, field, list(getattr(joints, field))[:-1])
    with pytest.raises(ValueError, match="differ in length"):
        rm.messages_to_sensed(rm.sensed_to_odometry(sensed), rm.frame_to_cloud(frame, 0.0), None, joints)


def test_the_imu_gives_the_attitude(rover: Rover, sensed: Sensed) -> None:
    msg = through_dds(rm.sensed_to_imu(sensed))
    assert msg.header.frame_id == "base_link" and msg.linear_acceleration_covariance[0] == -1.0
    back = m.imu_to_attitude(msg)
    attitude = rover.attitude()
    assert back.pitch_rad == pytest.approx(attitude.pitch_rad, abs=1e-9)
    assert back.roll_rad == pytest.approx(attitude.roll_rad, abs=1e-9)
    assert (msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z) == sensed.angular_radps


# ---- status, clock, map ---------------------------------------------------------------------------------------
def test_status_round_trip() -> None:
    status: JsonObject = {
        "node": "sim", "actions": 3, "outcome": "running", "pose": [0.1, -0.2, 1.5], "detail": "é", "x": None,
    }  # fmt: skip
    msg = rm.status_message(status)
    assert json.loads(msg.data) == status
    assert rm.status_of(msg) == status and rm.status_of(through_dds(msg)) == status


@pytest.mark.parametrize("data", ["not json", "", "[1, 2]", '"a string"', "3"])
def test_status_of_anything_but_a_json_object_is_none(data: str) -> None:
    msg = rm.status_message({})
    msg.data = data
    assert rm.status_of(msg) is None


def test_clock_message() -> None:
    msg = rm.clock_message(12.5)
    assert (msg.clock.sec, msg.clock.nanosec) == (12, 500_000_000)
    back = through_dds(msg)
    assert (back.clock.sec, back.clock.nanosec) == (12, 500_000_000)
    with pytest.raises(ValueError, match="at least 0 seconds"):
        rm.clock_message(-1.0)


def test_the_map_is_a_cloud_of_its_known_cells() -> None:
    footprint = Footprint(rows=4, cols=6, post_width_m=0.1)
    tmap = TerrainMap(footprint)
    known = {(0, 0): 0.05, (1, 4): 0.1, (3, 2): 0.15, (3, 5): 0.2}  # (row, col): height
    centre = {cell: ((cell[0] + 0.5) * 0.1, (cell[1] + 0.5) * 0.1 - footprint.width_m / 2) for cell in known}
    points = [(*centre[c], h) for c, h in known.items() for _ in range(3)]  # three returns: known
    points.append((0.25, (2 + 0.5) * 0.1 - footprint.width_m / 2, 0.3))  # one return in (2, 2): not known
    tmap.integrate(np.array(points))
    assert int(tmap.known.sum()) == len(known)
    msg = through_dds(rm.map_to_cloud(tmap, 4.0))
    assert (msg.header.frame_id, m.stamp_seconds(msg)) == ("odom", 4.0)
    assert (msg.height, msg.width, msg.is_dense) == (1, len(known), True)
    assert [x.name for x in msg.fields] == ["x", "y", "z"]
    got = m.cloud_to_points(msg)
    want = np.array([(*centre[c], h) for c, h in sorted(known.items())])  # row-major
    assert np.allclose(got, want, rtol=0, atol=1e-12)
    for (x, y, z), (row, col) in zip(got, sorted(known), strict=True):  # each at its own cell, at its height
        assert (math.floor(x / 0.1), math.floor((y + footprint.width_m / 2) / 0.1)) == (row, col)
        assert z == known[(row, col)]


def test_an_empty_map_is_an_empty_cloud() -> None:
    msg = rm.map_to_cloud(TerrainMap(Footprint(rows=3, cols=3, post_width_m=0.1)), 0.0)
    assert (msg.height, msg.width, len(msg.data)) == (1, 0, 0)
    assert m.cloud_to_points(through_dds(msg)).shape == (0, 3)


def test_a_cloud_with_its_fields_at_other_offsets_is_refused(frame: RangeImage) -> None:
    msg = rm.frame_to_cloud(frame, 0.0)
    msg.fields[0].offset, msg.fields[3].offset = 24, 0  # range first in each point, x last
    with pytest.raises(ValueError):
        rm.cloud_to_frame(msg, None)
