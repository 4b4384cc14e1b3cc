"""Fuzzing the step-field CSV reader: every input is either read correctly or refused with an ``InputError`` that
names the file (and, for a bad height, its line and column), never another exception.

``PLANLEARN_FUZZ_EXAMPLES=5000 .venv/bin/python -m pytest -q tests/terrain/world/test_stepfield_fuzz.py`` runs
longer; the default keeps each test to a few seconds.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fuzzing import fuzz
from planlearn.errors import InputError
from planlearn.terrain.world.stepfield import (
    DEFAULT_LIMITS,
    FieldConfig,
    StepField,
    generate,
    read_csv,
    write_csv,
)

FUZZ = fuzz(150)

# Characters a CSV of heights has, and the ones float() also takes: '_' separators, nan/inf, hex, other scripts'
# digits, odd whitespace and line breaks, a byte-order mark, NUL.
CSV_CHARS = "0123456789.,-+eE \n#_naifxIN\t\r\u00a0\ufeff\x00\u0661\uff11\x0b\u2028"
ABSURD = ["1e18", "1_000", "nan", "-inf", "Infinity", "0x10", "1e400", "-0.0", "5.0000001", "1e-400", "", " ", "0.1.2"]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("csv-fuzz")


def _read_or_refuse(path: Path, data: bytes) -> StepField | None:
    """The field, or None when refused with an InputError naming the file; any other exception fails the test."""
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning is arithmetic nobody guarded
        try:
            field = read_csv(path)
        except InputError as exc:
            assert exc.location.path == str(path) and str(exc).startswith(str(path))
            return None
    heights = field.heights_m
    assert np.isfinite(heights).all() and heights.min() >= 0 and heights.max() <= DEFAULT_LIMITS.max_height_m
    assert field.rows <= DEFAULT_LIMITS.max_rows and field.cols <= DEFAULT_LIMITS.max_cols
    return field


@FUZZ
@given(data=st.binary(max_size=400))
def test_random_bytes(workdir: Path, data: bytes) -> None:
    _read_or_refuse(workdir / "bytes.csv", data)


@FUZZ
@given(text=st.text(alphabet=CSV_CHARS, max_size=200))
def test_random_csv_like_text(workdir: Path, text: str) -> None:
    _read_or_refuse(workdir / "text.csv", text.encode("utf-8"))


@FUZZ
@given(
    pattern=st.sampled_from(["random", "rubble", "diagonal-hill"]),
    seed=st.integers(0, 50),
    edits=st.lists(
        st.tuples(
            st.sampled_from(["token", "insert", "delete", "line"]), st.integers(0, 10_000), st.sampled_from(ABSURD)
        ),
        min_size=1,
        max_size=4,
    ),
)
def test_mutated_valid_files(workdir: Path, pattern: str, seed: int, edits: list[tuple[str, int, str]]) -> None:
    path = workdir / "mutated.csv"
    write_csv(generate(pattern, seed, FieldConfig(rows_per_pallet=4, cols=5)), path)
    text = path.read_text()
    for kind, at, payload in edits:
        if kind == "token":  # one height replaced by an absurd value
            cells = text.split(",")
            i = at % len(cells)
            cells[i] = payload + ("\n" + cells[i].split("\n", 1)[1] if "\n" in cells[i] else "")
            text = ",".join(cells)
        elif kind == "insert":
            i = at % (len(text) + 1)
            text = text[:i] + payload + text[i:]
        elif kind == "delete" and text:
            i = at % len(text)
            text = text[:i] + text[i + 1 :]
        else:  # a line repeated (ragged or longer) or dropped
            lines = text.splitlines()
            i = at % len(lines)
            lines.insert(i, lines[i] + ("," + payload if payload else ""))
            text = "\n".join(lines) + "\n"
    _read_or_refuse(path, text.encode())


_heights = st.one_of(
    st.floats(0, DEFAULT_LIMITS.max_height_m),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5.0, 5.000000000000001, 1e18, 1e308, 5e-324, -1e-300]),
)


@FUZZ
@given(
    heights=arrays(np.float64, st.tuples(st.integers(1, 6), st.integers(1, 6)), elements=_heights),
    style=st.sampled_from(["repr", "g", "e", "padded"]),
)
def test_grids_of_any_float_are_read_exactly_or_refused_at_the_first_bad_height(
    workdir: Path, heights: np.ndarray, style: str
) -> None:
    """Admitted heights are read as written; otherwise the error points at the first refused one."""
    fmt = {"repr": repr, "g": lambda v: f"{v:g}", "e": lambda v: f"{v:.17e}", "padded": lambda v: f" {v!r} "}[style]
    rows = [[fmt(float(v)) for v in row] for row in heights]
    path = workdir / "grid.csv"
    field = _read_or_refuse(path, ("\n".join(",".join(r) for r in rows) + "\n").encode())
    written = np.array([[float(t) for t in row] for row in rows])
    ok = np.isfinite(written) & (written >= 0) & (written <= DEFAULT_LIMITS.max_height_m)
    if ok.all():
        assert field is not None and np.array_equal(field.heights_m, written)
        return
    assert field is None
    r, c = (int(i) for i in np.argwhere(~ok)[0])
    with pytest.raises(InputError) as caught:
        read_csv(path)
    line = ",".join(rows[r])
    column = sum(len(t) + 1 for t in rows[r][:c]) + len(rows[r][c]) - len(rows[r][c].lstrip()) + 1
    assert (caught.value.location.line, caught.value.location.column) == (r + 1, column), line
