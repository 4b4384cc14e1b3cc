"""One writer per output: an advisory lock beside a file that a long run appends to or rewrites.

``with exclusive(path): ...`` holds ``path.lock`` — beside the real file, however its path is spelled (a symlink is
followed) — for as long as the run writes ``path``; a second process that asks for the same output is refused at
once with :class:`OutputLockedError` instead of interleaving its rows with the first's. The OS releases the lock when
the process ends, however it ends. On POSIX the lock file is removed when the lock is released (a process that
opened it meanwhile notices the file is gone and makes a new one), so nothing is left beside the outputs; elsewhere
``filelock`` holds it, and the empty file stays.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

from planlearn.errors import PlanlearnError
from planlearn.io import real_path

try:
    import fcntl
except ImportError:  # Windows
    fcntl = None  # type: ignore[assignment]


class OutputLockedError(PlanlearnError):
    """Another process is writing the same output."""


def lock_path(path: str | Path) -> Path:
    """The lock file of an output: beside the real file (symlinks followed), its name + ``.lock``."""
    real = real_path(path)
    return real.with_name(real.name + ".lock")


def _refused(path: str | Path, lock: Path) -> OutputLockedError:
    return OutputLockedError(f"{path}: another planlearn process is writing it (it holds {lock}); wait for it to "
                             "finish, or write to another output")  # fmt: skip


@contextlib.contextmanager
def exclusive(path: str | Path) -> Iterator[Path]:
    """Hold the lock of ``path`` (made beside it, directories created) for the block, or refuse at once.

    Args:
        path: the output the block writes.

    Yields:
        The lock file's path.

    Raises:
        OutputLockedError: another process holds it.
    """
    lock = lock_path(path)
    lock.parent.mkdir(parents=True, exist_ok=True)
    if fcntl is None:
        with _filelock(path, lock):
            yield lock
        return
    fd = _acquire(path, lock)
    try:
        yield lock
    finally:
        with contextlib.suppress(OSError):
            lock.unlink()  # while still held: whoever opens it next makes a new one
        os.close(fd)  # releases the lock


def _acquire(path: str | Path, lock: Path) -> int:
    """The descriptor of the locked lock file; the file is the one at ``lock`` now (not one a releaser removed)."""
    assert fcntl is not None
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise _refused(path, lock) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # the holder removed it as we opened it: lock the new one


@contextlib.contextmanager
def _filelock(path: str | Path, lock: Path) -> Iterator[None]:
    from filelock import FileLock, Timeout

    guard = FileLock(str(lock), timeout=0)
    try:
        guard.acquire()
    except Timeout:
        raise _refused(path, lock) from None
    try:
        yield
    finally:
        guard.release()
