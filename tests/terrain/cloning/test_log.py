"""The examples writer's per-field log (``cloning.collect.read_log``) is read whatever an interrupt or a disk left
in it: whole entries are kept, torn or corrupt lines skipped — never an exception (fuzzed with hypothesis)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.terrain.cloning.collect import read_log

TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=200)  # anything UTF-8 can hold


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("log")


def log_lines() -> st.SearchStrategy[tuple[str, str | None]]:
    """(line, the field it logs whole or None): entries as the writer appends them (json.dumps of an entry, so
    ASCII on one line), whole or torn at any character, and random text."""
    entry = st.fixed_dictionaries(
        {"field": st.text(max_size=10), "examples": st.integers(0, 99)},
        optional={"field_sha256": st.text("0123456789abcdef", max_size=16), "x": st.floats()},
    )
    whole = entry.map(lambda e: (json.dumps(e), str(e["field"])))
    torn = st.tuples(entry.map(json.dumps), st.integers(0, 60)).map(lambda t: (t[0][: min(t[1], len(t[0]) - 1)], None))
    return st.one_of(whole, torn, TEXT.map(lambda t: (t, None)))


@fuzz(300)
@given(st.lists(log_lines(), max_size=8), st.booleans())
def test_read_log_tolerates_torn_lines(scratch: Path, lines: list[tuple[str, str | None]], newline: bool) -> None:
    path = scratch / "log.jsonl"
    path.write_text("\n".join(line for line, _ in lines) + ("\n" if newline else ""), encoding="utf-8")
    done = read_log(path)
    assert all(isinstance(v, dict) and "field" in v for v in done.values())
    assert {field for _, field in lines if field is not None} <= set(done), "every whole entry is read"


@pytest.mark.parametrize(
    "data",
    [
        b"[" * 3000 + b"]" * 3000 + b"\n",  # nested past Python's parser (RecursionError if parsed)
        '{"field": "a"}\n{"field": "\u00e9'.encode()[:-1],  # torn inside a UTF-8 character
        b"1" * 5000 + b"\n",  # an integer past Python's 4300 digits (ValueError if parsed)
        b"\xff\xfe garbage\n",  # not UTF-8 at all
    ],
    ids=["deep", "torn-utf8", "long-int", "not-utf8"],
)
def test_read_log_survives_a_corrupt_line(scratch: Path, data: bytes) -> None:
    path = scratch / "corrupt.jsonl"
    path.write_bytes(b'{"field": "kept"}\n' + data + b'\n{"field": "after"}\n')
    assert {"kept", "after"} <= set(read_log(path))


@fuzz(300)
@given(st.binary(max_size=200))
def test_read_log_of_random_bytes(scratch: Path, data: bytes) -> None:
    path = scratch / "bytes.jsonl"
    path.write_bytes(data)
    assert all("field" in entry for entry in read_log(path).values())
