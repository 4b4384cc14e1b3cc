"""What may reach the servos, and what ends a trial.

Goals are **clamped** to each joint's ``[min_rad, max_rad]`` and speeds to ``[one register unit, max_speed_rad_s]``:
the simulated biped clips its goals to the joint range the same way, so a parameter vector means the same gait on
both (a learner's step just past a bound must not crash the robot's trial while the simulator's runs). Values that
no clamp can make meaningful — NaN, infinities, speeds at or below zero — are **refused**: nothing is written and the
trial ends with torque off (:class:`~planlearn.hardware.faults.UnsafeCommand`). After clamping, every register value
is checked again against the raw bounds of the limits right where the packet's bytes are made, so no path around
:class:`CommandFilter` can write outside them.

:class:`TorqueGuard` wraps every bus exchange of a trial: whatever escapes it (Ctrl-C, a time-out, an error bit, a
bug) first switches torque off, retrying through the repeated ``KeyboardInterrupt`` of ``cli.interrupts``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import TracebackType

from planlearn.hardware import protocol as p
from planlearn.hardware.faults import TORQUE_OFF, RobotFault, RobotInterrupted, ServoFault, UnsafeCommand
from planlearn.hardware.robot_file import JointConfig, RobotFile, SafetyConfig


class CommandFilter:
    """Joint goals and speeds → register values inside the robot file's limits, or a refusal."""

    def __init__(self, robot: RobotFile) -> None:
        self._joints = {j.name: j for j in robot.joints}
        self.max_speed_rad_s = robot.safety.max_speed_rad_s
        self.min_speed_rad_s = p.SPEED_UNIT_RAD_S  # the register's smallest speed (0 would mean "no limit")
        # rounding is monotonic, so the raw value of any goal inside the limits lies between theirs
        self._raw_bounds = {j.name: j.raw_bounds() for j in robot.joints}
        self._max_speed_raw = p.speed_to_raw(self.max_speed_rad_s)

    def joint(self, name: str) -> JointConfig:
        try:
            return self._joints[name]
        except KeyError:
            raise KeyError(f"no servo joint {name!r}; known: {list(self._joints)}") from None

    def goal(self, name: str, value_rad: float) -> float:
        """The goal clamped to the joint's limits; a non-finite goal is refused."""
        j = self.joint(name)
        value = _finite(value_rad, f"joint {name!r}: goal {value_rad!r} rad")
        return min(max(value, j.min_rad), j.max_rad)

    def speed(self, name: str, value_rad_s: float) -> float:
        """The moving speed clamped to the servo range; a non-finite or non-positive speed is refused."""
        value = _finite(value_rad_s, f"joint {name!r}: speed {value_rad_s!r} rad/s")
        if value <= 0:
            raise UnsafeCommand(f"joint {name!r}: speed {value_rad_s!r} rad/s is not positive; nothing was sent")
        return min(max(value, self.min_speed_rad_s), self.max_speed_rad_s)

    def goal_raw(self, name: str, goal_rad: float) -> int:
        """The goal-position register value of an already clamped goal, checked against the limits' raw bounds."""
        raw = self.joint(name).goal_raw(goal_rad)
        lo, hi = self._raw_bounds[name]
        if not lo <= raw <= hi:  # unreachable through goal(); a guard for any other caller
            raise UnsafeCommand(f"joint {name!r}: goal position {raw} is outside its limits' {lo} … {hi}")
        return raw

    def speed_raw(self, speed_rad_s: float) -> int:
        raw = p.speed_to_raw(min(max(speed_rad_s, self.min_speed_rad_s), self.max_speed_rad_s))
        if not 1 <= raw <= self._max_speed_raw:
            raise UnsafeCommand(f"moving speed {raw} is outside 1 … {self._max_speed_raw}")
        return raw

    def row(self, name: str, goal_rad: float, speed_rad_s: float) -> bytes:
        """The four sync-write bytes (goal position, moving speed) of one joint."""
        return p.word(self.goal_raw(name, self.goal(name, goal_rad))) + p.word(self.speed_raw(speed_rad_s))


def _finite(value: float, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise UnsafeCommand(f"{what} is not a number; nothing was sent") from None
    if not math.isfinite(v):
        raise UnsafeCommand(f"{what} is not finite; nothing was sent")
    return v


def torque_limit_raw(safety: SafetyConfig) -> int:
    return max(0, min(p.TORQUE_MAX_RAW, round(safety.torque_limit * p.TORQUE_MAX_RAW)))


def check_error(error: int, servo_id: int, who: str) -> None:
    """A status packet's error byte: any bit set ends the trial (the checksum bit is the bus's: retried first)."""
    if error:
        raise ServoFault(f"servo {servo_id} ({who}) reports {p.describe_error(error)}", servo_id, error)


def check_health(safety: SafetyConfig, servo_id: int, who: str, voltage_v: float, temperature_c: float) -> None:
    """The robot file's temperature and voltage limits, tighter than the servo's own shutdown."""
    if temperature_c > safety.max_temperature_c:
        raise ServoFault(f"servo {servo_id} ({who}) is at {temperature_c:.0f} °C, above max_temperature_c "
                         f"{safety.max_temperature_c:g}; let it cool", servo_id)  # fmt: skip
    if voltage_v < safety.min_voltage_v:
        raise ServoFault(f"servo {servo_id} ({who}) sees {voltage_v:.1f} V, below min_voltage_v "
                         f"{safety.min_voltage_v:g}; charge the battery", servo_id)  # fmt: skip


class FallMonitor:
    """Both pads below ``fall_force_n`` for ``fall_time_s`` of control ticks is a fall (the harness holds the robot
    up, or it lies on the floor): the robot has no attitude sensor, so the pads are what it knows."""

    def __init__(self, safety: SafetyConfig, period_s: float) -> None:
        self.threshold_n = safety.fall_force_n
        self.ticks_needed = max(1, math.ceil(safety.fall_time_s / period_s - 1e-9))
        self.unloaded_ticks = 0

    def reset(self) -> None:
        self.unloaded_ticks = 0

    def update(self, left_n: float, right_n: float) -> bool:
        unloaded = left_n < self.threshold_n and right_n < self.threshold_n
        self.unloaded_ticks = self.unloaded_ticks + 1 if unloaded else 0
        return self.fallen

    @property
    def fallen(self) -> bool:
        return self.unloaded_ticks >= self.ticks_needed


_TORQUE_OFF_TRIES = 5


def force_torque_off(torque_off: Callable[[], None]) -> str | None:
    """Switch torque off, retrying through repeated interrupts and bus errors; ``None`` once done, else why not."""
    last = "not tried"
    for _ in range(_TORQUE_OFF_TRIES):
        try:
            torque_off()
            return None
        except KeyboardInterrupt:  # cli.interrupts repeats Ctrl-C every 0.1 s until the command has seen it
            last = "interrupted"
        except Exception as exc:
            last = f"{type(exc).__name__}: {exc}"
    return last


class TorqueGuard:
    """``with guard:`` around a trial's bus exchanges: anything escaping turns torque off first, then goes on with
    the message saying so. Ctrl-C becomes :class:`RobotInterrupted` (still a ``KeyboardInterrupt``)."""

    def __init__(self, torque_off: Callable[[], None]) -> None:
        self._torque_off = torque_off

    def __enter__(self) -> TorqueGuard:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc is None or isinstance(exc, RobotInterrupted):  # nothing escaped, or an inner guard has done it
            return
        if isinstance(exc, RobotFault) and exc.message.endswith(TORQUE_OFF):
            return
        failed = force_torque_off(self._torque_off)
        state = TORQUE_OFF if failed is None else f"torque off could not be confirmed ({failed}): cut the servo power"
        if isinstance(exc, KeyboardInterrupt):
            raise RobotInterrupted(f"interrupted (Ctrl-C); {state}") from None
        if isinstance(exc, RobotFault):
            exc.message = f"{exc.message}; {state}"
            exc.args = (exc.message,)
        else:
            exc.add_note(state)
