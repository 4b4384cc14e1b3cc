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
    """What the plan controller drives: the simulated robot and the real one both have these members.

    Angles are radians, speeds radians per second, forces newtons, distances metres; joints are named as in the
    robot's description.
    """

    @property
    def config(self) -> SpeedCeiling:
        """The robot's settings; the controller reads ``max_speed``, the fastest moving speed (rad/s)."""
        ...

    @property
    def time(self) -> float:
        """s since the trial's ``reset``: control periods elapsed times the period."""
        ...

    def reset(self) -> None:
        """Stand still in the standing pose, ready for a trial; ``time`` and ``progress`` start again at 0."""

    def command(self, targets: Mapping[str, float], speeds: Mapping[str, float] | None = None) -> None:
        """Set joint goals and moving speeds, sent at the next ``tick``.

        Args:
            targets: goals by joint name (rad, clamped to each joint's limits).
            speeds: moving speeds by joint name (rad/s, clamped to ``max_speed``); a joint left out moves at
                ``max_speed``.

        Raises:
            ValueError: a non-finite value or a non-positive speed.
        """

    def tick(self) -> None:
        """One control period: the goals go out, the servos move, the readings come back."""

    def binds(self, quantity: str) -> bool:
        """Whether the robot's binding realises a joint quantity.

        Args:
            quantity: a domain quantity (``theta(Hip.x, Left)``).

        Returns:
            True when commanding it moves joints of this robot.
        """
        ...

    def quantity_targets(self, values: Mapping[str, float]) -> dict[str, float]:
        """Joint goals that realise domain quantities, through the description's binding.

        Args:
            values: quantity values by name (``theta(Hip.x, Left)`` …, rad).

        Returns:
            Goals by joint name (rad).
        """
        ...

    def joint_angles(self) -> dict[str, float]:
        """The joints' measured positions.

        Returns:
            Angles by joint name (rad).
        """
        ...

    def setpoints(self) -> dict[str, float]:
        """Where each servo's moving-speed ramp is now.

        Returns:
            Setpoints by joint name (rad).
        """
        ...

    def ramp_ticks(self, joints: tuple[str, ...]) -> int:
        """A lower bound on the ticks before the named ramps can have reached their goals.

        Args:
            joints: the joints' names.

        Returns:
            The number of ticks.
        """
        ...

    def at_targets(self, tol: float = 0.05, joints: tuple[str, ...] | None = None) -> bool:
        """Whether the ramps have reached their goals and the measured angles are within ``tol`` of them.

        Args:
            tol: how near counts (rad); loaded joints rest a little off their goal.
            joints: the joints to check; None: all.

        Returns:
            True when every one is there.
        """
        ...

    def foot_forces(self) -> tuple[float, ...]:
        """Each foot's force, the sum of its sensors.

        Returns:
            Forces (N) in the description's order of feet: (left, right) for a biped (``Biped.foot_forces`` and the
            Dynamixel robot's are typed as that pair), four for the quadruped.
        """
        ...

    def sensor_values(self) -> dict[str, float]:
        """The domain's sensor quantities as read now.

        Returns:
            Values by quantity name: ``{"Force(Left)": N, ...}``.
        """
        ...

    def corner_forces(self, side: str) -> dict[str, float]:
        """A foot's sensors, each on its own.

        Args:
            side: the foot's name (``Left``).

        Returns:
            Forces (N) by sensor label (the biped's pad corners ``fl``, ``fr``, ``bl``, ``br``).
        """
        ...

    def progress(self) -> float:
        """How far the robot has walked since ``reset``.

        Returns:
            The distance (m; on the real robot from a live tracker, 0 without one).
        """
        ...

    def fallen(self) -> bool:
        """Whether the robot has fallen (its torso too low or too tilted).

        Returns:
            True once fallen: the trial ends.
        """
        ...

    def failure(self) -> str | None:
        """Why the physics can no longer be trusted, if so.

        Returns:
            The reason (the trial ends), or None; always None on the real robot, whose faults raise.
        """
        ...
