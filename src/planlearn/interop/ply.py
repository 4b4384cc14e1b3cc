"""PLY point clouds (the Stanford polygon format, as range scanners and point-cloud tools write it).

Reads ``ascii`` and ``binary_little_endian`` (and ``binary_big_endian``) files with numpy alone: the header is
parsed line by line, scalar-only elements are read in one ``np.frombuffer`` (binary) or one float conversion
(ASCII), elements with list properties (faces of a mesh) are stepped over. Only the ``vertex`` element is
kept: ``x y z`` as the points and its other scalar properties (intensity, colour, ...) by name. Nothing in a
file is evaluated. Every problem is an ``InputError`` naming the file, and the line for header and ASCII lines;
so is a NaN or infinite coordinate (no frame or field can be made of one), and a number float() reads but no PLY
writer means ("1_000").
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planlearn.errors import InputError, SourceLocation
from planlearn.interop._files import atomic_write_bytes, read_user_bytes

# PLY's scalar type names (both spellings) → numpy kinds; byte order is added per file.
SCALAR_TYPES: dict[str, str] = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
BYTE_ORDER: dict[str, str | None] = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
_WRITE_TYPES = {"float32": "float", "float64": "double"}


@dataclass(frozen=True)
class PlyProperty:
    name: str
    dtype: str  # numpy kind, e.g. "f4"; of the items for a list property
    count_dtype: str | None = None  # list properties: the kind of the item count
    line: int = 0


@dataclass(frozen=True)
class PlyElement:
    name: str
    count: int
    properties: tuple[PlyProperty, ...]
    line: int = 0

    @property
    def scalar(self) -> bool:
        return all(p.count_dtype is None for p in self.properties)


@dataclass(frozen=True)
class PlyHeader:
    format: str
    elements: tuple[PlyElement, ...]
    comments: tuple[str, ...]
    lines: int  # header lines including ``end_header``
    data_offset: int  # bytes before the body


@dataclass(frozen=True, eq=False)
class PointCloud:
    """Points ``(n, 3)`` in the file's frame (float64) and the vertices' other scalar properties by name."""

    points: np.ndarray
    properties: Mapping[str, np.ndarray] = field(default_factory=dict)
    comments: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=np.float64).reshape(-1, 3)
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)

    def __len__(self) -> int:
        return len(self.points)


# ---- reading -----------------------------------------------------------------------------------------------
def read_ply(path: str | Path) -> PointCloud:
    """The vertices of a PLY file as a point cloud."""
    path = Path(path)
    raw = read_user_bytes(path, "PLY")
    header = parse_header(raw, str(path))
    vertex = next((e for e in header.elements if e.name == "vertex"), None)
    if vertex is None:
        raise InputError(SourceLocation(str(path)), "has no 'vertex' element: no points")
    names = [p.name for p in vertex.properties]
    for axis in "xyz":
        if axis not in names:
            raise InputError(SourceLocation(str(path), vertex.line), f"the vertex element has no {axis!r} property")
        if vertex.properties[names.index(axis)].count_dtype is not None:
            raise InputError(SourceLocation(str(path), vertex.line), f"vertex property {axis!r} is a list")
    read = _read_ascii if header.format == "ascii" else _read_binary
    # A signalling NaN in a binary file warns when cast to float64; it is refused with the other NaNs just below.
    with np.errstate(invalid="ignore"):
        columns, lines = read(raw, header, str(path))
        points = np.column_stack([columns[a] for a in "xyz"]).astype(np.float64)
    _check_finite(points, lines, str(path))
    extra = {n: v for n, v in columns.items() if n not in ("x", "y", "z")}
    return PointCloud(points, extra, header.comments)


def _check_finite(points: np.ndarray, lines: np.ndarray | None, name: str) -> None:
    """An ``InputError`` at the first vertex with a NaN or infinite coordinate (its line in an ASCII file): no
    step field or frame can be made of it, and dropping it silently would hide a broken scan."""
    bad = ~np.isfinite(points)
    if bad.any():
        index, axis = (int(i) for i in np.argwhere(bad)[0])
        count = int(bad.any(axis=1).sum())
        where = SourceLocation(name, int(lines[index])) if lines is not None else SourceLocation(name)
        raise InputError(
            where,
            f"vertex {index} has {'xyz'[axis]} = {points[index, axis]}: coordinates must be finite numbers "
            f"({count} of {len(points)} vertices are not)",
        )


def parse_header(raw: bytes, name: str) -> PlyHeader:
    """The header of a PLY file's bytes; ``name`` is the file named in errors."""
    if not (raw.startswith(b"ply\n") or raw.startswith(b"ply\r\n")):
        raise InputError(SourceLocation(name, 1), "not a PLY file: it must start with a line 'ply'")
    fmt: str | None = None
    comments: list[str] = []
    elements: list[tuple[str, int, int, list[PlyProperty]]] = []
    start, lineno = raw.index(b"\n") + 1, 1
    while True:  # line by line: the header ends at the line that is 'end_header' (not at a comment naming it)
        newline = raw.find(b"\n", start)
        if newline < 0:
            ends = raw[start:].strip() == b"end_header"
            message = (
                "the PLY file ends right after 'end_header'" if ends else "the PLY header has no 'end_header' line"
            )
            raise InputError(SourceLocation(name), message)
        lineno += 1
        where = SourceLocation(name, lineno)
        try:
            line = raw[start:newline].decode("ascii")
        except UnicodeDecodeError:
            raise InputError(where, "the PLY header is not ASCII text") from None
        start = newline + 1
        words = line.strip().split()
        if not words:
            continue
        key = words[0]
        if key == "format":
            if len(words) != 3 or words[1] not in BYTE_ORDER:
                raise InputError(where, f"format must be one of {', '.join(BYTE_ORDER)} then 1.0, got {line.strip()!r}")
            if words[2] != "1.0":
                raise InputError(where, f"PLY version {words[2]!r} is not supported (only 1.0)")
            fmt = words[1]
        elif key in ("comment", "obj_info"):
            comments.append(line.strip()[len(key) :].strip())
        elif key == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise InputError(where, f"expected 'element NAME COUNT', got {line.strip()!r}")
            elements.append((words[1], int(words[2]), lineno, []))
        elif key == "property":
            if not elements:
                raise InputError(where, "a property before any element")
            prop = _parse_property(words, where)
            if any(p.name == prop.name for p in elements[-1][3]):
                raise InputError(where, f"the '{elements[-1][0]}' element has two properties named {prop.name!r}")
            elements[-1][3].append(prop)
        elif key == "end_header":
            break
        else:
            raise InputError(where, f"unknown PLY header keyword {key!r}")
    if fmt is None:
        raise InputError(SourceLocation(name), "the PLY header has no 'format' line")
    return PlyHeader(
        fmt,
        tuple(PlyElement(n, c, tuple(props), ln) for n, c, ln, props in elements),
        tuple(comments),
        lineno,
        start,
    )


def _parse_property(words: list[str], where: SourceLocation) -> PlyProperty:
    if len(words) == 3 and words[1] in SCALAR_TYPES:
        return PlyProperty(words[2], SCALAR_TYPES[words[1]], None, where.line)
    if len(words) == 5 and words[1] == "list":
        count_type, item_type = words[2], words[3]
        if count_type not in SCALAR_TYPES or item_type not in SCALAR_TYPES or SCALAR_TYPES[count_type][0] == "f":
            raise InputError(where, f"bad list property types {count_type!r} {item_type!r}")
        return PlyProperty(words[4], SCALAR_TYPES[item_type], SCALAR_TYPES[count_type], where.line)
    bad = words[1] if len(words) > 1 else ""
    if len(words) == 3:
        raise InputError(where, f"unknown property type {bad!r}; known: {', '.join(SCALAR_TYPES)}")
    raise InputError(where, "expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME'")


Columns = tuple[dict[str, np.ndarray], np.ndarray | None]  # the vertices' properties, and their lines (ASCII)


def _read_ascii(raw: bytes, header: PlyHeader, name: str) -> Columns:
    try:
        body = raw[header.data_offset :].decode("ascii")
    except UnicodeDecodeError as exc:
        line = header.lines + raw[header.data_offset : header.data_offset + exc.start].count(b"\n") + 1
        raise InputError(SourceLocation(name, line), "an ASCII PLY file holds a byte that is not ASCII") from None
    underscore = re.search(r"\S*_\S*", body)  # float() reads "1_000" as 1000; no PLY writer (C's strtod) means it
    if underscore is not None:
        line = header.lines + body.count("\n", 0, underscore.start()) + 1
        raise InputError(SourceLocation(name, line), f"{underscore.group()!r} is not a number (no '_' between digits)")
    # (line number, words) of the non-blank body lines: one element instance per line
    rows = [(i, ln.split()) for i, ln in enumerate(body.split("\n"), start=header.lines + 1) if ln.strip()]
    at = 0
    for element in header.elements:
        chunk = rows[at : at + element.count]
        if len(chunk) < element.count:
            last = rows[-1][0] if rows else header.lines
            raise InputError(
                SourceLocation(name, last),
                f"the file ends after {len(chunk)} of the {element.count} '{element.name}' lines the header declares",
            )
        at += element.count
        if element.name == "vertex":
            return _ascii_vertices(chunk, element, name), np.array([ln for ln, _ in chunk], dtype=np.int64)
        if not element.scalar:
            for lineno, words in chunk:
                _ascii_list_row(words, element, SourceLocation(name, lineno))
    raise AssertionError("read_ply checked that a vertex element exists")


def _ascii_vertices(chunk: list[tuple[int, list[str]]], element: PlyElement, name: str) -> dict[str, np.ndarray]:
    if element.scalar:
        width = len(element.properties)
        for lineno, words in chunk:
            if len(words) != width:
                raise InputError(SourceLocation(name, lineno), f"{len(words)} values, but a vertex has {width}")
        try:
            table = np.array([w for _, w in chunk], dtype=np.float64).reshape(-1, width)
        except ValueError:
            table = np.array([_ascii_numbers(w, SourceLocation(name, ln)) for ln, w in chunk]).reshape(-1, width)
        return {p.name: table[:, i] for i, p in enumerate(element.properties)}
    values: dict[str, list[float]] = {p.name: [] for p in element.properties if p.count_dtype is None}
    for lineno, words in chunk:
        row = _ascii_list_row(words, element, SourceLocation(name, lineno))
        for p, v in zip(element.properties, row, strict=True):
            if p.count_dtype is None:
                values[p.name].append(float(v))  # type: ignore[arg-type]
    return {k: np.array(v) for k, v in values.items()}


def _ascii_numbers(words: Sequence[str], where: SourceLocation) -> list[float]:
    out = []
    for i, w in enumerate(words, start=1):
        try:
            out.append(float(w))
        except ValueError:
            raise InputError(where, f"value {i}: {w!r} is not a number") from None
    return out


def _ascii_list_row(words: list[str], element: PlyElement, where: SourceLocation) -> list[float | list[float]]:
    """One instance of an element with list properties: each scalar, or a count then that many items."""
    numbers = _ascii_numbers(words, where)
    row: list[float | list[float]] = []
    k = 0
    for p in element.properties:
        if k >= len(numbers):
            raise InputError(where, f"the line ends before property {p.name!r}")
        if p.count_dtype is None:
            row.append(numbers[k])
            k += 1
        else:
            n = int(numbers[k]) if math.isfinite(numbers[k]) else -1
            if n != numbers[k] or n < 0 or k + 1 + n > len(numbers):
                raise InputError(where, f"list {p.name!r}: bad item count {words[k]!r}")
            row.append(numbers[k + 1 : k + 1 + n])
            k += 1 + n
    if k != len(numbers):
        raise InputError(where, f"{len(numbers) - k} values more than the '{element.name}' element declares")
    return row


def _read_binary(raw: bytes, header: PlyHeader, name: str) -> Columns:
    order = BYTE_ORDER[header.format]
    assert order is not None, "read_ply sends only binary formats here"
    offset = header.data_offset
    for element in header.elements:
        if element.scalar:
            dtype = np.dtype([(p.name, order + p.dtype) for p in element.properties])
            need = dtype.itemsize * element.count
            if offset + need > len(raw):
                have = (len(raw) - offset) // max(1, dtype.itemsize)
                raise InputError(
                    SourceLocation(name),
                    f"truncated binary PLY: the '{element.name}' element needs {element.count} records of "
                    f"{dtype.itemsize} bytes from byte {offset}, the file holds {max(0, have)}",
                )
            if element.name == "vertex":
                table = np.frombuffer(raw, dtype=dtype, count=element.count, offset=offset)
                return {p.name: table[p.name].astype(np.float64) for p in element.properties}, None
            offset += need
        else:
            values, offset = _binary_list_element(raw, offset, element, order or "<", name)
            if element.name == "vertex":
                return values, None
    raise AssertionError("read_ply checked that a vertex element exists")


def _binary_list_element(
    raw: bytes, offset: int, element: PlyElement, order: str, name: str
) -> tuple[dict[str, np.ndarray], int]:
    """Step through an element with list properties record by record (faces; rarely vertices)."""
    scalars: dict[str, list[float]] = {p.name: [] for p in element.properties if p.count_dtype is None}
    for index in range(element.count):
        for p in element.properties:
            try:
                if p.count_dtype is None:
                    (value,) = np.frombuffer(raw, order + p.dtype, 1, offset)
                    scalars[p.name].append(float(value))
                    offset += np.dtype(p.dtype).itemsize
                else:
                    (n,) = np.frombuffer(raw, order + p.count_dtype, 1, offset)
                    if n < 0:  # a signed count type: a negative count would step backwards, maybe for ever
                        raise InputError(
                            SourceLocation(name),
                            f"record {index} of the '{element.name}' element: list {p.name!r} has {int(n)} items",
                        )
                    offset += np.dtype(p.count_dtype).itemsize + int(n) * np.dtype(p.dtype).itemsize
                    if offset > len(raw):
                        raise ValueError
            except ValueError:
                raise InputError(
                    SourceLocation(name),
                    f"truncated binary PLY: record {index} of the '{element.name}' element runs past the end",
                ) from None
    return {k: np.array(v) for k, v in scalars.items()}, offset


# ---- writing -----------------------------------------------------------------------------------------------
def write_ply(
    path: str | Path,
    points: np.ndarray,
    binary: bool = True,
    dtype: str = "float32",
    properties: Mapping[str, np.ndarray] | None = None,
    comments: Sequence[str] = (),
) -> None:
    """Points ``(n, 3)`` (and per-point scalar ``properties``) as a PLY vertex element.

    ``dtype`` is "float32" (PLY ``float``, what scanners write) or "float64" (``double``, exact round trip).
    Binary files are little-endian.
    """
    if dtype not in _WRITE_TYPES:
        raise ValueError(f"dtype must be one of {', '.join(_WRITE_TYPES)}, got {dtype!r}")
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    # read_ply refuses NaN and infinite coordinates, and a float32 file turns a larger value into inf
    if not np.isfinite(pts).all() or (dtype == "float32" and (np.abs(pts) > np.finfo(np.float32).max).any()):
        raise ValueError(f"point coordinates must be finite numbers that a PLY {_WRITE_TYPES[dtype]} holds")
    columns: dict[str, np.ndarray] = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]}
    for key, values in (properties or {}).items():
        if key in columns or not key.isidentifier():
            raise ValueError(f"bad property name {key!r}")
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        if len(values) != len(pts):
            raise ValueError(f"property {key!r} has {len(values)} values for {len(pts)} points")
        columns[key] = values
    for c in comments:
        if "\n" in c or "\r" in c:
            raise ValueError("a PLY comment must be one line")
    head = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0"]
    head += [f"comment {c}".rstrip() for c in comments]
    head.append(f"element vertex {len(pts)}")
    head += [f"property {_WRITE_TYPES[dtype]} {key}" for key in columns]
    head.append("end_header")
    text = "\n".join(head) + "\n"
    if binary:
        record = np.dtype([(key, "<" + np.dtype(dtype).str[1:]) for key in columns])
        table = np.empty(len(pts), dtype=record)
        for key, values in columns.items():
            table[key] = values
        atomic_write_bytes(path, text.encode("ascii") + table.tobytes())
    else:
        digits = 9 if dtype == "float32" else 17  # enough for the value to read back exactly
        stacked = np.column_stack(list(columns.values())).astype(dtype)
        body = "\n".join(" ".join(f"{v:.{digits}g}" for v in row) for row in stacked.tolist())
        atomic_write_bytes(path, (text + body + ("\n" if len(pts) else "")).encode("ascii"))
