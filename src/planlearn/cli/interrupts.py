"""Ctrl-C that always ends a command, however deep in a library it lands.

Python raises ``KeyboardInterrupt`` wherever the main thread is when SIGINT arrives. Two places lose it: a
``__del__`` (z3 frees its terms in destructors, and an exception there is printed and ignored, so planning goes on),
and ctypes, which turns it into an ``ArgumentError`` when it lands while converting a call's arguments. So an
interrupt is also remembered, and re-raised every 0.1 s (SIGALRM) until the command has seen it.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType, TracebackType

_REPEAT_S = 0.1


class Interrupts:
    """``with Interrupts() as interrupts:`` for the length of a command; ``interrupts.pending`` after a Ctrl-C."""

    def __init__(self) -> None:
        self.pending = False
        self._previous: list[tuple[int, object]] = []

    def __enter__(self) -> Interrupts:
        usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
        if usable:  # signals can only be handled in the main thread, and itimers are POSIX
            for sig, handler in ((signal.SIGINT, self._on_interrupt), (signal.SIGALRM, self._on_alarm)):
                self._previous.append((sig, signal.signal(sig, handler)))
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

    def _on_interrupt(self, signum: int, frame: FrameType | None) -> None:
        self.pending = True
        signal.setitimer(signal.ITIMER_REAL, _REPEAT_S, _REPEAT_S)
        raise KeyboardInterrupt

    def _on_alarm(self, signum: int, frame: FrameType | None) -> None:
        if self.pending:
            raise KeyboardInterrupt
