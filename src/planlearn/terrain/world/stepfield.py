"""Step fields: a grid of square posts whose heights are whole multiples of a height unit (Jacoff et al. 2008).

Conventions (also in docs/terrain.md): rows run along the direction of travel — the robot starts before row 0
and must pass the last row — and columns run across it. In the world frame row ``i`` spans
``x ∈ [i·w, (i+1)·w]`` and column ``j`` spans ``y ∈ [−W/2 + j·w, −W/2 + (j+1)·w]`` (``W`` the field's width):
column 0 is on the robot's *right* (−y), so ``heights_m.T`` drawn with the origin at the lower left is a map with
x to the right and y up. Heights are metres above the floor (0 = no post, floor level).

The CSV interchange format is one line per row of posts, heights in metres, comma separated.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planlearn.errors import InputError, SourceLocation
from planlearn.io import atomic_write_text
from planlearn.terrain.world.patterns import PATTERNS

DEFAULT_POST_WIDTH_M = 0.10
# Heights are stored rounded to this many decimals so that 3 × 0.05 is written as 0.15 and a CSV round-trips.
_HEIGHT_DECIMALS = 9
# NIST "cubic" fields: heights in whole post widths; "half-cubic": in half post widths.
CUBIC_UNITS: dict[str, float] = {"full": 1.0, "half": 0.5}


@dataclass(frozen=True, eq=False)
class StepField:
    """Post heights in metres (rows along travel, columns across) and the post width."""

    heights_m: np.ndarray
    post_width_m: float = DEFAULT_POST_WIDTH_M

    def __post_init__(self) -> None:
        heights = np.array(self.heights_m, dtype=np.float64)  # a private copy, so the caller cannot mutate ours
        if heights.ndim != 2 or heights.size == 0:
            raise ValueError(f"heights must be a non-empty 2-D grid, got shape {heights.shape}")
        if not np.isfinite(heights).all() or (heights < 0).any():
            raise ValueError("heights must be finite and non-negative")
        if not (math.isfinite(self.post_width_m) and self.post_width_m > 0):
            raise ValueError(f"post width must be positive, got {self.post_width_m}")
        heights.setflags(write=False)
        object.__setattr__(self, "heights_m", heights)

    # ---- geometry ----------------------------------------------------------------------------------------
    @property
    def rows(self) -> int:
        return int(self.heights_m.shape[0])

    @property
    def cols(self) -> int:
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
        """World (x, y) of a post's centre."""
        w = self.post_width_m
        return (row + 0.5) * w, (col + 0.5) * w - self.width_m / 2

    def height_at(self, x_m: float, y_m: float) -> float:
        """Surface height under a world point (0 off the field: the floor)."""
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
        """A stable digest of the post width and heights: logs record it, so that a resumed run can tell when
        the field behind an id has changed (a new generator, an edited CSV)."""
        digest = hashlib.sha256(repr((self.post_width_m, self.heights_m.shape)).encode())
        digest.update(np.ascontiguousarray(self.heights_m, dtype="<f8").tobytes())
        return digest.hexdigest()[:16]

    def then(self, other: StepField) -> StepField:
        """This field followed by ``other`` (pallets in a row make a longer course)."""
        if other.cols != self.cols or other.post_width_m != self.post_width_m:
            raise ValueError("pallets in a row need the same number of columns and post width")
        return StepField(np.vstack([self.heights_m, other.heights_m]), self.post_width_m)


# ---- the generator ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FieldConfig:
    """How a generated field is shaped: pallet size, post width, height unit and the tallest post."""

    rows_per_pallet: int = 12
    cols: int = 12
    post_width_m: float = DEFAULT_POST_WIDTH_M
    cubic: str = "half"  # key of CUBIC_UNITS: the height unit is this fraction of the post width
    max_units: int = 4  # tallest post, in height units
    pallets: int = 1

    def __post_init__(self) -> None:
        if self.cubic not in CUBIC_UNITS:
            raise ValueError(f"unknown cubic kind {self.cubic!r}; known: {', '.join(CUBIC_UNITS)}")
        for name in ("rows_per_pallet", "cols", "max_units", "pallets"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not self.post_width_m > 0:
            raise ValueError(f"post width must be positive, got {self.post_width_m}")

    @property
    def unit_m(self) -> float:
        return CUBIC_UNITS[self.cubic] * self.post_width_m


def generate(pattern: str | Sequence[str], seed: int, config: FieldConfig = FieldConfig()) -> StepField:
    """A seeded field of ``config.pallets`` pallets; a sequence of patterns names each pallet in turn (cycled)."""
    names = [pattern] if isinstance(pattern, str) else list(pattern)
    for name in names:
        if name not in PATTERNS:
            raise ValueError(f"unknown step-field pattern {name!r}; known: {', '.join(PATTERNS)}")
    rng = np.random.default_rng(seed)
    shape = (config.rows_per_pallet, config.cols)
    pallets = []
    for k in range(config.pallets):
        units = PATTERNS[names[k % len(names)]](rng, shape, config.max_units)
        pallets.append(np.clip(units, 0, config.max_units))
    heights = np.round(np.vstack(pallets) * config.unit_m, _HEIGHT_DECIMALS)
    return StepField(heights, config.post_width_m)


# ---- CSV interchange ---------------------------------------------------------------------------------------
def write_csv(field: StepField, path: str | Path) -> None:
    """One line per row of posts, heights in metres (shortest exact decimal, so reading gives the same floats)."""
    lines = [",".join(repr(float(h)) for h in row) for row in field.heights_m]
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_csv(path: str | Path, post_width_m: float = DEFAULT_POST_WIDTH_M) -> StepField:
    """Read a CSV grid of post heights; blank lines and ``#`` comment lines are skipped."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # -sig: a spreadsheet's byte-order mark is not a height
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
        row = _parse_row(str(path), lineno, line)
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
    return StepField(np.array(rows), post_width_m)


def _parse_row(path: str, lineno: int, line: str) -> list[float]:
    """The heights on one line; a bad field is reported with its 1-based character column."""
    values = []
    column = 1
    for index, raw in enumerate(line.split(","), start=1):
        text = raw.strip()
        where = SourceLocation(path, lineno, column + len(raw) - len(raw.lstrip()))
        if not text:
            raise InputError(where, f"field {index} is empty, expected a height in metres")
        try:
            value = float(text)
        except ValueError:
            raise InputError(where, f"field {index}: {text!r} is not a height in metres") from None
        if not math.isfinite(value):
            raise InputError(where, f"field {index}: height {text!r} is not a finite number")
        if value < 0:
            raise InputError(where, f"field {index}: height {value} m is negative")
        values.append(value)
        column += len(raw) + 1
    return values
