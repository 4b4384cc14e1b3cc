"""Ctrl-C — and SIGTERM, SIGHUP, SIGQUIT — that always end a command, however deep in a library they land.

Each of the four signals raises :class:`~planlearn.errors.Interrupted` (a ``KeyboardInterrupt``) wherever the main
thread is, so a ``kill``, a closed terminal or a CI time-out ends a command as Ctrl-C does: files complete, the robot
limp, resumable, exit 128 + the signal. Two places lose a ``KeyboardInterrupt``: a ``__del__`` (z3 frees its terms in
destructors, and an exception there is printed and ignored, so planning goes on), and ctypes, which turns it into an
``ArgumentError`` when it lands while converting a call's arguments. So an interrupt is also remembered, and raised
again every 0.1 s (SIGALRM) until the command has seen it.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType, TracebackType

from planlearn.errors import Interrupted

_REPEAT_S = 0.1
# the signals that end a command the way Ctrl-C does (those this platform has)
ENDING_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT")
                       if hasattr(signal, name))  # fmt: skip
# those and the repeat's SIGALRM: what a block that must finish holds back, and what a worker leaves to its parent
COMMAND_SIGNALS = (*ENDING_SIGNALS, *([signal.SIGALRM] if hasattr(signal, "SIGALRM") else []))


class Interrupts:
    """``with Interrupts() as interrupts:`` for the length of a command; ``interrupts.pending`` after a Ctrl-C or
    one of the other :data:`ENDING_SIGNALS`, ``interrupts.signum`` the first that came."""

    def __init__(self) -> None:
        self.pending = False
        self.signum = 0
        self._previous: list[tuple[int, object]] = []

    def __enter__(self) -> Interrupts:
        usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
        if usable:  # signals can only be handled in the main thread, and itimers are POSIX
            for sig in ENDING_SIGNALS:
                self._previous.append((sig, signal.signal(sig, self._on_interrupt)))
            self._previous.append((signal.SIGALRM, signal.signal(signal.SIGALRM, self._on_alarm)))
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
                 ) -> None:  # fmt: skip
        self.seen()
        for sig, handler in reversed(self._previous):
            signal.signal(sig, handler)  # type: ignore[arg-type]
        self._previous.clear()

    def seen(self) -> None:
        """The command has handled the interrupt: stop repeating it."""
        if self._previous:
            signal.setitimer(signal.ITIMER_REAL, 0.0)

    def error(self) -> Interrupted:
        """The interrupt to raise for the first signal that came (SIGINT when none did)."""
        return Interrupted(self.signum or signal.SIGINT)

    def _on_interrupt(self, signum: int, frame: FrameType | None) -> None:
        if not self.pending:
            self.pending, self.signum = True, signum
        signal.setitimer(signal.ITIMER_REAL, _REPEAT_S, _REPEAT_S)
        raise self.error()

    def _on_alarm(self, signum: int, frame: FrameType | None) -> None:
        if self.pending:
            raise self.error()


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """The ending signals (and the repeat's SIGALRM) wait until the block is done, then arrive: a second Ctrl-C or a
    SIGTERM cannot cut short what must finish (a torque-off, stopping a pool's workers). Nothing is held where the
    platform cannot."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, COMMAND_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)
