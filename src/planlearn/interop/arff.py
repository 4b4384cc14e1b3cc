"""Training examples as ARFF, Weka's Attribute-Relation File Format (the paper trains J48 in Weka).

Every feature is a ``NUMERIC`` attribute, the action is the nominal class (last, as Weka expects), missing
values are ``?``. The class lists all eight actions in their fixed order whatever a file contains, so the
headers of a training and a test file always agree (Weka refuses to apply a model to a file whose class
attribute differs). The ``field``/``step`` columns are left out by default: as attributes J48 would split on
them; ``include_ids=True`` writes them as a ``STRING`` and a ``NUMERIC`` attribute for bookkeeping (remove them
in Weka with ``weka.filters.unsupervised.attribute.Remove -R 1,2`` before training).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from planlearn.io import atomic_write_text
from planlearn.terrain.world.rover import ACTION_NAMES

DEFAULT_RELATION = "planlearn-terrain-examples"
# Characters that end an unquoted ARFF token (Weka's ArffLoader tokenizer) or start a comment.
_NEEDS_QUOTES = re.compile(r"[\s,{}%'\"\\]")


class ExampleTable(Protocol):
    """What ARFF export needs of a table: ``planlearn.terrain.learning.examples.Examples`` is one."""

    @property
    def X(self) -> np.ndarray: ...
    @property
    def y(self) -> np.ndarray: ...
    @property
    def feature_names(self) -> tuple[str, ...]: ...
    @property
    def fields(self) -> tuple[str, ...]: ...
    @property
    def steps(self) -> np.ndarray: ...


@dataclass(frozen=True)
class ArffSummary:
    path: str
    rows: int
    attributes: int  # including the class
    missing: int  # cells written as ?


def quote(name: str) -> str:
    """An ARFF name or nominal/string value, single-quoted (with \\ escapes) when it must be."""
    if name and not _NEEDS_QUOTES.search(name) and name != "?" and not name.startswith("@"):
        return name
    escaped = name.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n").replace("\r", "\\r")
    return f"'{escaped}'"


def _number(value: float) -> str:
    if math.isnan(value):
        return "?"
    if math.isinf(value):
        return "Infinity" if value > 0 else "-Infinity"  # what Java's Double.parseDouble (Weka) reads
    return repr(float(value))


def arff_text(
    table: ExampleTable,
    relation: str = DEFAULT_RELATION,
    include_ids: bool = False,
    classes: Sequence[str] = ACTION_NAMES,
    comments: Sequence[str] = (),
) -> str:
    """The ARFF document of an example table."""
    unknown = sorted(set(map(str, table.y)) - set(classes))
    if unknown:
        raise ValueError(f"actions not among the class values: {', '.join(unknown)}")
    if len(set(table.feature_names)) != len(table.feature_names):
        raise ValueError("feature names must be unique")
    lines = [f"% {c}" for c in comments]
    lines += [f"@RELATION {quote(relation)}", ""]
    if include_ids:
        lines += ["@ATTRIBUTE field STRING", "@ATTRIBUTE step NUMERIC"]
    lines += [f"@ATTRIBUTE {quote(name)} NUMERIC" for name in table.feature_names]
    lines += ["@ATTRIBUTE action {" + ",".join(quote(c) for c in classes) + "}", "", "@DATA"]
    X = np.asarray(table.X, dtype=np.float64).reshape(len(table.y), len(table.feature_names))
    for i, row in enumerate(X.tolist()):
        cells = [_number(v) for v in row]
        if include_ids:
            cells = [quote(str(table.fields[i])), str(int(table.steps[i])), *cells]
        cells.append(quote(str(table.y[i])))
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def write_arff(
    source: str | Path | ExampleTable,
    out: str | Path,
    relation: str | None = None,
    include_ids: bool = False,
) -> ArffSummary:
    """Write the examples of a CSV (as ``planlearn terrain instruct`` writes it) or of a loaded table as ARFF.

    A CSV is read and validated by ``planlearn.terrain.learning.examples.read_examples`` (its errors name line and
    column).
    The relation defaults to ``planlearn-terrain-examples``.
    """
    if isinstance(source, str | Path):
        from planlearn.terrain.learning.examples import read_examples

        table: ExampleTable = read_examples(source)
        origin = f"converted from {Path(source).name} by planlearn"
    else:
        table, origin = source, "written by planlearn"
    comments = [
        f"Terrain training examples, {origin}: one row per step of the instructor's path.",
        "Features are numeric, missing values are ?; the class is the action taken.",
    ]
    text = arff_text(table, relation or DEFAULT_RELATION, include_ids, comments=comments)
    atomic_write_text(out, text)
    missing = int(np.isnan(np.asarray(table.X, dtype=np.float64)).sum())
    n_attr = len(table.feature_names) + 1 + (2 if include_ids else 0)
    return ArffSummary(str(out), len(table.y), n_attr, missing)
