"""Fuzzing the interop readers: every input to ``read_heightmap`` (PNG) and ``read_ply`` (and a point cloud to
``reconstruct``) is either read correctly or refused with the error its API documents (``InputError`` naming the
file; ``ReconstructionError`` for a cloud), never another exception, and never a warning from unguarded arithmetic.

Inputs: random bytes, other formats' magic numbers, mutated valid files, declared sizes and counts that would
allocate without bound, and valid files holding absurd values (NaN, inf, 1e38, 1e308).

``PLANLEARN_FUZZ_EXAMPLES=5000 .venv/bin/python -m pytest -q tests/interop/test_fuzz_readers.py`` runs longer; the
default keeps each test to a few seconds.
"""

from __future__ import annotations

import io
import struct
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fuzzing import fuzz
from planlearn.errors import InputError
from planlearn.interop.heightmap import HeightMapConfig, read_heightmap
from planlearn.interop.ply import SCALAR_TYPES, PointCloud, read_ply, write_ply
from planlearn.interop.pointcloud import PostGrid, ReconstructConfig, ReconstructionError, reconstruct
from planlearn.terrain.world.stepfield import DEFAULT_LIMITS, StepField

FUZZ = fuzz(150)
MAGIC = [
    b"\x89PNG\r\n\x1a\n",
    b"GIF89a",
    b"BM",
    b"II*\x00",
    b"MM\x00*",
    b"P5\n",
    b"\xff\xd8\xff",
    b"RIFF",
    b"ply\n",
    b"",
]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("interop-fuzz")


def _within_limits(field: StepField) -> None:
    h = field.heights_m
    assert np.isfinite(h).all() and h.min() >= 0 and h.max() <= DEFAULT_LIMITS.max_height_m
    assert field.rows <= DEFAULT_LIMITS.max_rows and field.cols <= DEFAULT_LIMITS.max_cols


def _mutate(data: bytes, edits: list[tuple[int, int, int]]) -> bytes:
    """Each edit (kind, position, value): flip a byte, insert one, delete one, or truncate."""
    out = bytearray(data)
    for kind, at, value in edits:
        i = at % (len(out) + 1)
        if kind == 0 and i < len(out):
            out[i] ^= value or 1
        elif kind == 1:
            out.insert(i, value)
        elif kind == 2 and i < len(out):
            del out[i]
        elif kind == 3:
            del out[i:]
    return bytes(out)


_edits = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 1 << 16), st.integers(0, 255)), min_size=1, max_size=4)


# ---- PNG ----------------------------------------------------------------------------------------------------
def _read_png_or_refuse(path: Path, data: bytes, config: HeightMapConfig) -> StepField | None:
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # numpy overflow or invalid casts: unguarded arithmetic
        try:
            field = read_heightmap(path, config)
        except InputError as exc:
            assert exc.location.path == str(path)
            return None
    _within_limits(field)
    return field


def _image_bytes(levels: np.ndarray, mode: str) -> bytes:
    from PIL import Image

    if mode == "I;16":
        img = Image.fromarray(levels.astype(np.uint16))
    else:
        img = Image.fromarray((levels % 256).astype(np.uint8)).convert(mode)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def _with_declared_size(png: bytes, width: int, height: int) -> bytes:
    """The PNG with its header (IHDR, the first chunk) declaring another size, its checksum made right."""
    chunk = b"IHDR" + struct.pack(">II", width, height) + png[24:29]
    return png[:8] + struct.pack(">I", 13) + chunk + struct.pack(">I", zlib.crc32(chunk)) + png[33:]


_levels = arrays(np.int64, st.tuples(st.integers(1, 6), st.integers(1, 6)), elements=st.integers(0, 65535))
_modes = st.sampled_from(["L", "LA", "RGB", "RGBA", "P", "1", "I;16"])
_scale_config = HeightMapConfig(height_scale_m=0.001)


@FUZZ
@given(magic=st.sampled_from(MAGIC), data=st.binary(max_size=300))
def test_png_random_bytes(workdir: Path, magic: bytes, data: bytes) -> None:
    _read_png_or_refuse(workdir / "bytes.png", magic + data, _scale_config)


@FUZZ
@given(levels=_levels, mode=_modes, edits=_edits)
def test_png_mutated_valid_images(
    workdir: Path, levels: np.ndarray, mode: str, edits: list[tuple[int, int, int]]
) -> None:
    _read_png_or_refuse(workdir / "mutated.png", _mutate(_image_bytes(levels, mode), edits), _scale_config)


@FUZZ
@given(levels=_levels, width=st.integers(0, 2**31 - 1), height=st.integers(0, 2**31 - 1))
def test_png_declaring_any_size(workdir: Path, levels: np.ndarray, width: int, height: int) -> None:
    """A header may declare billions of pixels: refused before they are decoded, never a MemoryError."""
    data = _with_declared_size(_image_bytes(levels, "I;16"), width, height)
    _read_png_or_refuse(workdir / "sized.png", data, _scale_config)


@FUZZ
@given(
    levels=_levels,
    scale=st.floats(1e-300, 1e300),
    min_height=st.one_of(st.just(0.0), st.floats(0, 1e300)),
    unit=st.one_of(st.none(), st.floats(1e-12, 1e12)),
    reduce=st.sampled_from(["median", "max", "mean"]),
)
def test_png_valid_images_at_absurd_scales(
    workdir: Path, levels: np.ndarray, scale: float, min_height: float, unit: float | None, reduce: str
) -> None:
    """Heights that fit the field's limits are read as the grey levels say; any other is refused, naming a post; a
    setting past its range (a grey level of more than a metre, a floor a kilometre up) is refused, naming it."""
    in_range = scale <= 1.0 and min_height <= 1000.0 and (unit is None or unit <= 10.0)
    try:
        config = HeightMapConfig(
            height_scale_m=scale, min_height_m=min_height, unit_m=unit, reduce=reduce, orientation="rows"
        )
    except ValueError as exc:
        assert not in_range and str(exc).startswith("HeightMapConfig."), exc
        return
    assert in_range, "a setting past its range is refused"
    field = _read_png_or_refuse(workdir / "scaled.png", _image_bytes(levels, "I;16"), config)
    with np.errstate(over="ignore"):
        expected = min_height + levels.astype(np.float64) * scale
    if unit is None and np.isfinite(expected).all() and expected.max() <= DEFAULT_LIMITS.max_height_m:
        assert field is not None and np.array_equal(field.heights_m, np.round(expected, 9))
    elif np.isfinite(expected).all() and expected.min() > DEFAULT_LIMITS.max_height_m + (unit or 0):
        assert field is None


# ---- PLY ----------------------------------------------------------------------------------------------------
def _read_ply_or_refuse(path: Path, data: bytes) -> PointCloud | None:
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            cloud = read_ply(path)
        except InputError as exc:
            assert exc.location.path == str(path)
            return None
    assert cloud.points.ndim == 2 and cloud.points.shape[1] == 3 and np.isfinite(cloud.points).all()
    return cloud


_type_names = st.sampled_from(sorted(SCALAR_TYPES))
_count_types = st.one_of(st.sampled_from(["uchar", "char", "ushort", "int", "uint32"]), _type_names)  # floats: bad
_property = st.one_of(
    st.tuples(st.just("scalar"), _type_names, st.sampled_from(["x", "y", "z", "red", "nx"])),
    st.tuples(st.just("list"), st.tuples(_count_types, _type_names), st.sampled_from(["vertex_indices", "x", "k"])),
)
_element = st.tuples(
    st.sampled_from(["vertex", "face", "camera", "edge"]),
    st.one_of(st.integers(0, 4), st.sampled_from([2**31, 2**64 + 1, 10**30])),
    st.one_of(
        st.lists(_property, max_size=5, unique_by=lambda p: p[2]),
        st.lists(_property, max_size=5),  # may repeat a name
    ),
)
_ascii_token = st.one_of(
    st.integers(-3, 300).map(str),
    st.floats(-1e6, 1e6).map(repr),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e38", "1e999", "1_000", "0x10", "x3", "3.", "+.5", "-1"]),
)


def _ascii_record(draw: st.DrawFn, props: list[tuple[str, object, str]]) -> str:
    tokens = []
    for kind, _, _ in props:
        if kind == "list":
            n = draw(st.integers(0, 3))
            tokens.append(draw(st.sampled_from([str(n), str(n), "-1", "2.5", "nan"])))
            tokens += [draw(_ascii_token) for _ in range(n)]
        else:
            tokens.append(draw(_ascii_token))
    return " ".join(tokens)


def _binary_record(draw: st.DrawFn, props: list[tuple[str, object, str]], order: str) -> bytes:
    out = b""
    for kind, types, _ in props:
        if kind == "list":
            count_type, item_type = (SCALAR_TYPES[t] for t in types)  # type: ignore[union-attr]
            n = draw(st.integers(-1, 3))
            with np.errstate(over="ignore"):
                out += np.array([n]).astype(order + count_type).tobytes()
            out += draw(st.binary(min_size=max(n, 0) * np.dtype(item_type).itemsize, max_size=64))
        else:
            out += draw(st.binary(min_size=np.dtype(SCALAR_TYPES[types]).itemsize, max_size=8))  # type: ignore[index]
    return out


@st.composite
def _ply_files(draw: st.DrawFn) -> bytes:
    """A header of random elements and properties (often a readable vertex), then a body of records that match it
    (mostly), with random numbers: ASCII lines of number-like tokens, or binary bytes."""
    fmt = draw(st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian"]))
    elements = draw(st.lists(_element, min_size=1, max_size=3))
    if draw(st.integers(0, 2)):  # mostly a well-formed vertex, so that reading gets past the header more often
        elements.insert(draw(st.integers(0, len(elements))), ("vertex", draw(st.integers(0, 5)), [
            ("scalar", draw(st.sampled_from(["float", "double", "int", "uchar"])), a) for a in "xyz"]))  # fmt: skip
    head = ["ply", f"format {fmt} 1.0", "comment fuzz end_header in a comment"]
    for name, count, props in elements:
        head.append(f"element {name} {count}")
        for kind, types, prop in props:
            head.append(f"property {types} {prop}" if kind == "scalar" else f"property list {' '.join(types)} {prop}")
    text = ("\n".join(head) + "\nend_header\n").encode("ascii")
    order = ">" if fmt == "binary_big_endian" else "<"
    body = []
    for _, count, props in elements:
        for _ in range(min(count, 5)):
            if fmt == "ascii":
                body.append((_ascii_record(draw, props) + "\n").encode("ascii"))
            else:
                body.append(_binary_record(draw, props, order))
    data = text + b"".join(body)
    return data[: draw(st.integers(len(text), len(data)))] if draw(st.booleans()) else data


@FUZZ
@given(magic=st.sampled_from([b"ply\n", b"ply\r\n", b"ply\nformat ascii 1.0\n", b""]), data=st.binary(max_size=300))
def test_ply_random_bytes(workdir: Path, magic: bytes, data: bytes) -> None:
    _read_ply_or_refuse(workdir / "bytes.ply", magic + data)


@FUZZ
@given(data=_ply_files())
def test_ply_random_headers_and_bodies(workdir: Path, data: bytes) -> None:
    _read_ply_or_refuse(workdir / "structured.ply", data)


@FUZZ
@given(
    points=arrays(np.float64, st.tuples(st.integers(0, 8), st.just(3)), elements=st.floats(-1e3, 1e3)),
    binary=st.booleans(),
    dtype=st.sampled_from(["float32", "float64"]),
    edits=_edits,
)
def test_ply_mutated_valid_files(
    workdir: Path, points: np.ndarray, binary: bool, dtype: str, edits: list[tuple[int, int, int]]
) -> None:
    path = workdir / "valid.ply"
    write_ply(path, points, binary=binary, dtype=dtype, properties={"intensity": np.arange(len(points))})
    _read_ply_or_refuse(path, _mutate(path.read_bytes(), edits))


_coordinates = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e38, -1e38, 1e308, np.nan, np.inf, -np.inf, 5e-324]),
)


@FUZZ
@given(
    points=arrays(np.float64, st.tuples(st.integers(1, 8), st.just(3)), elements=_coordinates),
    fmt=st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian"]),
)
def test_ply_with_any_coordinates_is_read_exactly_or_refused(workdir: Path, points: np.ndarray, fmt: str) -> None:
    """Finite coordinates are read bit for bit; a NaN or infinite one is refused, at its line in ASCII."""
    head = f"ply\nformat {fmt} 1.0\nelement vertex {len(points)}\n" + "".join(f"property double {a}\n" for a in "xyz")
    head += "end_header\n"
    if fmt == "ascii":
        body = "".join(" ".join(repr(float(v)) for v in row) + "\n" for row in points).encode("ascii")
    else:
        body = points.astype(("<" if fmt.endswith("little_endian") else ">") + "f8").tobytes()
    cloud = _read_ply_or_refuse(workdir / "values.ply", head.encode("ascii") + body)
    finite = np.isfinite(points).all(axis=1)
    if finite.all():
        assert cloud is not None and np.array_equal(cloud.points, points)
        return
    assert cloud is None
    if fmt == "ascii":
        with pytest.raises(InputError) as caught:
            read_ply(workdir / "values.ply")
        assert caught.value.location.line == 8 + int(np.argmin(finite))  # 7 header lines, then one per vertex


@FUZZ
@given(
    points=arrays(np.float64, st.tuples(st.integers(0, 60), st.just(3)), elements=_coordinates),
    origin=st.tuples(*[st.floats(-1e300, 1e300)] * 3),
    yaw=st.floats(-1e6, 1e6),
    fill=st.sampled_from(["nearest", "floor", "error"]),
    unit=st.one_of(st.none(), st.floats(1e-6, 10)),
)
def test_reconstruct_from_any_cloud_is_a_field_within_limits_or_refused(
    points: np.ndarray, origin: tuple[float, float, float], yaw: float, fill: str, unit: float | None
) -> None:
    # Points spread over a 3 × 2 grid's central squares often enough to see posts, at absurd heights as well.
    points = points.copy()
    points[:, :2] = np.where(np.abs(points[:, :2]) < 1, points[:, :2] * 0.15, points[:, :2])
    grid = PostGrid(3, 2, origin_m=origin, yaw_rad=yaw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            result = reconstruct(points, grid, ReconstructConfig(min_points=1, fill=fill, unit_m=unit))
        except ReconstructionError:
            return
    _within_limits(result.field)
