"""Errors a user can act on: each names where the problem is and what was expected."""

from __future__ import annotations

import signal
from dataclasses import dataclass
from pathlib import Path


class PlanlearnError(Exception):
    """Base class for every error planlearn raises on purpose (the CLI prints these without a traceback)."""


@dataclass(frozen=True)
class SourceLocation:
    """A place in an input file; ``line`` and ``column`` are 1-based, 0 when unknown."""

    path: str
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        where = str(self.path)
        if self.line:
            where += f":{self.line}"
            if self.column:
                where += f":{self.column}"
        return where


class InputError(PlanlearnError):
    """Bad user input: a file, a line or field in it, and what was expected there."""

    def __init__(self, location: SourceLocation | str | Path, message: str) -> None:
        if not isinstance(location, SourceLocation):
            location = SourceLocation(str(location))
        self.location = location
        self.message = message
        super().__init__(f"{location}: {message}")

    def __reduce__(self) -> tuple[type[InputError], tuple[SourceLocation, str]]:
        # a worker process's error crosses back by pickle; the default would call __init__ with one argument
        return (type(self), (self.location, self.message))


class OptionError(PlanlearnError):
    """Options a command cannot use together, or a value only the whole command can judge (a field configuration
    past the field limits): the message names the options. Single values are refused by argparse types first."""


class SimulationError(PlanlearnError):
    """The physics went wrong (NaN, solver warning): callers turn it into a failed trial."""


class RenderUnavailableError(PlanlearnError, RuntimeError):
    """No OpenGL context could be made for off-screen rendering (a video, an environment's ``render()``).

    A ``RuntimeError`` as well, since that is what ``planlearn.envs`` raised before the error moved here, and a
    ``PlanlearnError`` so that the CLI prints it as one line saying what to set or install.
    """


class MissingDependencyError(PlanlearnError, RuntimeError):
    """An optional part needs a package (an extra) or a program that is not installed; the message says which."""


class Interrupted(KeyboardInterrupt):
    """A signal that ends a command as Ctrl-C does — SIGINT, SIGTERM (``kill``, ``systemctl stop``, a CI time-out),
    SIGHUP (the terminal closed) or SIGQUIT — raised where the program is, like ``KeyboardInterrupt``.

    Args:
        signum: the signal's number.

    Attributes:
        signum: the signal's number.
    """

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signum)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        """What a shell shows for a process this signal ended: 128 + the signal's number (130 for Ctrl-C)."""
        return 128 + self.signum

    def __reduce__(self) -> tuple[type[Interrupted], tuple[int]]:
        return (type(self), (self.signum,))


def signal_of(exc: BaseException) -> int:
    """The signal an interrupt stands for: its own, or SIGINT for a plain ``KeyboardInterrupt``."""
    return exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)


def interruption(exc: BaseException) -> str:
    """What interrupted: ``Ctrl-C`` (a plain ``KeyboardInterrupt`` too) or the signal's name (``SIGTERM``)."""
    signum = signal_of(exc)
    return "Ctrl-C" if signum == signal.SIGINT else signal.Signals(signum).name


def exit_code(exc: BaseException) -> int:
    """The exit status of a command an interrupt ended: 128 + the signal (130 for Ctrl-C and a plain one)."""
    return 128 + signal_of(exc)
