"""The one robot interface the plan controller drives: the simulated :class:`~planlearn.gait.robot.Biped` and the
Dynamixel backend (:class:`~planlearn.hardware.dynamixel.DynamixelRobot`) both have these methods.

It is :class:`planlearn.gait.robot.Biped`'s control surface, written down: goals and moving speeds by joint name,
one control period per ``tick()``, the present positions and foot-pad forces, the trial's start (``reset``) and
outcome (``progress``, ``fallen``). ``failure()`` is the simulator's "physics can no longer be trusted"; on the robot
it is always ``None`` because a robot fault raises (:mod:`planlearn.hardware.faults`) after torque is off.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol, runtime_checkable


class SpeedCeiling(Protocol):
    @property
    def max_speed(self) -> float:
        """rad/s: the fastest moving speed a command may ask for."""
        ...


@runtime_checkable
class RobotInterface(Protocol):
    @property
    def config(self) -> SpeedCeiling: ...

    @property
    def time(self) -> float:
        """s since the trial's ``reset``: control periods elapsed times the period."""
        ...

    def reset(self) -> None:
        """Stand still in the standing pose, ready for a trial; ``time`` and ``progress`` start again at 0."""

    def command(self, targets: Mapping[str, float], speeds: Mapping[str, float] | None = None) -> None:
        """Joint goals (rad, clamped to each joint's limits) and moving speeds (rad/s, clamped to ``max_speed``);
        non-finite values and non-positive speeds are refused with a ``ValueError``."""

    def tick(self) -> None:
        """One control period: the goals go out, the servos move, the readings come back."""

    def binds(self, quantity: str) -> bool:
        """Does the robot's binding realise this joint quantity?"""
        ...

    def quantity_targets(self, values: Mapping[str, float]) -> dict[str, float]:
        """Joint goals that realise domain quantities (``theta(Hip.x, Left)`` …) through the quantity binding."""
        ...

    def joint_angles(self) -> dict[str, float]: ...

    def setpoints(self) -> dict[str, float]:
        """Where each servo's moving-speed ramp is now (rad)."""
        ...

    def ramp_ticks(self, joints: tuple[str, ...]) -> int:
        """A lower bound on the ticks before the named ramps can have reached their goals."""
        ...

    def at_targets(self, tol: float = 0.05, joints: tuple[str, ...] | None = None) -> bool: ...

    def foot_forces(self) -> tuple[float, ...]:
        """Each foot's force in N, the sum of its sensors: (left, right) for the biped."""
        ...

    def sensor_values(self) -> dict[str, float]:
        """The domain's sensor quantities as read now: ``{"Force(Left)": N, ...}``."""
        ...

    def corner_forces(self, side: str) -> dict[str, float]: ...

    def progress(self) -> float:
        """Distance walked since ``reset``, m (on the robot: from a live tracker, 0 without one)."""
        ...

    def fallen(self) -> bool: ...

    def failure(self) -> str | None: ...


@runtime_checkable
class HardwareRobot(RobotInterface, Protocol):
    """What a physical robot adds: switching torque off, and closing the port."""

    def torque_off(self) -> None: ...

    def close(self) -> None: ...
