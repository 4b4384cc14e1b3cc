"""The rover's data as ROS 2 messages and back: points, pose, attitude and actions.

Every conversion here is pure: it builds or reads a message and never touches a node, a topic or the clock. The
message classes come from the ``planlearn[ros]`` extra (the ``ros-*-msgs`` wheels, no ROS installation) and are
imported when a conversion first needs them, so ``import planlearn.ros.messages`` works without them and a
conversion raises :class:`~planlearn.errors.MissingDependencyError` saying what to install. The arithmetic beneath
the messages — quaternions, the skid-steer's wheel speeds and body velocity — needs no ROS at all.

Frames follow REP 103 (x forward, y left, z up) and REP 105 (``odom`` → ``base_link``), as the rover's MJCF does;
quaternions are in ROS order ``(x, y, z, w)`` (MuJoCo's is ``(w, x, y, z)``).
"""

from __future__ import annotations

import importlib
import math
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from planlearn.errors import MissingDependencyError
from planlearn.ros.kinematics import (
    ROVER_DRIVE,
    RoverPose,
    SkidSteer,
    action_velocity,
    euler_from_quaternion,
    nearest_action,
    quaternion_from_euler,
)
from planlearn.terrain.world.sensors import Attitude

if TYPE_CHECKING:
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu, PointCloud2

_FLOAT32 = 7  # sensor_msgs/PointField's FLOAT32 and FLOAT64 datatype codes, fixed by the message definition
_FLOAT64 = 8
_XYZ = ("x", "y", "z")


def _module(name: str) -> ModuleType:
    """The ROS module ``name`` (``"sensor_msgs.msg"``), or the error that says to install the extra."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise MissingDependencyError(
            f"ROS 2 messages need the ROS wheels ({name} is not installed): pip install 'planlearn[ros]'"
        ) from None


# ---- actions ↔ geometry_msgs/Twist --------------------------------------------------------------------------------
def action_to_twist(action: int | str, drive: SkidSteer = ROVER_DRIVE) -> Twist:
    """A ``geometry_msgs/Twist`` of the body velocity an action commands (``cmd_vel``, in ``base_link``).

    Args:
        action: the action's name or index.
        drive: the skid-steer's wheel radius, track width and full wheel speed.

    Returns:
        The twist: ``linear.x`` and ``angular.z`` set, the rest zero.

    Raises:
        ValueError: no such action.
        MissingDependencyError: the ROS wheels are not installed.
    """
    v, w = action_velocity(action, drive)
    msg = _module("geometry_msgs.msg").Twist()
    msg.linear.x, msg.angular.z = float(v), float(w)
    return msg


def twist_to_action(msg: Twist, drive: SkidSteer = ROVER_DRIVE, stop_below: float = 0.05) -> str | None:
    """The action nearest a ``geometry_msgs/Twist`` (:func:`nearest_action`); its other components are ignored,
    since a skid-steer can neither strafe nor climb.

    Args:
        msg: the twist.
        drive: the skid-steer's wheel radius, track width and full wheel speed.
        stop_below: wheel speeds both within this fraction of full speed are a stop.

    Returns:
        The action's name, or None for a stop.

    Raises:
        ValueError: a twist that is not finite.
    """
    return nearest_action(float(msg.linear.x), float(msg.angular.z), drive, stop_below)


# ---- headers ------------------------------------------------------------------------------------------------------
def _set_header(header: Any, frame_id: str, stamp_s: float) -> None:
    header.frame_id = frame_id
    _set_stamp(header.stamp, stamp_s)


def _set_stamp(stamp: Any, stamp_s: float) -> None:
    """A ``builtin_interfaces/Time`` set to ``stamp_s`` (seconds, to the nanosecond)."""
    if not math.isfinite(stamp_s) or stamp_s < 0:
        raise ValueError(f"a stamp is a time since the epoch, at least 0 seconds: got {stamp_s}")
    sec = math.floor(stamp_s)
    # rounding can reach a whole second (x.9999999996 s): carry it rather than write an out-of-range nanosec
    nanosec = round((stamp_s - sec) * 1e9)
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    stamp.sec, stamp.nanosec = int(sec), int(nanosec)


def stamp_seconds(msg: PointCloud2 | Odometry | Imu) -> float:
    """A stamped message's time in seconds.

    Args:
        msg: any message with a ``std_msgs/Header``.

    Returns:
        ``header.stamp`` as seconds.
    """
    return float(msg.header.stamp.sec) + float(msg.header.stamp.nanosec) * 1e-9


# ---- points ↔ sensor_msgs/PointCloud2 -----------------------------------------------------------------------------
def points_to_cloud(points_m: np.ndarray, frame_id: str, stamp_s: float = 0.0) -> PointCloud2:
    """A ``sensor_msgs/PointCloud2`` of points: one row, x, y, z as little-endian float32, dense.

    Args:
        points_m: ``(n, 3)`` points in metres, such as a range frame's ``points_m`` (in the chassis frame).
        frame_id: the frame the points are in (``"base_link"`` for an imager frame's).
        stamp_s: the time they were taken (seconds).

    Returns:
        The cloud; float32 keeps the imager's centimetre noise many times over.

    Raises:
        ValueError: points not of shape (n, 3), or not all finite (a dense cloud has no invalid points).
        MissingDependencyError: the ROS wheels are not installed.
    """
    pts = np.asarray(points_m, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {pts.shape}")
    if not np.isfinite(pts).all():
        raise ValueError("points must all be finite: a dense cloud has no invalid points (drop the NaN returns)")
    msgs = _module("sensor_msgs.msg")
    msg = msgs.PointCloud2()
    _set_header(msg.header, frame_id, stamp_s)
    msg.height, msg.width = 1, len(pts)
    msg.fields = [msgs.PointField(name=n, offset=4 * i, datatype=_FLOAT32, count=1) for i, n in enumerate(_XYZ)]
    msg.is_bigendian, msg.point_step, msg.row_step, msg.is_dense = False, 12, 12 * len(pts), True
    msg.data = pts.astype("<f4").tobytes()
    return msg


def cloud_to_points(msg: PointCloud2) -> np.ndarray:
    """The x, y, z of a ``sensor_msgs/PointCloud2``, from planlearn or another tool.

    Any layout with float32 or float64 ``x``, ``y`` and ``z`` fields is read: other fields, padding between points
    and rows, either byte order, more than one row (an organised cloud, read row by row).

    Args:
        msg: the cloud.

    Returns:
        ``(n, 3)`` float64 points in the cloud's own frame (``msg.header.frame_id``), non-finite ones dropped.

    Raises:
        ValueError: no float x, y or z field, or data shorter than the layout says.
    """
    fields = {f.name: f for f in msg.fields}
    order = ">" if msg.is_bigendian else "<"
    types = {_FLOAT32: "f4", _FLOAT64: "f8"}
    formats, offsets = [], []
    for name in _XYZ:
        field = fields.get(name)
        if field is None or field.datatype not in types:
            raise ValueError(f"the cloud has no float32/float64 {name!r} field (fields: {sorted(fields)})")
        formats.append(order + types[field.datatype])
        offsets.append(int(field.offset))
    height, width, point_step, row_step = int(msg.height), int(msg.width), int(msg.point_step), int(msg.row_step)
    data = bytes(msg.data)
    if height * width == 0:
        return np.empty((0, 3))
    if point_step < 1 or len(data) < row_step * (height - 1) + point_step * width:
        raise ValueError(f"the cloud's data ({len(data)} bytes) is shorter than its {height} × {width} points")
    dtype = np.dtype({"names": list(_XYZ), "formats": formats, "offsets": offsets, "itemsize": point_step})
    rows = [np.frombuffer(data, dtype=dtype, count=width, offset=row * row_step) for row in range(height)]
    table = np.concatenate(rows)
    points = np.column_stack([table[n].astype(np.float64) for n in _XYZ])
    return points[np.isfinite(points).all(axis=1)]


# ---- pose ↔ nav_msgs/Odometry -------------------------------------------------------------------------------------
def pose_to_odometry(
    pose: RoverPose,
    stamp_s: float = 0.0,
    frame_id: str = "odom",
    child_frame_id: str = "base_link",
    velocity: tuple[float, float] = (0.0, 0.0),
) -> Odometry:
    """A ``nav_msgs/Odometry`` of the rover's pose (covariances left zero: the simulator's pose is exact).

    Args:
        pose: the pose in ``frame_id``.
        stamp_s: when (seconds).
        frame_id: the frame the pose is in (REP 105's ``odom``).
        child_frame_id: the rover's body frame, which the twist is in (``base_link``).
        velocity: ``(v, ω)``, the body's forward speed (m/s) and turn rate (rad/s).

    Returns:
        The odometry message.

    Raises:
        MissingDependencyError: the ROS wheels are not installed.
    """
    msg = _module("nav_msgs.msg").Odometry()
    _set_header(msg.header, frame_id, stamp_s)
    msg.child_frame_id = child_frame_id
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = float(pose.x_m), float(pose.y_m), float(pose.z_m)
    q.x, q.y, q.z, q.w = quaternion_from_euler(pose.roll_rad, pose.pitch_rad, pose.yaw_rad)
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = float(velocity[0]), float(velocity[1])
    return msg


def odometry_to_pose(msg: Odometry) -> RoverPose:
    """The pose in a ``nav_msgs/Odometry`` (its frames are the message's ``header.frame_id`` and ``child_frame_id``).

    Args:
        msg: the odometry message.

    Returns:
        The pose, its angles from the orientation quaternion.

    Raises:
        ValueError: a zero orientation quaternion.
    """
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    roll, pitch, yaw = euler_from_quaternion(q.x, q.y, q.z, q.w)
    return RoverPose(float(p.x), float(p.y), float(p.z), roll, pitch, yaw)


# ---- attitude ↔ sensor_msgs/Imu -----------------------------------------------------------------------------------
def attitude_to_imu(
    attitude: Attitude, stamp_s: float = 0.0, frame_id: str = "base_link", yaw_variance: float = 1e6
) -> Imu:
    """A ``sensor_msgs/Imu`` of the chassis's pitch and roll: the orientation only, yaw zero and marked unknown.

    The attitude sensor measures no heading, rates or accelerations; per the message's convention the angular
    velocity and linear acceleration carry -1 as their covariance's first element (not measured), and the yaw's
    variance is ``yaw_variance``, large, so that a fusing filter ignores the yaw.

    Args:
        attitude: pitch and roll (REP 103: pitch positive nose down, roll positive left side up).
        stamp_s: when (seconds).
        frame_id: the frame the IMU reports in.
        yaw_variance: the orientation's yaw variance (rad²).

    Returns:
        The IMU message.

    Raises:
        MissingDependencyError: the ROS wheels are not installed.
    """
    msg = _module("sensor_msgs.msg").Imu()
    _set_header(msg.header, frame_id, stamp_s)
    q = msg.orientation
    q.x, q.y, q.z, q.w = quaternion_from_euler(attitude.roll_rad, attitude.pitch_rad, 0.0)
    msg.orientation_covariance = np.diag([0.0, 0.0, yaw_variance]).ravel()
    msg.angular_velocity_covariance = np.array([-1.0] + [0.0] * 8)
    msg.linear_acceleration_covariance = np.array([-1.0] + [0.0] * 8)
    return msg


def imu_to_attitude(msg: Imu) -> Attitude:
    """The pitch and roll of a ``sensor_msgs/Imu``'s orientation (whatever its yaw).

    Args:
        msg: the IMU message.

    Returns:
        The attitude.

    Raises:
        ValueError: an IMU that reports no orientation (its covariance -1 first), or a zero quaternion.
    """
    if float(msg.orientation_covariance[0]) == -1.0:
        raise ValueError("the IMU message says it has no orientation (orientation_covariance[0] is -1)")
    q = msg.orientation
    roll, pitch, _ = euler_from_quaternion(q.x, q.y, q.z, q.w)
    return Attitude(pitch_rad=pitch, roll_rad=roll)
