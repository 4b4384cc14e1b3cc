"""The arithmetic beneath the rover's ROS messages, which needs no ROS: quaternions, the skid-steer's wheel speeds
and body velocity, and the full pose an odometry message carries.

Angles are ZYX Euler angles (REP 103: x forward, y left, z up; roll positive left side up, pitch positive nose
down, yaw positive to the left), as ``planlearn.terrain.world.sensors.euler_zyx`` reads them off MuJoCo's
quaternions; quaternions here are in ROS order ``(x, y, z, w)`` (MuJoCo's is ``(w, x, y, z)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planlearn.config import check_knobs, knob
from planlearn.terrain.world.rover import ACTION_NAMES, ACTIONS, RoverConfig

WHEEL_RADIUS_M = 0.10
"""The rover's wheel radius (metres): the ``wheel`` class's cylinder in ``terrain/world/models/rover.xml``."""
TRACK_WIDTH_M = 0.40
"""Between the left and right wheels' centres (metres): the wheel bodies sit at y = ±0.20 in ``rover.xml``."""
FULL_WHEEL_SPEED_RAD_S = RoverConfig().wheel_speed_rad_s
"""A wheel's speed at an action's full speed, 1.0 (radians per second): ``RoverConfig.wheel_speed_rad_s``."""


# ---- quaternions --------------------------------------------------------------------------------------------------
def quaternion_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> tuple[float, float, float, float]:
    """The unit quaternion of ZYX Euler angles (yaw about z, then pitch about y, then roll about x).

    Args:
        roll_rad: rotation about x (radians, positive left side up).
        pitch_rad: rotation about y (radians, positive nose down).
        yaw_rad: rotation about z (radians, positive to the left).

    Returns:
        ``(x, y, z, w)``, ROS's order.
    """
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cy, sy = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def euler_from_quaternion(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """ZYX Euler angles of a quaternion, the inverse of :func:`quaternion_from_euler`.

    Args:
        x: the quaternion's x component; it need not be of unit length (it is normalised first).
        y: its y component.
        z: its z component.
        w: its scalar component.

    Returns:
        ``(roll, pitch, yaw)`` in radians; pitch within ±π/2, roll and yaw within ±π.

    Raises:
        ValueError: a zero or non-finite quaternion, which is no rotation at all.
    """
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or norm == 0.0:
        raise ValueError(f"not a rotation: the quaternion ({x}, {y}, {z}, {w})")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    # clamped: rounding can carry |2(wy - zx)| a hair past 1 at pitch ±90°, outside asin's domain
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


# ---- the skid-steer: actions ↔ body velocity ---------------------------------------------------------------------
@dataclass(frozen=True)
class SkidSteer:
    """The rover's drive as a no-slip skid-steer: ``v = r(ωl + ωr)/2``, ``ω = r(ωr − ωl)/W``.

    The kinematic model is what a ``cmd_vel`` means; the simulated rover's tyres slip on the posts, so a spin turns
    slower in MuJoCo than ``ω`` says (the wheel speeds, not the body's motion, are what an action fixes).
    """

    wheel_radius_m: float = knob(WHEEL_RADIUS_M, above=0.0, high=2.0)
    """``r``: the wheels' radius (metres)."""
    track_width_m: float = knob(TRACK_WIDTH_M, above=0.0, high=10.0)
    """``W``: between the left and right wheels' centres (metres)."""
    full_speed_rad_s: float = knob(FULL_WHEEL_SPEED_RAD_S, above=0.0, high=200.0)
    """A wheel's speed at an action's full speed, 1.0 (radians per second)."""

    def __post_init__(self) -> None:
        check_knobs(self)

    def body_velocity(self, left: float, right: float) -> tuple[float, float]:
        """The body's velocity when the wheels turn at fractions ``left`` and ``right`` of full speed.

        Args:
            left: the left wheels' speed, a fraction of full speed (positive drives forward).
            right: the right wheels' speed, likewise.

        Returns:
            ``(v, ω)``: forward speed (m/s) and turn rate (rad/s, positive to the left).
        """
        wl, wr = left * self.full_speed_rad_s, right * self.full_speed_rad_s
        r = self.wheel_radius_m
        return r * (wl + wr) / 2, r * (wr - wl) / self.track_width_m

    def wheel_fractions(self, linear_m_s: float, angular_rad_s: float) -> tuple[float, float]:
        """The wheel speeds that drive the body at ``(v, ω)``, the inverse of :meth:`body_velocity`.

        Args:
            linear_m_s: forward speed (m/s).
            angular_rad_s: turn rate (rad/s, positive to the left).

        Returns:
            ``(left, right)`` as fractions of full speed, not clipped to ±1.
        """
        half_turn = angular_rad_s * self.track_width_m / 2
        scale = self.wheel_radius_m * self.full_speed_rad_s
        return (linear_m_s - half_turn) / scale, (linear_m_s + half_turn) / scale


ROVER_DRIVE = SkidSteer()
"""The simulated rover's drive: ``rover.xml``'s wheels at ``RoverConfig``'s full speed."""


def _action_name(action: int | str) -> str:
    if isinstance(action, str):
        if action not in ACTIONS:
            raise ValueError(f"no action {action!r}: the actions are {', '.join(ACTION_NAMES)}")
        return action
    if not 0 <= action < len(ACTION_NAMES):
        raise ValueError(f"no action number {action}: the actions are numbered 0 to {len(ACTION_NAMES) - 1}")
    return ACTION_NAMES[action]


def action_velocity(action: int | str, drive: SkidSteer = ROVER_DRIVE) -> tuple[float, float]:
    """The body velocity one of the eight actions commands.

    Args:
        action: the action's name (``"forward"``) or its index in ``ACTION_NAMES``, as ``Rover.apply`` takes it.
        drive: the skid-steer's wheel radius, track width and full wheel speed.

    Returns:
        ``(v, ω)``: forward speed (m/s) and turn rate (rad/s, positive to the left).

    Raises:
        ValueError: no such action.
    """
    act = ACTIONS[_action_name(action)]
    return drive.body_velocity(act.left, act.right)


def nearest_action(
    linear_m_s: float, angular_rad_s: float, drive: SkidSteer = ROVER_DRIVE, stop_below: float = 0.05
) -> str | None:
    """The action whose wheel speeds point the way those of a body velocity do, or None for a stop.

    In the plane of the wheel speeds (left, right) the eight actions lie 45° apart around the square [-1, 1]², and
    the nearest is the one nearest in angle: an action drives at one speed only, so a slow command must pick by
    direction (plain distance would send a slow reverse, (-⅓, -⅓), to ``back-left`` at (0, -1) rather than to
    ``back`` at (-1, -1)). An action's own velocity maps back to it; ties go to the first in ``ACTION_NAMES``.

    Args:
        linear_m_s: forward speed (m/s).
        angular_rad_s: turn rate (rad/s, positive to the left).
        drive: the skid-steer's wheel radius, track width and full wheel speed.
        stop_below: wheel speeds both within this fraction of full speed are a stop, which no action is.

    Returns:
        The action's name, or None when the velocity asks the rover to stand still.

    Raises:
        ValueError: a velocity that is not finite.
    """
    if not (math.isfinite(linear_m_s) and math.isfinite(angular_rad_s)):
        raise ValueError(f"not a velocity: linear {linear_m_s}, angular {angular_rad_s}")
    left, right = drive.wheel_fractions(linear_m_s, angular_rad_s)
    if max(abs(left), abs(right)) < stop_below:
        return None
    heading = math.atan2(right, left)

    def turn_from(name: str) -> float:
        gap = math.atan2(ACTIONS[name].right, ACTIONS[name].left) - heading
        return abs(math.remainder(gap, math.tau))  # the short way round: -170° and 170° are 20° apart

    return min(ACTION_NAMES, key=turn_from)


# ---- the full pose -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RoverPose:
    """The chassis's full pose in the odometry frame: position (metres) and ZYX Euler angles (radians).

    ``planlearn.terrain.world.rover.Pose`` is the tracker's planar part (x, y, yaw) and ``Attitude`` the IMU's
    (pitch, roll); this is both, plus height, as ``nav_msgs/Odometry`` carries them.
    """

    x_m: float
    y_m: float
    z_m: float
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
