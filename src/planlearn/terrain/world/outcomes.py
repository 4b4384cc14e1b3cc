"""How a rover's run stands: its tracked :class:`Pose`, the :class:`Outcome` after each action, and the
:class:`Status` that says whether the run is over and why."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from planlearn.terrain.world.sensors import Attitude


class Status(StrEnum):
    """How a run stands: ``running``, or why it ended: ``success``, ``flipped``, ``stuck``, ``left-field``, ``timeout``
    or ``physics`` (a MuJoCo warning or a non-finite state)."""

    RUNNING = "running"
    SUCCESS = "success"
    FLIPPED = "flipped"
    STUCK = "stuck"
    LEFT_FIELD = "left-field"
    TIMEOUT = "timeout"
    PHYSICS = "physics"


@dataclass(frozen=True)
class Pose:
    """Tracked position and heading (the paper's laser tracker): ``x_m`` along the field (row 0 starts at 0) and
    ``y_m`` across it, positive left of the centre line (metres); ``yaw_rad``, 0 along the field, positive left."""

    x_m: float
    y_m: float
    yaw_rad: float


@dataclass(frozen=True)
class Outcome:
    """Where an action left the rover and whether the run is over."""

    pose: Pose
    """The tracked pose."""
    attitude: Attitude
    """Pitch and roll of the chassis."""
    progress_m: float
    """Distance gained along the field since the start (metres)."""
    time_s: float
    """Simulated time since the start (seconds, settling excluded)."""
    actions: int
    """Actions driven so far."""
    status: Status
    """Running, or why the run ended."""
    detail: str = ""
    """What ended the run, in words (``"pitch 60°, roll 3°"``); empty while running."""

    @property
    def done(self) -> bool:
        """Whether the run is over (any status but running)."""
        return self.status is not Status.RUNNING

    @property
    def success(self) -> bool:
        """Whether the rover crossed the field."""
        return self.status is Status.SUCCESS

    @property
    def failed(self) -> bool:
        """Whether the run ended any other way than crossing the field."""
        return self.done and not self.success
