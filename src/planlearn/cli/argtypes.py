"""Argument types for the command line: each parses one option value or refuses it in one line naming the option.

argparse turns an ``ArgumentTypeError`` into ``planlearn …: error: argument --count: expected …`` and exit status 2,
before any work starts. A number is a :class:`Number`: finite (``nan`` and ``inf`` are refused), whole where it
counts, and within the range its meaning allows — a count of fields, a seed, seconds, degrees —, the range named in
the message; output paths are checked writable (a directory where a file is meant, a file under a file, a read-only
place) so that a long run never loses its results at the end.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planlearn.config import Bounds
from planlearn.terrain.world.sources import PatternMix
from planlearn.terrain.world.stepfield import CUBIC_UNITS, DEFAULT_LIMITS


@dataclass(frozen=True)
class Number:
    """An argparse type: a number whose value × ``factor`` (the option's unit to the setting's: degrees to radians)
    is within ``bounds``; ``none`` too where ``optional``.

    Refused, in one message naming the range (``expected a whole number from 1 to 256, got '0'``): text that is not
    a plain number (``1_000``, which ``int`` reads as 1000; a look-alike digit; a fraction where a whole number is
    meant), ``nan`` and ``inf``, and values out of range.

    Examples:
        >>> Number("int", Bounds(low=1, high=256))("8")
        8
        >>> Number("float", Bounds(above=0.0, high=15.0)).expected
        'a number > 0 and ≤ 15'
    """

    kind: str
    bounds: Bounds
    optional: bool = False
    factor: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in ("int", "float") or self.bounds.choices is not None:
            raise TypeError(f"a Number is an int or a float within bounds, not {self.kind!r} of {self.bounds}")
        if not (math.isfinite(self.factor) and self.factor > 0):
            raise ValueError(f"a Number's factor must be a finite number > 0, got {self.factor!r}")

    @property
    def __name__(self) -> str:  # what argparse calls the type in its messages
        return self.kind

    @property
    def expected(self) -> str:
        """The range in the option's unit: ``a whole number from 1 to 256``."""
        if self.factor == 1.0:
            return self.bounds.describe(self.kind)
        b = self.bounds
        low, high, above, below = (None if v is None else v / self.factor for v in (b.low, b.high, b.above, b.below))
        return Bounds(low, high, above, below).describe(self.kind)

    def __call__(self, text: str) -> Any:
        """The value of ``text`` (None for ``none`` where optional), or an ``ArgumentTypeError``."""
        if self.optional and text.strip().lower() == "none":
            return None
        value = self._read(text.strip())
        if value is None or self._out_of_range(value):
            raise _error(f"expected {self.expected}, got {text!r}")
        return value

    def _read(self, text: str) -> int | float | None:
        # int("1_000") is 1000 and int("٣") is 3: a typo or a look-alike digit should not become a number
        if "_" in text or not text.isascii():
            return None
        try:
            return int(text) if self.kind == "int" else float(text)
        except ValueError:
            return None

    def _out_of_range(self, value: float) -> bool:
        try:
            if self.factor == 1.0:
                return self.bounds.problem(value, self.kind)
            return self.bounds.problem(value * self.factor, "float")
        except OverflowError:  # a whole number too large for a float (math.isfinite(10**400) raises)
            return True


def whole(low: int, high: int) -> Number:
    """A whole number from ``low`` to ``high``."""
    return Number("int", Bounds(low=low, high=high))


def real(
    low: float | None = None, high: float | None = None, above: float | None = None, below: float | None = None
) -> Number:
    """A finite number within the bounds (``above``/``below``: strictly)."""
    return Number("float", Bounds(low=low, high=high, above=above, below=below))


def _error(message: str) -> Exception:
    import argparse

    return argparse.ArgumentTypeError(message)


# ---- each option's range, from what its number means -------------------------------------------------------------
# numpy takes a seed of any size, but the configs' seeds (WorldPhysics.seed, DaggerConfig.seed …) and Weka's are
# 32-bit: one range for every seed
seed = whole(0, 2**32 - 1)
# processes on this machine or CPUs of a Ray cluster: past 256 is a typo, not a machine
workers = whole(1, 256)
# fields searched, driven or drawn, each seconds to minutes of simulation: 100 000 is days of work
field_count = whole(1, 100_000)
field_limit = whole(0, 100_000)  # at most this many fields (0: none, or all: the option says)
# learning attempts, each up to thousands of trials
attempts = whole(1, 10_000)
# random points, each run as a trial of seconds on the simulated robot: 100 000 is days
samples = whole(1, 100_000)
# Monte Carlo points of the region's volume: 10⁸ points of a few dozen parameters are gigabytes
volume_samples = whole(1, 100_000_000)
# the loop search: an explosive domain takes minutes; a day is the longest wait that is still a run
plan_time_limit_s = real(above=0.0, high=86_400.0)
# a heading: one turn either way
degrees = real(-360.0, 360.0)
# a position: a field is at most 100 m long (1000 posts of 10 cm); a kilometre either way is a scan's frame with room
# to spare, more a unit mistake (millimetres read as metres)
metres = real(-1000.0, 1000.0)
# folds of cross-validation (0: none), each fitting another tree: past a thousand is a typo, not an estimate
folds = whole(0, 1000)
# a tree's depth drawn (0: all): the learners' own bound (SklearnTreeLearner.max_depth)
tree_depth = whole(0, 10_000)
# search expansions per field (0: none): the instructor's own bound (InstructorConfig.budget)
expansions = whole(0, 10_000_000)
positive_expansions = whole(1, 10_000_000)  # a search that must run (the oracle's budgets)
# a run's actions: each drives a second and a run times out at 120 s (RoverConfig), so 10 000 is no limit a run meets
actions = whole(1, 10_000)
# The step-field limits (terrain.world.stepfield.FieldLimits) the command line's fields are checked against: a width
# past them is a unit mistake; a pallet is at least a row; the tallest post is the height limit in the smallest
# height unit (half the narrowest post).
post_width_m = real(DEFAULT_LIMITS.min_post_width_m, DEFAULT_LIMITS.max_post_width_m)
field_rows = whole(1, DEFAULT_LIMITS.max_rows)
field_cols = whole(1, DEFAULT_LIMITS.max_cols)
height_units = whole(
    1, round(DEFAULT_LIMITS.max_height_m / (min(CUBIC_UNITS.values()) * DEFAULT_LIMITS.min_post_width_m))
)
# FieldConfig's options: its knobs admit the larger fields that larger limits allow (a Python caller's), the command
# line the default limits'
FIELD_TYPES: dict[str, Number] = {"post_width_m": post_width_m, "rows_per_pallet": field_rows, "cols": field_cols,
                                  "pallets": field_rows, "max_units": height_units}  # fmt: skip

# The open-ended types of earlier versions, kept for code that imports them: an option takes one of the ranges above
# (tests/cli/test_option_ranges.py refuses an option without both bounds).
integer = Number("int", Bounds())
positive_int = Number("int", Bounds(low=1))
non_negative_int = Number("int", Bounds(low=0))
finite_float = real()
positive_float = real(above=0.0)
non_negative_float = real(low=0.0)
fraction = real(0.0, 1.0)
open_fraction = real(above=0.0, below=1.0)
positive_fraction = real(above=0.0, high=1.0)
percentile = real(0.0, 100.0)
weight = real(low=1.0)


def pattern_mix(text: str) -> PatternMix:
    """``random=4,rubble=3,valley=1``: known patterns with whole weights from 1 to 1000, each named once."""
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
    if path.exists() and not path.is_file():  # a device or a pipe: an output is replaced whole, by a rename
        raise _error(f"{text!r} is not a regular file (a device or a pipe); expected a file to write")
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
