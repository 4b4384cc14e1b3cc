"""Why a trial on the robot had to stop. Each fault is raised after torque is off (the message says so), so a
caller only decides what to do next: a fall is a trial's outcome, the others need the operator.

``RobotInterrupted`` is a ``KeyboardInterrupt`` (an :class:`~planlearn.errors.Interrupted`) so that Ctrl-C, SIGTERM,
SIGHUP or SIGQUIT still end the command the usual way (exit 128 + the signal, resumable), with the robot limp first.
"""

from __future__ import annotations

import signal

from planlearn.errors import Interrupted, PlanlearnError

TORQUE_OFF = "torque is off on every servo, read back from each"
NOT_CONFIRMED = "torque off could not be confirmed"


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


class TorqueNotConfirmed(CommunicationFault):
    """Torque off was sent, but some servos did not read back torque enable 0.

    Args:
        servos: each servo's bus id → why it is not confirmed ("does not answer", "still reports torque on").
        names: the servos' labels for the message (``servo 9 (r_hip_pitch)``), by id.

    Attributes:
        servos: each servo's bus id → why it is not confirmed.
    """

    def __init__(self, servos: dict[int, str], names: dict[int, str] | None = None) -> None:
        self.servos = dict(servos)
        labels = names or {}
        listed = "; ".join(f"{labels.get(i, f'id {i}')} {why}" for i, why in sorted(self.servos.items()))
        self.detail = f"on {len(self.servos)} servo{'s' if len(self.servos) > 1 else ''} ({listed})"
        super().__init__(f"{NOT_CONFIRMED} {self.detail}; cut the servo power")

    def __reduce__(self) -> tuple[type[TorqueNotConfirmed], tuple[dict[int, str]]]:
        return (type(self), (self.servos,))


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


class RobotInterrupted(Interrupted):
    """A signal (Ctrl-C, SIGTERM, SIGHUP, SIGQUIT) during a trial; raised once torque is off.

    Args:
        message: what happened, for the operator (it says whether torque is off).
        signum: the signal.
    """

    def __init__(self, message: str, signum: int = signal.SIGINT) -> None:
        super().__init__(signum)
        self.message = message
        self.args = (message,)

    def __str__(self) -> str:
        return self.message

    def __reduce__(self) -> tuple[type[RobotInterrupted], tuple[str, int]]:  # type: ignore[override]
        return (type(self), (self.message, self.signum))
