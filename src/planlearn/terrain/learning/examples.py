"""Examples CSVs: reading and validating them (every problem names its line), and combining example sets.

Columns: ``field``, ``step``, the feature names, ``action`` (each name once). Missing feature values are empty cells
(``nan``, ``NaN`` and ``?`` are read as missing too); any other non-finite value (``inf``, ``1e999``) is refused, and
so is a magnitude past :data:`MAX_FEATURE` (the trees compare features in float32, where ``1e308`` is infinite).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planlearn.errors import InputError, SourceLocation
from planlearn.io import read_capped
from planlearn.terrain.world.rover import ACTION_NAMES

ID_COLUMNS = ("field", "step")
LABEL_COLUMN = "action"
MISSING = ("", "nan", "NaN", "?")  # read as NaN; written as ""

MAX_FEATURE = 1e6  # a feature is a height, a slope or a pose (metres, radians): a million is no rover's


@dataclass(frozen=True, eq=False)
class Examples:
    """A loaded examples CSV: features (NaN = missing), action labels, and the field and step of each row.

    ``len(examples)`` is the number of rows.
    """

    X: np.ndarray
    """The features, one row per example (float, NaN where missing), columns in ``feature_names`` order."""
    y: np.ndarray
    """The action each example is labelled with (str), one per row."""
    feature_names: tuple[str, ...]
    """The feature columns' names."""
    fields: tuple[str, ...]
    """The id of the field each row was recorded on."""
    steps: np.ndarray
    """The step of its field's drive each row was recorded at (int)."""

    def __len__(self) -> int:
        return len(self.y)


def read_examples(path: str | Path) -> Examples:
    """Read and validate an examples CSV (``field``, ``step``, the features, ``action``).

    Args:
        path: the CSV file, as ``instruct`` or DAgger writes it.

    Returns:
        The examples.

    Raises:
        InputError: a file that cannot be read or has a mistake, naming the line (and column).
    """
    path = Path(path)
    try:
        text = read_capped(path, 4_000_000_000).decode("utf-8-sig")
    except FileNotFoundError:
        raise InputError(SourceLocation(str(path)), "no such examples file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read the examples: {exc}") from None
    reader = csv.reader(io.StringIO(text))
    try:
        rows = list(reader)
    except csv.Error as exc:  # a cell past the csv module's field size limit, say
        raise InputError(SourceLocation(str(path), reader.line_num), f"not a readable CSV line: {exc}") from None
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise InputError(SourceLocation(str(path), 1), "empty examples file: expected a header line")
    head = [h.strip() for h in rows[0]]
    for col in (*ID_COLUMNS, LABEL_COLUMN):
        if col not in head:
            raise InputError(SourceLocation(str(path), 1), f"header has no {col!r} column")
    for i, h in enumerate(head):
        if h in head[:i]:  # a model trained on two columns of one name could not tell them apart
            raise InputError(SourceLocation(str(path), 1, i + 1), f"header has {h!r} twice")
    names = tuple(h for h in head if h not in (*ID_COLUMNS, LABEL_COLUMN))
    if not names:
        raise InputError(SourceLocation(str(path), 1), "header names no feature columns")
    index = {h: i for i, h in enumerate(head)}
    feat_idx = [index[n] for n in names]
    X, y, fields, steps = [], [], [], []
    for lineno, row in enumerate(rows[1:], start=2):
        if not row or not any(cell.strip() for cell in row):
            continue
        if len(row) != len(head):
            raise InputError(SourceLocation(str(path), lineno), f"{len(row)} values, but the header has {len(head)}")
        values = []
        for i in feat_idx:
            cell = row[i].strip()
            if cell in MISSING:
                values.append(math.nan)
                continue
            try:
                value = float(cell)
            except ValueError:
                raise InputError(
                    SourceLocation(str(path), lineno, i + 1), f"{head[i]}: {cell!r} is not a number"
                ) from None
            if not math.isfinite(value):  # inf, 1e999, or a NaN spelt other than MISSING: no feature is infinite
                raise InputError(
                    SourceLocation(str(path), lineno, i + 1),
                    f"{head[i]}: {cell!r} is not a finite number (a missing value is an empty cell, nan or ?)",
                )
            if abs(value) > MAX_FEATURE:
                where = SourceLocation(str(path), lineno, i + 1)
                raise InputError(where, f"{head[i]}: {cell!r} is beyond ±{MAX_FEATURE:g} (features are metres, "
                                 "radians)")  # fmt: skip
            values.append(value)
        action = row[index[LABEL_COLUMN]].strip()
        if action not in ACTION_NAMES:
            raise InputError(
                SourceLocation(str(path), lineno, index[LABEL_COLUMN] + 1),
                f"unknown action {action!r}; known: {', '.join(ACTION_NAMES)}",
            )
        try:
            step = int(row[index["step"]])
        except ValueError:
            raise InputError(
                SourceLocation(str(path), lineno, index["step"] + 1), f"step {row[index['step']]!r} is not an integer"
            ) from None
        X.append(values)
        y.append(action)
        fields.append(row[index["field"]])
        steps.append(step)
    if not y:
        raise InputError(SourceLocation(str(path)), "no examples: the file has a header only")
    return Examples(np.array(X, dtype=np.float64), np.array(y), names, tuple(fields), np.array(steps))


def concat_examples(*parts: Examples) -> Examples:
    """Rows of several example sets with the same columns, in order."""
    names = parts[0].feature_names
    for p in parts[1:]:
        if p.feature_names != names:
            raise ValueError("example sets with different feature columns cannot be combined")
    return Examples(
        np.vstack([p.X for p in parts]),
        np.concatenate([p.y for p in parts]),
        names,
        tuple(f for p in parts for f in p.fields),
        np.concatenate([p.steps for p in parts]),
    )


def read_example_sets(paths: Sequence[str | Path]) -> Examples:
    """Several examples CSVs (e.g. ``terrain instruct``'s and ``terrain dagger``'s) as one set, rows in order; a
    file whose feature columns are not the first file's is an ``InputError`` naming it."""
    if not paths:
        raise ValueError("no examples files")
    parts = [read_examples(p) for p in paths]
    for path, part in zip(paths[1:], parts[1:], strict=True):
        if part.feature_names != parts[0].feature_names:
            raise InputError(
                SourceLocation(str(path), 1), f"its feature columns are not those of {paths[0]}: cannot combine them"
            )
    return concat_examples(*parts)
