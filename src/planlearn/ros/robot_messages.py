"""What a rover's sensors say as the ROS 2 messages a robot publishes, and back (:class:`~planlearn.ros.sensed.Sensed`).

- the range frame as an *organised* ``sensor_msgs/PointCloud2``: one point per pixel, rows and columns as the
  imager's, fields ``x``, ``y``, ``z`` (the return in ``base_link``) and ``range`` (along the ray), float64, NaN where
  a pixel has no return — the layout a depth camera driver publishes, which keeps the image the tree's features read;
- the chassis pose and velocity as ``nav_msgs/Odometry`` (``odom`` → ``base_link``, a 3-D orientation, the twist in
  ``base_link``);
- the wheels as ``sensor_msgs/JointState``; the chassis attitude as ``sensor_msgs/Imu``;
- the run's status as ``std_msgs/String`` holding a JSON object, and sim time as ``rosgraph_msgs/Clock``;
- the rover's map as a ``sensor_msgs/PointCloud2`` of its known cells (x, y, height), for RViz or Foxglove.

Every conversion is pure, as in :mod:`planlearn.ros.messages`, whose header and module helpers it shares.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import numpy as np

from planlearn.formats import JsonObject
from planlearn.ros.messages import _module, _set_header, _set_stamp, stamp_seconds
from planlearn.ros.sensed import Sensed
from planlearn.terrain.world.mapping import TerrainMap
from planlearn.terrain.world.sensors import RangeImage

if TYPE_CHECKING:
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState, PointCloud2
    from std_msgs.msg import String

_FLOAT64 = 8  # sensor_msgs/PointField's FLOAT64 datatype code
_FRAME_FIELDS = ("x", "y", "z", "range")


def _cloud(fields: tuple[str, ...], table: np.ndarray, frame_id: str, stamp_s: float, dense: bool) -> PointCloud2:
    """A float64 little-endian cloud of ``table`` (height, width, len(fields))."""
    msgs = _module("sensor_msgs.msg")
    msg = msgs.PointCloud2()
    _set_header(msg.header, frame_id, stamp_s)
    msg.height, msg.width = int(table.shape[0]), int(table.shape[1])
    msg.fields = [msgs.PointField(name=n, offset=8 * i, datatype=_FLOAT64, count=1) for i, n in enumerate(fields)]
    msg.is_bigendian, msg.point_step, msg.is_dense = False, 8 * len(fields), dense
    msg.row_step = msg.point_step * msg.width
    msg.data = np.ascontiguousarray(table, dtype="<f8").tobytes()
    return msg


# ---- the range frame ↔ an organised PointCloud2 ----------------------------------------------------------------------
def frame_to_cloud(frame: RangeImage, stamp_s: float, frame_id: str = "base_link") -> PointCloud2:
    """An organised ``sensor_msgs/PointCloud2`` of a range frame (see the module's docstring).

    Args:
        frame: the frame, its points in the chassis frame.
        stamp_s: when it was taken (seconds).
        frame_id: the chassis frame's name.

    Returns:
        The cloud, bit for bit the frame's values.
    """
    height, width = frame.range_m.shape
    table = np.full((height, width, 4), np.nan)
    table[frame.valid, :3] = frame.points_m  # points_m is the valid pixels in row-major order
    table[..., 3] = frame.range_m
    return _cloud(_FRAME_FIELDS, table, frame_id, stamp_s, dense=bool(frame.valid.all()))


def cloud_to_frame(msg: PointCloud2, origin_m: np.ndarray | None) -> RangeImage:
    """The range frame of an organised cloud :func:`frame_to_cloud` wrote.

    Args:
        msg: the cloud.
        origin_m: where the imager sits in the chassis frame (the rays' origin; the rover file's mount).

    Returns:
        The frame.

    Raises:
        ValueError: a cloud without float64 x, y, z and range fields in that layout.
    """
    names = tuple(f.name for f in msg.fields)
    layout = [(f.datatype, f.offset, f.count) for f in msg.fields]
    if names != _FRAME_FIELDS or layout != [(_FLOAT64, 8 * i, 1) for i in range(4)] or msg.point_step != 32:
        raise ValueError(f"a range frame's cloud has float64 fields x, y, z, range; got {', '.join(names)}")
    height, width = int(msg.height), int(msg.width)
    data = bytes(msg.data)
    if len(data) != 32 * height * width or int(msg.row_step) != 32 * width:
        raise ValueError(f"the cloud's data ({len(data)} bytes) does not hold its {height} × {width} points")
    table = np.frombuffer(data, dtype=">f8" if msg.is_bigendian else "<f8").reshape(height, width, 4)
    valid = np.isfinite(table[..., 3])
    origin = None if origin_m is None else np.array(origin_m, dtype=np.float64)
    return RangeImage(table[..., 3].copy(), table[valid, :3].copy(), valid, origin)


# ---- the chassis ↔ Odometry, JointState, Imu ------------------------------------------------------------------------
def sensed_to_odometry(sensed: Sensed, frame_id: str = "odom", child_frame_id: str = "base_link") -> Odometry:
    """A ``nav_msgs/Odometry`` of the sensed chassis: position, 3-D orientation, twist in ``child_frame_id``.

    Args:
        sensed: the readings.
        frame_id: the field's frame.
        child_frame_id: the chassis frame.

    Returns:
        The message.
    """
    msg = _module("nav_msgs.msg").Odometry()
    _set_header(msg.header, frame_id, sensed.stamp_s)
    msg.child_frame_id = child_frame_id
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = sensed.position_m
    q.w, q.x, q.y, q.z = sensed.orientation_wxyz
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z = sensed.linear_mps
    ang.x, ang.y, ang.z = sensed.angular_radps
    return msg


def sensed_to_joints(sensed: Sensed) -> JointState:
    """A ``sensor_msgs/JointState`` of the wheels (position and velocity; no effort).

    Args:
        sensed: the readings.

    Returns:
        The message, stamped as the readings.
    """
    msg = _module("sensor_msgs.msg").JointState()
    _set_header(msg.header, "", sensed.stamp_s)
    msg.name = list(sensed.wheel_angle_rad)
    msg.position = [float(sensed.wheel_angle_rad[n]) for n in msg.name]
    msg.velocity = [float(sensed.wheel_speed_radps.get(n, 0.0)) for n in msg.name]
    return msg


def sensed_to_imu(sensed: Sensed, frame_id: str = "base_link") -> Imu:
    """A ``sensor_msgs/Imu`` of the chassis orientation and angular velocity (no acceleration: covariance -1).

    Args:
        sensed: the readings.
        frame_id: the frame the IMU reports in.

    Returns:
        The message.
    """
    msg = _module("sensor_msgs.msg").Imu()
    _set_header(msg.header, frame_id, sensed.stamp_s)
    q, w = msg.orientation, msg.angular_velocity
    q.w, q.x, q.y, q.z = sensed.orientation_wxyz
    w.x, w.y, w.z = sensed.angular_radps
    msg.linear_acceleration_covariance = np.array([-1.0] + [0.0] * 8)
    return msg


def is_frame_cloud(msg: PointCloud2) -> bool:
    """Whether a cloud is in :func:`frame_to_cloud`'s layout (a planlearn simulator's), else a robot driver's."""
    return tuple(f.name for f in msg.fields) == _FRAME_FIELDS


def messages_to_sensed(odometry: Odometry, cloud: PointCloud2, origin_m: np.ndarray | None,
                       joints: JointState | None = None) -> Sensed:  # fmt: skip
    """The readings a decision is made from, out of the robot's messages.

    Args:
        odometry: the chassis pose and twist (its stamp is the readings').
        cloud: the range frame (:func:`frame_to_cloud`'s layout).
        origin_m: the imager's mount in the chassis frame.
        joints: the wheel joints, if the robot publishes them.

    Returns:
        The readings.

    Raises:
        ValueError: a cloud in another layout, or joint names and values of different lengths.
    """
    return odometry_to_sensed(odometry, cloud_to_frame(cloud, origin_m), joints)


def odometry_to_sensed(odometry: Odometry, frame: RangeImage, joints: JointState | None = None) -> Sensed:
    """The readings a decision is made from: the odometry and wheels' messages, and a range frame however it was
    made (:func:`cloud_to_frame`, or a camera's cloud resampled by :func:`~planlearn.ros.depth.camera_cloud_to_frame`).

    Args:
        odometry: the chassis pose and twist (its stamp is the readings').
        frame: the range frame.
        joints: the wheel joints, if the robot publishes them.

    Returns:
        The readings.

    Raises:
        ValueError: joint names and values of different lengths.
    """
    p, q = odometry.pose.pose.position, odometry.pose.pose.orientation
    lin, ang = odometry.twist.twist.linear, odometry.twist.twist.angular
    angles: dict[str, float] = {}
    speeds: dict[str, float] = {}
    if joints is not None:
        if len(joints.position) != len(joints.name) or len(joints.velocity) not in (0, len(joints.name)):
            raise ValueError("a JointState's names, positions and velocities differ in length")
        angles = {str(n): float(v) for n, v in zip(joints.name, joints.position, strict=True)}
        speeds = {str(n): float(v) for n, v in zip(joints.name, joints.velocity, strict=False)}
    return Sensed(
        stamp_s=stamp_seconds(odometry),
        position_m=(float(p.x), float(p.y), float(p.z)),
        orientation_wxyz=(float(q.w), float(q.x), float(q.y), float(q.z)),
        linear_mps=(float(lin.x), float(lin.y), float(lin.z)),
        angular_radps=(float(ang.x), float(ang.y), float(ang.z)),
        frame=frame,
        wheel_angle_rad=angles,
        wheel_speed_radps=speeds,
    )


# ---- status, clock, map -----------------------------------------------------------------------------------------
def status_message(status: JsonObject) -> String:
    """A ``std_msgs/String`` holding a status object as JSON.

    Args:
        status: the status (JSON values).

    Returns:
        The message.
    """
    msg = _module("std_msgs.msg").String()
    msg.data = json.dumps(status, separators=(",", ":"))
    return msg


def status_of(msg: String) -> JsonObject | None:
    """The status object a ``std_msgs/String`` holds; None when it holds no JSON object."""
    try:
        value: Any = json.loads(msg.data)
    except ValueError:
        return None
    return value if isinstance(value, dict) else None


def clock_message(stamp_s: float) -> Clock:
    """A ``rosgraph_msgs/Clock`` of sim time ``stamp_s`` (seconds)."""
    msg = _module("rosgraph_msgs.msg").Clock()
    _set_stamp(msg.clock, stamp_s)
    return msg


def map_to_cloud(tmap: TerrainMap, stamp_s: float, frame_id: str = "odom") -> PointCloud2:
    """The known cells of the rover's map as a ``sensor_msgs/PointCloud2``: each cell's centre at its height.

    Args:
        tmap: the map.
        stamp_s: when.
        frame_id: the field's frame.

    Returns:
        One row of (x, y, z) float64 points, dense.
    """
    fp = tmap.footprint
    rows, cols = np.nonzero(np.isfinite(tmap.heights_m))
    x = (rows + 0.5) * fp.post_width_m
    y = (cols + 0.5) * fp.post_width_m - fp.width_m / 2
    table = np.column_stack([x, y, tmap.heights_m[rows, cols]]).reshape(1, -1, 3)
    return _cloud(("x", "y", "z"), table, frame_id, stamp_s, dense=True)
