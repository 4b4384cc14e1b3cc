"""File helpers the interop formats share: an atomic binary write and reading a user's file with clear errors."""

from __future__ import annotations

from pathlib import Path

from planlearn.errors import InputError, SourceLocation
from planlearn.io import atomic_write_bytes, read_capped

MAX_USER_FILE_BYTES = 4_000_000_000  # a point cloud of 10^8 points in binary PLY; more is no field's scan

__all__ = ["atomic_write_bytes", "read_user_bytes"]  # the atomic write lives in planlearn.io


def read_user_bytes(path: str | Path, what: str) -> bytes:
    """The bytes of a user's file; a missing or unreadable one is an ``InputError`` naming it."""
    path = Path(path)
    try:
        return read_capped(path, MAX_USER_FILE_BYTES)
    except FileNotFoundError:
        raise InputError(SourceLocation(str(path)), f"no such {what} file") from None
    except IsADirectoryError:
        raise InputError(SourceLocation(str(path)), f"is a directory, expected a {what} file") from None
    except OSError as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read the {what}: {exc.strerror}") from None
