"""What keeps a real rover safe under a planlearn controller: the deadman between the controller and ``cmd_vel``.

The rover may move only while every input it decides from is fresh (each within ``stale_after_s`` of now), its
attitude is within the flip limit, no e-stop is held, and the node has not shut down. Otherwise the command is zero
— at once, on the tick the condition breaks — and :meth:`Deadman.stop_reason` says why, for the status topic. A
decision made from data older than the limit is refused the same way (:meth:`Deadman.may_decide`): the rover never
drives on what it saw too long ago.

Time is the caller's (a ROS clock's seconds, sim time under ``/clock``), so the logic is the same on the real rover,
in simulation and in tests.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from planlearn.config import check_knobs, knob

INPUTS = ("points", "odometry", "imu")  # what a decision is made from: the range image, the pose, the attitude
ZERO = (0.0, 0.0)  # (linear m/s, angular rad/s)


@dataclass(frozen=True)
class SafetyLimits:
    """When the rover must stand still.

    Raises:
        ValueError: a limit out of its range (the message names it).
    """

    stale_after_s: float = knob(0.5, above=0.0, high=5.0)
    """An input older than this stops the rover (seconds)."""
    flip_limit_rad: float = knob(math.radians(55), above=0.0, high=math.pi / 2)
    """A roll or pitch of this magnitude stops the rover (radians; the simulated rover's flip limit)."""
    inputs: tuple[str, ...] = field(default=INPUTS)
    """The inputs that must be fresh (a rover without an IMU leaves out ``imu``)."""

    def __post_init__(self) -> None:
        check_knobs(self)
        unknown = sorted(set(self.inputs) - set(INPUTS))
        if unknown or not self.inputs:
            raise ValueError(f"SafetyLimits.inputs must be some of {', '.join(INPUTS)}, got {list(self.inputs)}")


class Deadman:
    """The gate every velocity command passes; see the module's docstring.

    Args:
        limits: when the rover must stand still.

    Examples:
        >>> gate = Deadman(SafetyLimits(inputs=("points",)))
        >>> gate.heard("points", 10.0)
        >>> gate.attitude(0.05, -0.1)
        >>> gate.command((0.3, 0.0), now_s=10.2)
        (0.3, 0.0)
        >>> gate.command((0.3, 0.0), now_s=10.6), gate.stop_reason(10.6)
        ((0.0, 0.0), 'points is 0.60 s old (limit 0.5 s)')
    """

    def __init__(self, limits: SafetyLimits = SafetyLimits()) -> None:
        self.limits = limits
        self._last: dict[str, float] = {}
        self._attitude: tuple[float, float] | None = None
        self._estop = False
        self._shut_down = False

    def heard(self, name: str, stamp_s: float) -> None:
        """An input arrived.

        Args:
            name: which (one of ``INPUTS``).
            stamp_s: its header's time, not its arrival's: a late message is old (seconds).

        Raises:
            ValueError: no such input."""
        if name not in INPUTS:
            raise ValueError(f"no input {name!r}; known: {', '.join(INPUTS)}")
        if math.isfinite(stamp_s):
            self._last[name] = max(stamp_s, self._last.get(name, -math.inf))

    def attitude(self, roll_rad: float, pitch_rad: float) -> None:
        """The latest attitude (from the IMU, or the pose).

        Args:
            roll_rad: roll (radians, positive left side up).
            pitch_rad: pitch (radians, positive nose down)."""
        self._attitude = (roll_rad, pitch_rad)

    def estop(self, held: bool) -> None:
        """The e-stop topic's value.

        Args:
            held: True holds the rover still until it is released (False)."""
        self._estop = bool(held)

    def shut_down(self) -> None:
        """The node is stopping: zero from now on, whatever comes."""
        self._shut_down = True

    def stop_reason(self, now_s: float) -> str | None:
        """Why the rover must stand still now.

        Args:
            now_s: the time now (the same clock as the stamps).

        Returns:
            The reason, for the status topic; None when it may move."""
        if self._shut_down:
            return "shut down"
        if self._estop:
            return "e-stop"
        stale = self._first_stale(self._last, now_s)
        if stale is not None:
            name, age = stale
            return f"no {name} yet" if age is None else self._too_old(name, age)
        if self._attitude is None:
            return "no attitude yet"
        worst = max(abs(a) for a in self._attitude)
        if not worst < self.limits.flip_limit_rad:  # NaN too
            return f"tilted {math.degrees(worst):.0f}° (flip limit {math.degrees(self.limits.flip_limit_rad):.0f}°)"
        return None

    def may_decide(self, stamps: Mapping[str, float], now_s: float) -> str | None:
        """Why a decision from data of these stamps must not be acted on.

        Args:
            stamps: the stamps of the inputs the decision was made from, by input name.
            now_s: the time now.

        Returns:
            The reason; None when it may be acted on."""
        stale = self._first_stale(stamps, now_s)
        if stale is None:
            return None
        name, age = stale
        if age is None:
            return f"no {name} in the decision"
        return f"the decision's {self._too_old(name, age)}"

    def command(self, velocity: tuple[float, float], now_s: float) -> tuple[float, float]:
        """The command that may go out now.

        Args:
            velocity: ``(v, ω)`` the controller asks for (m/s, rad/s).
            now_s: the time now.

        Returns:
            ``velocity`` if the rover may move now (and it is finite), else zero."""
        if self.stop_reason(now_s) is not None or not all(math.isfinite(v) for v in velocity):
            return ZERO
        return (float(velocity[0]), float(velocity[1]))

    def _first_stale(self, stamps: Mapping[str, float], now_s: float) -> tuple[str, float | None] | None:
        """The first of the limits' inputs with no stamp (its age None) or one older than the limit, and its age."""
        for name in self.limits.inputs:
            stamp = stamps.get(name)
            if stamp is None:
                return name, None
            age = now_s - stamp
            if not age <= self.limits.stale_after_s:
                return name, age
        return None

    def _too_old(self, name: str, age: float) -> str:
        return f"{name} is {age:.2f} s old (limit {self.limits.stale_after_s:g} s)"
