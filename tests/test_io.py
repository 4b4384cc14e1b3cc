"""Atomic writes leave the old file or the new one, with ordinary permissions; read_json reads strict JSON or says
where it is not (fuzzed with hypothesis: PLANLEARN_FUZZ_EXAMPLES=N for longer runs)."""

from __future__ import annotations

import json
import math
import os

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.errors import InputError
from planlearn.io import atomic_write_json, atomic_write_text, read_json


def test_atomic_write_replaces_whole_files(tmp_path) -> None:
    p = tmp_path / "sub" / "a.json"
    atomic_write_json(p, {"x": 1})
    atomic_write_json(p, {"x": 2})
    assert json.loads(p.read_text()) == {"x": 2}
    assert [f.name for f in p.parent.iterdir()] == ["a.json"]  # no temporary files left behind
    umask = os.umask(0)
    os.umask(umask)
    assert p.stat().st_mode & 0o777 == 0o666 & ~umask


def test_a_failed_write_keeps_the_old_file(tmp_path) -> None:
    p = tmp_path / "a.txt"
    atomic_write_text(p, "old")
    with pytest.raises(TypeError):
        atomic_write_text(p, 3)  # type: ignore[arg-type]
    assert p.read_text() == "old" and len(list(tmp_path.iterdir())) == 1


def test_read_json_errors_name_file_and_position(tmp_path) -> None:
    p = tmp_path / "bad.json"
    p.write_text('{"a": 1,\n "b": }')
    with pytest.raises(InputError, match=r"bad\.json:2:7"):
        read_json(p)
    with pytest.raises(InputError, match="no such file"):
        read_json(tmp_path / "none.json")


# ---- read_json: strict, depth-limited, every problem one InputError ------------------------------------------
def test_read_json_refuses_nan_and_infinity_unless_allowed(tmp_path) -> None:
    p = tmp_path / "nan.json"
    p.write_text('{"a": [1,\n  NaN], "s": "NaN in a string is text"}')
    with pytest.raises(InputError, match=r"nan\.json:2:3: not valid JSON: NaN \(expected a finite number\)"):
        read_json(p)
    assert math.isnan(read_json(p, allow_nan=True)["a"][1])
    p.write_text('{"x": "-Infinity", "y": -Infinity}')
    with pytest.raises(InputError, match=r":1:25: not valid JSON: -Infinity"):
        read_json(p)
    p.write_text("[1.5, 1e400]")
    with pytest.raises(InputError, match=r":1:7: the number 1e400 is too large for a float"):
        read_json(p)
    assert read_json(p, allow_nan=True) == [1.5, math.inf]


def test_read_json_refuses_deep_nesting(tmp_path) -> None:
    p = tmp_path / "deep.json"
    p.write_text('{"s": "' + "[" * 5000 + '", "a": ' + "[" * 3000 + "]" * 3000 + "}")
    with pytest.raises(InputError, match=r"deep\.json:1:5615: JSON nested deeper than 600 levels"):
        read_json(p)  # the brackets inside the string do not count
    p.write_text("[" * 600 + "]" * 600)
    assert read_json(p) == read_json(p, max_depth=600)
    with pytest.raises(InputError, match="deeper than 10 levels"):
        read_json(p, max_depth=10)


def test_read_json_refuses_what_it_cannot_read(tmp_path) -> None:
    (tmp_path / "bin.json").write_bytes(b'{"a": "\xff"}')
    with pytest.raises(InputError, match=r"bin\.json: not UTF-8 text: invalid start byte at byte 7"):
        read_json(tmp_path / "bin.json")
    (tmp_path / "dir.json").mkdir()
    with pytest.raises(InputError, match=r"dir\.json: not a regular file \(a directory"):
        read_json(tmp_path / "dir.json")
    (tmp_path / "int.json").write_text("1" * 5000)
    with pytest.raises(InputError, match=r"int\.json: not readable JSON: Exceeds the limit"):
        read_json(tmp_path / "int.json")


def test_results_planlearn_writes_with_nan_still_load(tmp_path) -> None:
    # atomic_write_json writes NaN as NaN (an evaluation's poses after a physics failure): readers of such results
    # pass allow_nan=True
    atomic_write_json(tmp_path / "r.json", {"path": [[0.0, math.nan, 0.0]]})
    assert math.isnan(read_json(tmp_path / "r.json", allow_nan=True)["path"][0][1])


FINITE_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False, allow_infinity=False) | st.text(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(), inner, max_size=4),
    max_leaves=25,
)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory):
    return tmp_path_factory.mktemp("json")


@fuzz(300)
@given(st.binary(max_size=300))
def test_read_json_of_random_bytes(scratch, data: bytes) -> None:
    p = scratch / "random.json"
    p.write_bytes(data)
    try:
        value = read_json(p)
    except InputError as exc:
        assert str(exc).startswith(str(p))
        return
    assert value == json.loads(data.decode("utf-8"))


@fuzz(300)
@given(FINITE_JSON, st.sampled_from([None, 2]))
def test_read_json_reads_what_json_writes(scratch, value, indent: int | None) -> None:
    p = scratch / "value.json"
    p.write_text(json.dumps(value, indent=indent), encoding="utf-8")
    assert read_json(p) == value


@fuzz(300)
@given(st.text(alphabet='[]{}":,0123456789.eE-+ \n\\aNInfity', max_size=300), st.integers(1, 50))
def test_read_json_of_json_like_text(scratch, text: str, depth: int) -> None:
    p = scratch / "text.json"
    p.write_text(text, encoding="utf-8")
    for kwargs in ({}, {"allow_nan": True}, {"max_depth": depth}):
        try:
            read_json(p, **kwargs)
        except InputError as exc:
            assert str(exc).startswith(str(p))


def test_a_write_the_system_refuses_names_the_file(tmp_path, monkeypatch) -> None:
    import errno
    import os

    from planlearn.io import atomic_write_bytes

    def too_large(fd: int) -> None:
        raise OSError(errno.EFBIG, "File too large")

    monkeypatch.setattr(os, "fsync", too_large)
    with pytest.raises(OSError, match="File too large") as info:
        atomic_write_bytes(tmp_path / "out.json", b"{}")
    assert info.value.filename == str(tmp_path / "out.json") and not list(tmp_path.iterdir())


def test_a_file_that_is_no_regular_file_is_refused_unread(tmp_path) -> None:
    import os

    from planlearn.errors import InputError
    from planlearn.io import read_json

    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)  # opening it would wait for a writer: refused before it is opened
    for path in ("/dev/zero", fifo, tmp_path):
        with pytest.raises(InputError, match="not a regular file"):
            read_json(path)


def test_a_loop_of_links_is_an_os_error_naming_it(tmp_path) -> None:
    import errno

    from planlearn.io import file_identity, real_path
    from planlearn.locks import lock_path

    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    for call in (real_path, file_identity, lock_path):
        with pytest.raises(OSError) as info:
            call(tmp_path / "a")
        assert info.value.errno == errno.ELOOP and info.value.filename == str(tmp_path / "a")


def test_an_output_that_is_a_device_is_never_replaced(tmp_path) -> None:
    import os

    from planlearn.io import atomic_write_bytes

    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    with pytest.raises(OSError, match="not a regular file"):
        atomic_write_bytes(fifo, b"{}")
    assert not fifo.is_file() and fifo.exists(), "the pipe is still a pipe"
