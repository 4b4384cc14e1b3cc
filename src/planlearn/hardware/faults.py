"""Why a trial on the robot had to stop. Each fault is raised after torque is off (the message says so), so a
caller only decides what to do next: a fall is a trial's outcome, the others need the operator.

``RobotInterrupted`` is a ``KeyboardInterrupt`` so that Ctrl-C still ends the command the usual way (exit 130,
resumable), with the robot limp first.
"""

from __future__ import annotations

from planlearn.errors import PlanlearnError

TORQUE_OFF = "torque is off on every servo"


class RobotFault(PlanlearnError):
    """The robot cannot go on; ``reason`` is a short tag for a trial record ("timeout", "servo error", …).

    Args:
        message: what happened, for the operator (it says that torque is off).

    Attributes:
        message: the message.
    """

    reason = "fault"

    def __init__(self, message: str) -> None:
        self.message = message
        super().__init__(message)


class CommunicationFault(RobotFault):
    """A servo (or the sensor board) did not answer, or answered with a corrupt packet, after the retries."""

    reason = "communication"


class ServoFault(RobotFault):
    """A status packet carried an error bit (overload, overheating, input voltage …), or a reading crossed a limit
    of the robot file (temperature, voltage).

    Args:
        message: what happened, for the operator.
        servo_id: the servo's bus id (-1: not one servo's).
        error: the status packet's error byte (0: a limit of the robot file, not an error bit).

    Attributes:
        servo_id: the servo's bus id.
        error: the error byte.
    """

    reason = "servo error"

    def __init__(self, message: str, servo_id: int = -1, error: int = 0) -> None:
        super().__init__(message)
        self.servo_id, self.error = servo_id, error

    def __reduce__(self) -> tuple[type[ServoFault], tuple[str, int, int]]:
        # the id and the error byte survive a trip through a worker process (the default passes only the message)
        return (type(self), (self.message, self.servo_id, self.error))


class UnsafeCommand(RobotFault, ValueError):
    """A command that cannot be made safe by clamping (NaN, infinite, a non-positive speed): refused, nothing
    written. A ``ValueError`` as well, since that is what the simulated biped raises for the same command."""

    reason = "unsafe command"


class FallDetected(RobotFault):
    """Both foot pads unloaded for the robot file's fall time: the robot is in its harness or on the floor."""

    reason = "fall"


class RobotInterrupted(KeyboardInterrupt):
    """Ctrl-C during a trial; raised once torque is off."""
