"""The one robot interface the plan controller drives: the simulated :class:`~planlearn.gait.robots.robot.Robot` (the
:class:`~planlearn.gait.robots.robot.Biped`) and the Dynamixel backend (``planlearn.hardware.dynamixel.DynamixelRobot``)
both have these methods, so :class:`~planlearn.gait.learning.controller.PlanController` does not know which it drives.

It is the simulated robot's control surface, written down: goals and moving speeds by joint name, one control period
per ``tick()``, the present positions and foot-pad forces, the trial's start (``reset``) and outcome (``progress``,
``fallen``). ``failure()`` is the simulator's "physics can no longer be trusted"; on the robot it is always ``None``
because a robot fault raises (``planlearn.hardware.faults``) after torque is off.

It lives here, in ``gait``, because the controller needs it and ``gait`` imports nothing above it; the hardware
package (above ``gait``) re-exports it as ``planlearn.hardware.interface.RobotInterface``.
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
        """Each foot's force in N, the sum of its sensors, in the description's order of feet: (left, right) for a
        biped (``Biped.foot_forces`` and the Dynamixel robot's are typed as that pair), four for the quadruped."""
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
