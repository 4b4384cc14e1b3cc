"""The robot interface on the hardware side: :class:`RobotInterface` (the plan controller's, defined in
:mod:`planlearn.gait.robots.interface` because the controller below needs it; the simulated biped and
:class:`~planlearn.hardware.dynamixel.DynamixelRobot` both have it) and :class:`HardwareRobot`, what a physical
robot adds: switching torque off and closing its port.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from planlearn.gait.robots.interface import RobotInterface, SpeedCeiling

__all__ = ["HardwareRobot", "RobotInterface", "SpeedCeiling"]


@runtime_checkable
class HardwareRobot(RobotInterface, Protocol):
    """What a physical robot adds: switching torque off, and closing the port."""

    def torque_off(self) -> None:
        """Make every servo limp, now."""
        ...

    def close(self) -> None:
        """Switch torque off and close the port."""
        ...
