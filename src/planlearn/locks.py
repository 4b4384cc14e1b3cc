"""One writer per output: an advisory lock beside a file that a long run appends to or rewrites.

``with exclusive(path): ...`` holds ``path.lock`` (an OS lock through the ``filelock`` package, released when the
process ends, however it ends) for as long as the run writes ``path``; a second process that asks for the same
output is refused at once with :class:`OutputLockedError` instead of interleaving its rows with the first's.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path

from filelock import FileLock, Timeout

from planlearn.errors import PlanlearnError


class OutputLockedError(PlanlearnError):
    """Another process is writing the same output."""


def lock_path(path: str | Path) -> Path:
    path = Path(path)
    return path.with_name(path.name + ".lock")


@contextlib.contextmanager
def exclusive(path: str | Path) -> Iterator[Path]:
    """Hold the lock of ``path`` (made beside it, directories created) for the block, or refuse at once."""
    lock = lock_path(path)
    lock.parent.mkdir(parents=True, exist_ok=True)
    guard = FileLock(str(lock), timeout=0)
    try:
        guard.acquire()
    except Timeout:
        raise OutputLockedError(
            f"{path}: another planlearn process is writing it (it holds {lock}); wait for it to finish, or write "
            "to another output"
        ) from None
    try:
        yield lock
    finally:
        guard.release()
