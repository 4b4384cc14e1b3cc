"""Step fields: a grid of square posts whose heights are whole multiples of a height unit (Jacoff et al. 2008).

Conventions (also in docs/terrain.md): rows run along the direction of travel — the robot starts before row 0
and must pass the last row — and columns run across it. In the world frame row ``i`` spans
``x ∈ [i·w, (i+1)·w]`` and column ``j`` spans ``y ∈ [−W/2 + j·w, −W/2 + (j+1)·w]`` (``W`` the field's width):
column 0 is on the robot's *right* (−y), so ``heights_m.T`` drawn with the origin at the lower left is a map with
x to the right and y up. Heights are metres above the floor (0 = no post, floor level). The CSV interchange format
is one line per row of posts, heights in metres, comma separated.

Every field is checked against ``FieldLimits`` (heights, post width, rows and columns): the defaults admit every
field a sensible generator configuration makes and refuse what can only be a mistake (a wall of 1e18 m posts, a
file in millimetres read as metres); a caller who needs more passes ``limits=FieldLimits(...)``."""

from __future__ import annotations

import dataclasses
import hashlib
import math
import numbers
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.errors import InputError, SourceLocation
from planlearn.io import atomic_write_text, read_capped
from planlearn.terrain.world.patterns import PATTERNS

DEFAULT_POST_WIDTH_M = 0.10
# Heights are stored rounded to this many decimals so that 3 × 0.05 is written as 0.15 and a CSV round-trips.
_HEIGHT_DECIMALS = 9
# NIST "cubic" fields: heights in whole post widths; "half-cubic": in half post widths.
CUBIC_UNITS: dict[str, float] = {"full": 1.0, "half": 0.5}


def _is_real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_whole(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


@dataclass(frozen=True)
class FieldLimits:
    """What a step field may be; every ``StepField`` (and so every reader and the generator) is checked against
    these. Heights run from 0 (the floor) to ``max_height_m``, 5 m: a step field is terrain a ground robot drives over
    (the default tallest post is 0.2 m); taller is a wall or a mistake (a file in millimetres read as metres, a scale
    off by powers of ten, a float that overflowed). Posts are 1 cm (narrower is gravel, and a scene of millions of
    geoms) to 1 m wide (wider is a platform); NIST's are 4 × 4 in lumber (89 mm), the default 10 cm. At most 1000 ×
    1000 posts, 100 m square at 10 cm (a pallet is 12 × 12): a field's arrays stay small (8 MB), its scene buildable,
    and a huge declared size (an image, a point-cloud grid) cannot allocate without bound."""

    max_height_m: float = 5.0
    min_post_width_m: float = 0.01
    max_post_width_m: float = 1.0
    max_rows: int = 1000
    max_cols: int = 1000

    def __post_init__(self) -> None:
        for name in ("max_height_m", "min_post_width_m", "max_post_width_m"):
            value = getattr(self, name)
            if not (_is_real(value) and math.isfinite(value) and value > 0):
                raise ValueError(f"FieldLimits.{name} must be a finite number > 0 (metres), got {value!r}")
        if self.min_post_width_m > self.max_post_width_m:
            raise ValueError(
                f"FieldLimits: the smallest post width, {self.min_post_width_m} m, exceeds the largest, "
                f"{self.max_post_width_m} m"
            )
        for name in ("max_rows", "max_cols"):
            value = getattr(self, name)
            if not (_is_whole(value) and value >= 1):
                raise ValueError(f"FieldLimits.{name} must be a whole number ≥ 1, got {value!r}")

    def height_problem(self, height_m: float) -> str | None:
        """What is wrong with a post height, as "VALUE, WHY" (None when it is admitted)."""
        value = float(height_m)
        if not math.isfinite(value):
            return f"{value}, not a finite number"
        if value < 0:
            return f"{value!r} m, below the floor (heights are metres above it)"
        if value > self.max_height_m:
            return f"{value!r} m, above the {self.max_height_m!r} m limit for a post (FieldLimits.max_height_m)"
        return None

    def check_post_width(self, post_width_m: float, what: str = "post width") -> None:
        """A ``ValueError`` unless the post width is a finite number within the limits."""
        if not (_is_real(post_width_m) and math.isfinite(post_width_m) and post_width_m > 0):
            raise ValueError(f"{what} must be positive and finite (metres), got {post_width_m!r}")
        if not self.min_post_width_m <= post_width_m <= self.max_post_width_m:
            raise ValueError(
                f"{what} {post_width_m:g} m is outside the limits {self.min_post_width_m:g} … "
                f"{self.max_post_width_m:g} m (FieldLimits.min_post_width_m, max_post_width_m)"
            )

    def check_shape(self, rows: int, cols: int, what: str = "the field") -> None:
        """A ``ValueError`` unless ``rows`` × ``cols`` posts are within the limits."""
        if rows > self.max_rows or cols > self.max_cols:
            raise ValueError(
                f"{what} would be {rows} × {cols} posts, more than the limit of {self.max_rows} × {self.max_cols} "
                "(FieldLimits.max_rows, max_cols)"
            )

    def check_heights(self, heights_m: np.ndarray) -> None:
        """A ``ValueError`` naming the first post (row-major) whose height is refused."""
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(heights_m) | (heights_m < 0) | (heights_m > self.max_height_m)
        if bad.any():
            row, col = (int(i) for i in np.argwhere(bad)[0])
            raise ValueError(
                f"post heights must be finite, non-negative and at most {self.max_height_m!r} m: the post at row "
                f"{row}, column {col} is {self.height_problem(heights_m[row, col])}"
            )


DEFAULT_LIMITS = FieldLimits()


@dataclass(frozen=True, eq=False)
class StepField:
    """Post heights in metres (rows along travel, columns across) and the post width, within ``limits``.

    The limits are not part of the field: equality, hash and fingerprint ignore them. Heights that are not a non-empty
    2-D grid, or a grid, post width or height outside ``limits``, are a ``ValueError``."""

    heights_m: np.ndarray
    """Post heights (metres above the floor, 0 for none), shape (rows, cols); a read-only copy of the caller's."""
    post_width_m: float = DEFAULT_POST_WIDTH_M
    """The posts' size (square, metres)."""
    limits: FieldLimits = dataclasses.field(default=DEFAULT_LIMITS, repr=False)
    """What the field was checked against."""

    def __post_init__(self) -> None:
        if not isinstance(self.limits, FieldLimits):
            raise TypeError(f"limits must be a FieldLimits, got {type(self.limits).__name__}")
        heights = np.array(self.heights_m, dtype=np.float64)  # a private copy, so the caller cannot mutate ours
        if heights.ndim != 2 or heights.size == 0:
            raise ValueError(f"heights must be a non-empty 2-D grid, got shape {heights.shape}")
        self.limits.check_shape(*heights.shape)
        self.limits.check_post_width(self.post_width_m)
        self.limits.check_heights(heights)
        heights.setflags(write=False)
        object.__setattr__(self, "heights_m", heights)

    @property
    def rows(self) -> int:
        """Rows of posts, along the direction of travel."""
        return int(self.heights_m.shape[0])

    @property
    def cols(self) -> int:
        """Columns of posts, across the direction of travel."""
        return int(self.heights_m.shape[1])

    @property
    def length_m(self) -> float:
        """Extent along the direction of travel (x from 0 to ``length_m``)."""
        return self.rows * self.post_width_m

    @property
    def width_m(self) -> float:
        """Extent across (y from ``-width_m/2`` to ``+width_m/2``)."""
        return self.cols * self.post_width_m

    def post_center(self, row: int, col: int) -> tuple[float, float]:
        """Where a post's centre is.

        Args:
            row: the post's row (0 nearest the start).
            col: the post's column (0 on the robot's right, at -y).

        Returns:
            The world (x, y) of its centre (metres)."""
        w = self.post_width_m
        return (row + 0.5) * w, (col + 0.5) * w - self.width_m / 2

    def height_at(self, x_m: float, y_m: float) -> float:
        """The surface height under a world point.

        Args:
            x_m: the point's x, along the field (metres).
            y_m: the point's y, across the field (metres, 0 the centre line).

        Returns:
            The height of the post under it (metres; 0 off the field, the floor)."""
        row = math.floor(x_m / self.post_width_m)
        col = math.floor((y_m + self.width_m / 2) / self.post_width_m)
        if 0 <= row < self.rows and 0 <= col < self.cols:
            return float(self.heights_m[row, col])
        return 0.0

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, StepField):
            return NotImplemented
        return self.post_width_m == other.post_width_m and np.array_equal(self.heights_m, other.heights_m)

    def __hash__(self) -> int:
        return hash((self.post_width_m, self.heights_m.shape, self.heights_m.tobytes()))

    def fingerprint(self) -> str:
        """A stable digest of the post width and heights: logs record it, so a resumed run sees a changed field.

        Returns:
            16 hexadecimal digits of the SHA-256 of the post width, shape and heights."""
        digest = hashlib.sha256(repr((self.post_width_m, self.heights_m.shape)).encode())
        digest.update(np.ascontiguousarray(self.heights_m, dtype="<f8").tobytes())
        return digest.hexdigest()[:16]

    def then(self, other: StepField) -> StepField:
        """This field followed by ``other`` (pallets in a row make a longer course).

        Args:
            other: the field that follows, of the same columns and post width.

        Returns:
            The longer field, this one's rows first, within this one's limits."""
        if other.cols != self.cols or other.post_width_m != self.post_width_m:
            raise ValueError("pallets in a row need the same number of columns and post width")
        return StepField(np.vstack([self.heights_m, other.heights_m]), self.post_width_m, self.limits)


@dataclass(frozen=True)
class FieldConfig:
    """How a generated field is shaped: pallet size, post width, height unit and the tallest post."""

    rows_per_pallet: int = knob(12, low=1, high=100_000)  # 10⁵ × 10⁵ posts are 80 GB: past any FieldLimits' field
    """Rows of posts in one pallet, along the course."""
    cols: int = knob(12, low=1, high=100_000)
    """Columns of posts, across the course."""
    post_width_m: float = knob(DEFAULT_POST_WIDTH_M, above=0.0, high=10.0)  # a post 10 m wide is a building's floor
    """The posts' size (square, metres)."""
    cubic: str = knob("half", choices=tuple(CUBIC_UNITS))
    """The height unit: the post width (full cubic) or half of it (half cubic)."""
    max_units: int = knob(4, low=1, high=10_000)  # 10 000 of the smallest unit (5 mm) is 50 m: no terrain
    """The tallest post, in height units."""
    pallets: int = knob(1, low=1, high=100_000)
    """Pallets in a row along the course (a field's size is checked against the field limits by ``check``)."""

    def __post_init__(self) -> None:
        check_knobs(self)

    @property
    def unit_m(self) -> float:
        """The height unit (metres): the post width for full cubic, half of it for half cubic."""
        return CUBIC_UNITS[self.cubic] * self.post_width_m

    @property
    def tallest_m(self) -> float:
        """The tallest post the configuration allows, as the generator stores it."""
        return round(self.max_units * self.unit_m, _HEIGHT_DECIMALS)

    def check(self, limits: FieldLimits = DEFAULT_LIMITS) -> None:
        """Check that the fields this configuration makes are within ``limits``, before anything is allocated.

        Args:
            limits: what a step field may be; a post width, size or tallest post outside them is a ``ValueError``
                saying which value to change."""
        limits.check_post_width(self.post_width_m, "FieldConfig.post_width_m")
        rows = self.rows_per_pallet * self.pallets
        what = f"FieldConfig(pallets={self.pallets}, rows_per_pallet={self.rows_per_pallet}, cols={self.cols})"
        limits.check_shape(rows, self.cols, what)
        if self.tallest_m > limits.max_height_m:
            raise ValueError(
                f"FieldConfig: the tallest post, {self.max_units} units of {self.unit_m:g} m = {self.tallest_m:g} m, "
                f"is above the {limits.max_height_m:g} m limit (FieldLimits.max_height_m); lower max_units, or pass "
                "limits=FieldLimits(max_height_m=...) for taller fields"
            )


def generate(
    pattern: str | Sequence[str], seed: int, config: FieldConfig = FieldConfig(), limits: FieldLimits = DEFAULT_LIMITS
) -> StepField:
    """A seeded field of ``config.pallets`` pallets.

    Args:
        pattern: a topography of ``PATTERNS`` (``"random"``, ``"rubble"`` …), or a sequence of them naming each
            pallet in turn (cycled); an unknown one is a ``ValueError``.
        seed: the random seed: the same seed, pattern and configuration give the same field.
        config: the pallet size, post width, height unit and tallest post.
        limits: what the field may be.

    Returns:
        The field."""
    names = [pattern] if isinstance(pattern, str) else list(pattern)
    for name in names:
        if name not in PATTERNS:
            raise ValueError(f"unknown step-field pattern {name!r}; known: {', '.join(PATTERNS)}")
    if not names:
        raise ValueError(f"name at least one step-field pattern; known: {', '.join(PATTERNS)}")
    config.check(limits)
    rng = np.random.default_rng(seed)
    shape = (config.rows_per_pallet, config.cols)
    pallets = []
    for k in range(config.pallets):
        units = PATTERNS[names[k % len(names)]](rng, shape, config.max_units)
        pallets.append(np.clip(units, 0, config.max_units))
    heights = np.round(np.vstack(pallets) * config.unit_m, _HEIGHT_DECIMALS)
    return StepField(heights, config.post_width_m, limits)


def write_csv(field: StepField, path: str | Path) -> None:
    """Write a field as CSV, atomically: a line per row of posts, heights in metres as their shortest exact decimals.

    Args:
        field: the field.
        path: the CSV file to write (its directory is made if missing)."""
    lines = [",".join(repr(float(h)) for h in row) for row in field.heights_m]
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_csv(
    path: str | Path, post_width_m: float = DEFAULT_POST_WIDTH_M, limits: FieldLimits = DEFAULT_LIMITS
) -> StepField:
    """Read a CSV grid of post heights; blank lines and ``#`` comment lines are skipped.

    Args:
        path: the CSV file: one line per row of posts, each height a plain decimal number of metres.
        post_width_m: the posts' size (square, metres; the file has none); outside ``limits``, a ``ValueError``.
        limits: what the field may be.

    Returns:
        The field.

    Raises:
        InputError: an unreadable file, a height not a number of metres within ``limits`` (naming its line and
            column), a ragged row, or no rows."""
    limits.check_post_width(post_width_m)  # before reading: a bad width is not the file's fault
    path = Path(path)
    try:
        text = read_capped(path, 100_000_000).decode("utf-8-sig")  # -sig: a spreadsheet's byte-order mark
    except FileNotFoundError:
        raise InputError(SourceLocation(str(path)), "no such step-field file") from None
    except UnicodeDecodeError as exc:
        raise InputError(SourceLocation(str(path)), f"not a text file: {exc.reason}") from None
    except OSError as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read the step field: {exc.strerror}") from None
    rows: list[list[float]] = []
    first_line = 0
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if len(rows) == limits.max_rows:
            raise InputError(
                SourceLocation(str(path), lineno),
                f"more than {limits.max_rows} rows of posts, the limit (FieldLimits.max_rows)",
            )
        row = _parse_row(str(path), lineno, line, limits)
        if rows and len(row) != len(rows[0]):
            raise InputError(
                SourceLocation(str(path), lineno),
                f"ragged row: {len(row)} heights, but line {first_line} has {len(rows[0])}",
            )
        if not rows:
            first_line = lineno
        rows.append(row)
    if not rows:
        raise InputError(SourceLocation(str(path)), "empty step field: no rows of post heights")
    return StepField(np.array(rows), post_width_m, limits)


# A height as people and write_csv write it: optional sign, decimal digits, optional exponent. float() also takes
# "1_000" (Python's digit separators), "nan", "inf", "infinity" and non-ASCII digits ("１"), none of which is a
# height in a CSV of metres; [0-9], not \d, which matches every script's digits.
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def _parse_row(path: str, lineno: int, line: str, limits: FieldLimits = DEFAULT_LIMITS) -> list[float]:
    """The heights on one line; a bad field is reported with its 1-based character column."""
    values = []
    column = 1
    for index, raw in enumerate(line.split(","), start=1):
        text = raw.strip()
        where = SourceLocation(path, lineno, column + len(raw) - len(raw.lstrip()))
        if not text:
            raise InputError(where, f"field {index} is empty, expected a height in metres")
        if index > limits.max_cols:
            raise InputError(where, f"more than {limits.max_cols} posts in a row, the limit (FieldLimits.max_cols)")
        if _NON_FINITE.fullmatch(text):
            raise InputError(where, f"field {index}: height {text!r} is not a finite number")
        if not _DECIMAL.fullmatch(text):
            hint = "no '_' between digits" if "_" in text else "a decimal number such as 0.15"
            raise InputError(where, f"field {index}: {text!r} is not a height in metres (expected {hint})")
        value = float(text)
        if not math.isfinite(value):  # 1e999: decimal digits, but too large for a float
            raise InputError(where, f"field {index}: height {text!r} is not a finite number")
        if value < 0:
            raise InputError(where, f"field {index}: height {value} m is negative")
        if value > limits.max_height_m:
            raise InputError(
                where,
                f"field {index}: height {value!r} m is above the {limits.max_height_m!r} m limit for a post "
                "(FieldLimits.max_height_m); the file's heights must be in metres",
            )
        values.append(value)
        column += len(raw) + 1
    return values
