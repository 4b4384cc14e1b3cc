"""Argument types for the command line: each parses one option value or refuses it in one line naming the option.

argparse turns an ``ArgumentTypeError`` into ``planlearn …: error: argument --count: expected …`` and exit status 2,
before any work starts. Numbers are finite (``nan`` and ``inf`` are refused) and in the range the option needs;
output paths are checked writable (a directory where a file is meant, a file under a file, a read-only place) so
that a long run never loses its results at the end.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from planlearn.terrain.world.sources import PatternMix
from planlearn.terrain.world.stepfield import DEFAULT_LIMITS

N = TypeVar("N", int, float)


def _number(parse: Callable[[str], N], what: str, ok: Callable[[N], bool]) -> Callable[[str], N]:
    def convert(text: str) -> N:
        try:
            value = parse(text.strip())
        except ValueError:
            raise _error(f"expected {what}, got {text!r}") from None
        if (isinstance(value, float) and not math.isfinite(value)) or not ok(value):
            raise _error(f"expected {what}, got {text!r}")
        return value

    convert.__name__ = what  # argparse names the type in some messages
    return convert


def _error(message: str) -> Exception:
    import argparse

    return argparse.ArgumentTypeError(message)


def _int(text: str) -> int:
    if "_" in text:  # int("1_000") is 1000: a typo should not become a number
        raise ValueError(text)
    return int(text)


def _float(text: str) -> float:
    if "_" in text:
        raise ValueError(text)
    return float(text)


integer = _number(_int, "an integer", lambda v: True)
positive_int = _number(_int, "a positive integer", lambda v: v > 0)
non_negative_int = _number(_int, "an integer ≥ 0", lambda v: v >= 0)
finite_float = _number(_float, "a finite number", lambda v: True)
positive_float = _number(_float, "a finite number > 0", lambda v: v > 0)
non_negative_float = _number(_float, "a finite number ≥ 0", lambda v: v >= 0)
fraction = _number(_float, "a number in [0, 1]", lambda v: 0.0 <= v <= 1.0)
open_fraction = _number(_float, "a number in (0, 1)", lambda v: 0.0 < v < 1.0)
positive_fraction = _number(_float, "a number in (0, 1]", lambda v: 0.0 < v <= 1.0)
# the field limits' post widths (terrain.world.stepfield.FieldLimits): a width past them is a unit mistake
post_width_m = _number(
    _float,
    f"a post width of {DEFAULT_LIMITS.min_post_width_m:g} to {DEFAULT_LIMITS.max_post_width_m:g} m",
    lambda v: DEFAULT_LIMITS.min_post_width_m <= v <= DEFAULT_LIMITS.max_post_width_m,
)
percentile = _number(_float, "a percentile in [0, 100]", lambda v: 0.0 <= v <= 100.0)
weight = _number(_float, "a heuristic weight ≥ 1", lambda v: v >= 1.0)


def pattern_mix(text: str) -> PatternMix:
    """``random=4,rubble=3,valley=1``: known patterns with positive integer weights, each named once."""
    try:
        return PatternMix.parse(text)
    except ValueError as exc:
        raise _error(str(exc)) from None


pattern_mix.__name__ = "a pattern mix"  # argparse names the type in some messages


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_creatable(path: Path, what: str) -> None:
    """The nearest existing ancestor of ``path`` must be a writable directory (``path`` is created below it)."""
    base = _nearest_existing(path.parent if path.parent != Path("") else Path("."))
    if not base.is_dir():
        raise _error(f"cannot write {what} {str(path)!r}: {str(base)!r} is a file, not a directory")
    if not os.access(base, os.W_OK | os.X_OK):
        raise _error(f"cannot write {what} {str(path)!r}: {str(base)!r} is not writable")


def output_file(text: str) -> str:
    """A file to write (or to append to): not a directory, and its place writable."""
    path = Path(text)
    if not text.strip():
        raise _error("expected a file name, got an empty one")
    if path.is_dir():
        raise _error(f"{text!r} is a directory; expected a file to write")
    if path.exists() and not os.access(path, os.W_OK):
        raise _error(f"{text!r} is not writable")
    _check_creatable(path, "file")
    return text


def output_dir(text: str) -> str:
    """A directory to write files into: an existing writable one, or one that can be made."""
    path = Path(text)
    if not text.strip():
        raise _error("expected a directory name, got an empty one")
    if path.exists() and not path.is_dir():
        raise _error(f"{text!r} is a file; expected a directory to write into")
    if path.is_dir():
        if not os.access(path, os.W_OK | os.X_OK):
            raise _error(f"directory {text!r} is not writable")
        return text
    _check_creatable(path / "x", "directory")
    return text
