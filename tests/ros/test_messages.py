"""The rover's data as ROS 2 messages and back: each conversion's round trip through the real message classes
(skipped without the ``planlearn[ros]`` wheels), and the error a conversion raises when they are missing."""

from __future__ import annotations

import math
import sys
from types import ModuleType

import numpy as np
import pytest

from planlearn.errors import MissingDependencyError
from planlearn.ros import messages as m
from planlearn.ros.kinematics import RoverPose, SkidSteer
from planlearn.terrain.world.rover import ACTION_NAMES
from planlearn.terrain.world.sensors import Attitude

WHY = "the ROS 2 message wheels are not installed (pip install 'planlearn[ros]')"
ROS_MODULES = ("geometry_msgs.msg", "nav_msgs.msg", "sensor_msgs.msg")


@pytest.fixture
def sensor_msgs() -> ModuleType:
    """``sensor_msgs.msg``, or the test is skipped; the other message packages come with the same extra."""
    for name in ROS_MODULES[:-1]:
        pytest.importorskip(name, reason=WHY)
    return pytest.importorskip("sensor_msgs.msg", reason=WHY)


def test_conversions_without_the_wheels_say_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    """Runs everywhere: a None in sys.modules makes the import fail as an absent package's does."""
    for name in ROS_MODULES:
        monkeypatch.setitem(sys.modules, name, None)
    calls = [
        lambda: m.points_to_cloud(np.zeros((1, 3)), "base_link"),
        lambda: m.pose_to_odometry(RoverPose(0, 0, 0, 0, 0, 0)),
        lambda: m.attitude_to_imu(Attitude(0.0, 0.0)),
        lambda: m.action_to_twist("forward"),
    ]
    for call in calls:
        with pytest.raises(MissingDependencyError, match=r"pip install 'planlearn\[ros\]'"):
            call()


def test_points_round_trip(sensor_msgs: ModuleType) -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(-3, 3, size=(500, 3))
    msg = m.points_to_cloud(points, "base_link", stamp_s=12.25)
    assert isinstance(msg, sensor_msgs.PointCloud2)
    assert (msg.header.frame_id, msg.header.stamp.sec, msg.header.stamp.nanosec) == ("base_link", 12, 250_000_000)
    assert (msg.height, msg.width, msg.point_step, msg.row_step) == (1, 500, 12, 6000)
    assert [(f.name, f.offset, f.datatype, f.count) for f in msg.fields] == [
        ("x", 0, sensor_msgs.PointField.FLOAT32, 1),
        ("y", 4, sensor_msgs.PointField.FLOAT32, 1),
        ("z", 8, sensor_msgs.PointField.FLOAT32, 1),
    ]
    assert not msg.is_bigendian and msg.is_dense and len(msg.data) == 6000
    back = m.cloud_to_points(msg)
    assert back.shape == (500, 3) and back.dtype == np.float64
    assert np.array_equal(back, points.astype(np.float32))  # float32 exactly: nothing but the rounding is lost
    assert m.stamp_seconds(msg) == 12.25


def test_empty_cloud_and_bad_points(sensor_msgs: ModuleType) -> None:
    assert m.cloud_to_points(m.points_to_cloud(np.empty((0, 3)), "base_link")).shape == (0, 3)
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        m.points_to_cloud(np.zeros((4, 2)), "base_link")
    with pytest.raises(ValueError, match="finite"):
        m.points_to_cloud(np.array([[0.0, math.nan, 1.0]]), "base_link")
    with pytest.raises(ValueError, match="at least 0 seconds"):
        m.points_to_cloud(np.zeros((1, 3)), "base_link", stamp_s=-1.0)


def test_a_foreign_cloud_is_read(sensor_msgs: ModuleType) -> None:
    """Another tool's layout: big-endian float64 z before x, a padding intensity field, two padded rows, a NaN."""
    rows, cols, step = 2, 3, 32
    pts = np.arange(rows * cols * 3, dtype=np.float64).reshape(rows * cols, 3)
    pts[4] = [math.nan, 0.0, 0.0]
    record = np.dtype({"names": ["z", "i", "x", "y"], "formats": [">f8", ">f4", ">f8", ">f8"],
                       "offsets": [0, 8, 12, 20], "itemsize": step})  # fmt: skip
    table = np.zeros(rows * cols, dtype=record)
    table["x"], table["y"], table["z"] = pts[:, 0], pts[:, 1], pts[:, 2]
    raw = table.tobytes()
    row_step = cols * step + 8  # 8 bytes of padding at each row's end
    data = b"".join(raw[r * cols * step : (r + 1) * cols * step] + b"\0" * 8 for r in range(rows))
    f = sensor_msgs.PointField
    msg = sensor_msgs.PointCloud2(
        height=rows, width=cols, is_bigendian=True, point_step=step, row_step=row_step, is_dense=False,
        fields=[f(name="z", offset=0, datatype=f.FLOAT64, count=1), f(name="intensity", offset=8, datatype=f.FLOAT32,
                count=1), f(name="x", offset=12, datatype=f.FLOAT64, count=1),
                f(name="y", offset=20, datatype=f.FLOAT64, count=1)],
    )  # fmt: skip
    msg.data = data
    back = m.cloud_to_points(msg)
    assert np.array_equal(back, np.delete(pts, 4, axis=0))  # the NaN point dropped, the rest in row order
    msg.fields = msg.fields[:2]
    with pytest.raises(ValueError, match="no float32/float64 'x' field"):
        m.cloud_to_points(msg)


def test_pose_round_trip(sensor_msgs: ModuleType) -> None:
    pose = RoverPose(1.5, -0.25, 0.2, roll_rad=0.1, pitch_rad=-0.3, yaw_rad=2.5)
    msg = m.pose_to_odometry(pose, stamp_s=3.5, frame_id="map", child_frame_id="rover", velocity=(0.3, -0.75))
    assert (msg.header.frame_id, msg.child_frame_id, m.stamp_seconds(msg)) == ("map", "rover", 3.5)
    q = msg.pose.pose.orientation
    assert math.isclose(math.hypot(q.x, q.y, q.z, q.w), 1.0)
    assert (msg.twist.twist.linear.x, msg.twist.twist.angular.z) == (0.3, -0.75)
    back = m.odometry_to_pose(msg)
    assert np.allclose([getattr(back, k) for k in vars(pose)], [getattr(pose, k) for k in vars(pose)], atol=1e-12)
    default = m.pose_to_odometry(pose)
    assert (default.header.frame_id, default.child_frame_id) == ("odom", "base_link")


def test_attitude_round_trip(sensor_msgs: ModuleType) -> None:
    attitude = Attitude(pitch_rad=0.4, roll_rad=-0.2)  # nose down, right side up
    msg = m.attitude_to_imu(attitude, stamp_s=1.0)
    assert isinstance(msg, sensor_msgs.Imu) and msg.header.frame_id == "base_link"
    assert msg.orientation_covariance[8] == 1e6 and msg.angular_velocity_covariance[0] == -1.0
    back = m.imu_to_attitude(msg)
    assert math.isclose(back.pitch_rad, 0.4) and math.isclose(back.roll_rad, -0.2)
    msg.orientation_covariance[0] = -1.0  # an IMU that says it has no orientation
    with pytest.raises(ValueError, match="no orientation"):
        m.imu_to_attitude(msg)


@pytest.mark.parametrize("drive", [SkidSteer(), SkidSteer(0.05, 0.6, 10.0)])
def test_action_round_trip(sensor_msgs: ModuleType, drive: SkidSteer) -> None:
    for number, name in enumerate(ACTION_NAMES):
        msg = m.action_to_twist(name, drive)
        assert (msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y) == (0.0, 0.0, 0.0, 0.0)
        assert m.twist_to_action(msg, drive) == name
        assert m.action_to_twist(number, drive) == msg
    stop = type(m.action_to_twist("forward"))()
    assert m.twist_to_action(stop) is None
