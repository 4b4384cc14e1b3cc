"""The topics a planlearn rover speaks on, their types and quality of service, and how a node starts and stops.

Names are relative, so a namespace (``--namespace rover1``) moves them all, except ``/clock``, which ROS reads from
the root. Sensor and command topics are *reliable* with a small history: a lockstep run must lose no message, and a
robot's driver that publishes best-effort is still heard (a reliable subscription to a best-effort publisher is the
one combination ROS refuses, so a driver of that kind needs ``--best-effort``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from planlearn.errors import MissingDependencyError

STATUS_HISTORY = 2000  # statuses are latched this deep: a watcher that joins late still hears the whole run


@dataclass(frozen=True)
class Topics:
    """The topic names (relative: under the node's namespace)."""

    points: str = "points"
    """``sensor_msgs/PointCloud2``: the range frame (planlearn's organised layout in ``base_link``, or a depth
    camera's cloud, placed on the chassis with its mount)."""
    odometry: str = "odom"
    """``nav_msgs/Odometry``: the chassis pose in the field's frame and its twist."""
    imu: str = "imu"
    """``sensor_msgs/Imu``: the chassis attitude."""
    joints: str = "joint_states"
    """``sensor_msgs/JointState``: the wheels (optional on a robot)."""
    cmd_vel: str = "cmd_vel"
    """``geometry_msgs/Twist`` (or ``TwistStamped``): the body velocity command."""
    estop: str = "estop"
    """``std_msgs/Bool``: True holds the rover still."""
    status: str = "planlearn/status"
    """``std_msgs/String``, JSON: the drive node's decisions and stop reasons."""
    map: str = "planlearn/map"
    """``sensor_msgs/PointCloud2``: the rover's map, its known cells."""
    sim_status: str = "planlearn/sim/status"
    """``std_msgs/String``, JSON: the simulator's run (actions, pose, outcome)."""
    sim_state: str = "planlearn/sim/state"
    """``std_msgs/Float64MultiArray``: the simulator's physics state (lockstep runs that must equal one process)."""
    clock: str = "/clock"
    """``rosgraph_msgs/Clock``: sim time."""

    def types(self, stamped_cmd: bool) -> list[tuple[str, str]]:
        """Every topic with its type, as a recorder subscribes to them.

        Args:
            stamped_cmd: ``cmd_vel`` is a ``TwistStamped``.

        Returns:
            ``(name, "pkg/msg/Type")`` pairs."""
        return [
            (self.points, "sensor_msgs/msg/PointCloud2"), (self.odometry, "nav_msgs/msg/Odometry"),
            (self.imu, "sensor_msgs/msg/Imu"), (self.joints, "sensor_msgs/msg/JointState"),
            (self.cmd_vel, "geometry_msgs/msg/TwistStamped" if stamped_cmd else "geometry_msgs/msg/Twist"),
            (self.estop, "std_msgs/msg/Bool"), (self.status, "std_msgs/msg/String"),
            (self.map, "sensor_msgs/msg/PointCloud2"), (self.sim_status, "std_msgs/msg/String"),
            (self.sim_state, "std_msgs/msg/Float64MultiArray"), (self.clock, "rosgraph_msgs/msg/Clock"),
        ]  # fmt: skip


def reliable(depth: int = 10, latched: bool = False) -> Any:
    """A reliable QoS profile keeping the last ``depth`` messages (``latched``: late joiners get the last one)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    durability = DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                      durability=durability)  # fmt: skip


def best_effort(depth: int = 10) -> Any:
    """A best-effort QoS profile (for a robot's sensor drivers that publish so)."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT)


@contextmanager
def ros_context(domain_id: int | None = None) -> Iterator[Any]:
    """An rclpy context for one command, without rclpy's own signal handlers (planlearn's end the command, so that
    every node publishes its last zero command before it goes); shut down on the way out.

    Args:
        domain_id: the ROS domain (None: ``ROS_DOMAIN_ID``, or 0).

    Yields:
        The context, for ``Node(..., context=ctx)`` and executors.

    Raises:
        MissingDependencyError: the ROS wheels are not installed.
    """
    try:
        import rclpy
        from rclpy.context import Context
        from rclpy.signals import SignalHandlerOptions
    except ImportError:
        raise MissingDependencyError("ROS 2 nodes need the ROS wheels: pip install 'planlearn[ros]'") from None
    context = Context()
    rclpy.init(context=context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        if context.ok():
            context.try_shutdown()


def domain_from_environment() -> int | None:
    """``ROS_DOMAIN_ID`` as a number, None when unset; a bad value is refused with one line."""
    raw = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not raw:
        return None
    if not raw.isdigit() or not 0 <= int(raw) <= 232:
        raise ValueError(f"ROS_DOMAIN_ID must be a whole number 0–232, got {raw!r}")
    return int(raw)
