"""Atomic file writes: an interrupted run leaves the previous file or the new one, never half of one. Reading JSON:
``read_json`` (strict, depth-limited, errors with file:line:col) and checks against a JSON Schema whose errors name
the file and the JSON path of the bad value."""

from __future__ import annotations

import errno
import json
import math
import os
import re
import stat
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias

from planlearn.errors import InputError, SourceLocation

if TYPE_CHECKING:
    from jsonschema.exceptions import ValidationError
    from jsonschema.protocols import Validator

# The JSON types live on the ground floor, beside the reading and writing, so that every floor can name them;
# planlearn.formats re-exports them.
JsonValue: TypeAlias = "str | int | float | bool | Sequence[JsonValue] | Mapping[str, JsonValue] | None"
"""A value JSON can hold (a float may be infinite where the format says so)."""
JsonObject: TypeAlias = "dict[str, JsonValue]"
"""A JSON object as planlearn writes it."""


def file_identity(path: str | Path) -> str:
    """A file's one name however its path is spelled (``f.csv``, ``./f.csv``, ``$PWD/f.csv``, a symlink to it):
    symlinks followed, relative to the working directory where the file lies below it, else absolute.

    Args:
        path: the path as a user gave it.

    Returns:
        The canonical name.
    """
    real = real_path(path)
    try:
        return str(real.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(real)


def naming(exc: OSError, path: str | Path) -> OSError:
    """``exc`` naming the file it was about: a write's error (a full disk, a file-size limit) names none.

    Args:
        exc: the error.
        path: the file being written.

    Returns:
        The same error with ``path`` as its file name.
    """
    return OSError(exc.errno, exc.strerror or str(exc), str(path))


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all (a temporary file beside it, then renamed); a symlink's target
    is what is written, the link kept."""
    path = real_path(path)
    if path.exists() and not path.is_file():  # the rename would replace a device node (/dev/null) with a file
        raise OSError(errno.EINVAL, "not a regular file (a device or a pipe): an output is replaced whole", str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, _default_mode())  # mkstemp makes 0600; a results file should read like any other
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise naming(exc, path) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    if not isinstance(text, str):
        raise TypeError(f"expected text, got {type(text).__name__}")
    atomic_write_bytes(path, text.encode("utf-8"))


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return (stat.S_IRUSR | stat.S_IWUSR | stat.S_IRGRP | stat.S_IWGRP | stat.S_IROTH | stat.S_IWOTH) & ~umask


def atomic_write_json(path: str | Path, obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


# Python's JSON parser recurses once per nesting level and fails with RecursionError near 1000 levels (fewer when the
# caller's stack is already deep). No file planlearn writes comes near: a tree model of the deepest depth its reader
# accepts (planlearn.terrain.learning.model_schema.MAX_DEPTH, 500) nests 503 levels.
MAX_JSON_DEPTH = 600

# A string token (escapes included; an unterminated one runs to the end), an opening or closing bracket, and the
# tokens Python's parser reads beyond JSON: NaN, Infinity, -Infinity. Only used to locate a problem or to measure.
_TOKEN = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"?|(?P<open>[\[{])|[\]}]|(?P<constant>-?Infinity|NaN)', re.DOTALL)
_NUMBER = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"?|(?P<number>-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)', re.DOTALL)


class _NotFinite(ValueError):
    """Raised inside the parser (from its hooks) at the first NaN, Infinity or overflowing number."""


def _refuse_constant(name: str) -> float:
    raise _NotFinite(name)


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):  # 1e400: valid JSON, but Python reads it as infinity
        raise _NotFinite(text)
    return value


def _where(path: Path, text: str, pos: int | None) -> SourceLocation:
    if pos is None:
        return SourceLocation(str(path))
    line = text.count("\n", 0, pos) + 1
    return SourceLocation(str(path), line, pos - (text.rfind("\n", 0, pos) + 1) + 1)


def _too_deep(text: str, limit: int) -> int | None:
    """Where the nesting first goes past ``limit`` levels (brackets inside strings do not count), else None."""
    if text.count("[") + text.count("{") <= limit:  # the common case, without a Python-level scan
        return None
    depth = 0
    for m in _TOKEN.finditer(text):
        if m.group("open"):
            depth += 1
            if depth > limit:
                return m.start()
        elif text[m.start()] in "]}":
            depth -= 1
    return None


def _not_finite_at(text: str) -> int | None:
    """Where the first NaN / Infinity constant or overflowing number is, outside strings."""
    for m in _TOKEN.finditer(text):
        if m.group("constant"):
            return m.start()
    for m in _NUMBER.finditer(text):
        if m.group("number") and not math.isfinite(float(m.group("number"))):
            return m.start()
    return None


MAX_JSON_BYTES = 2_000_000_000  # the largest JSON planlearn writes is tens of megabytes


def read_capped(path: str | Path, limit: int) -> bytes:
    """A regular file's bytes, at most ``limit`` of them: a device (``/dev/zero``), a pipe or a file past the limit
    is refused in one line naming it, instead of being read until memory runs out.

    Raises:
        InputError: not a regular file, or larger than ``limit``.
        OSError: the system refused to open or read it.
    """
    path = Path(path)
    refused = InputError(SourceLocation(str(path)), "not a regular file (a directory, a device, a pipe or a socket)")
    if not stat.S_ISREG(path.stat().st_mode):  # before opening: opening a pipe waits for a writer
        raise refused
    with path.open("rb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):  # replaced between the two looks
            raise refused
        data = f.read(limit + 1)
    if len(data) > limit:
        raise InputError(SourceLocation(str(path)), f"larger than {limit / 1e6:g} MB: not a file planlearn wrote")
    return data


def real_path(path: str | Path) -> Path:
    """``path`` with its symbolic links followed (absolute); a loop of links is an ``OSError`` naming it (Python's
    ``resolve`` raises a ``RuntimeError`` for one)."""
    try:
        return Path(path).resolve()
    except RuntimeError:
        raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), str(path)) from None


def read_json(path: str | Path, *, allow_nan: bool = False, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """The JSON in ``path``; every problem is an ``InputError`` naming the file (and the line and column).

    Strict JSON by default: ``NaN``, ``Infinity`` and ``-Infinity`` (which Python's parser accepts) and numbers too
    large for a float are refused. ``allow_nan=True`` reads them as Python does, for files planlearn's own writers may
    have put them in (``atomic_write_json`` writes a NaN as ``NaN``: an evaluation's poses after a physics failure).
    Nesting deeper than ``max_depth`` levels is refused before parsing.
    """
    path = Path(path)
    try:
        text = read_capped(path, MAX_JSON_BYTES).decode("utf-8")
    except FileNotFoundError:
        raise InputError(SourceLocation(str(path)), "no such file") from None
    except UnicodeDecodeError as exc:
        raise InputError(SourceLocation(str(path)), f"not UTF-8 text: {exc.reason} at byte {exc.start}") from None
    except OSError as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read it: {exc.strerror or exc}") from None
    deep = _too_deep(text, max_depth)
    if deep is not None:
        raise InputError(_where(path, text, deep), f"JSON nested deeper than {max_depth} levels")
    hooks: dict[str, Any] = {} if allow_nan else {"parse_constant": _refuse_constant, "parse_float": _finite_float}
    try:
        return json.loads(text, **hooks)
    except json.JSONDecodeError as exc:
        raise InputError(SourceLocation(str(path), exc.lineno, exc.colno), f"not valid JSON: {exc.msg}") from None
    except _NotFinite as exc:
        constant = str(exc) in ("NaN", "Infinity", "-Infinity")
        what = f"not valid JSON: {exc}" if constant else f"the number {exc} is too large for a float"
        raise InputError(_where(path, text, _not_finite_at(text)), f"{what} (expected a finite number)") from None
    except RecursionError:  # the caller's own stack was deep already
        raise InputError(SourceLocation(str(path)), "JSON nested too deeply to read") from None
    except ValueError as exc:  # an integer of more digits than Python converts (4300 by default)
        raise InputError(SourceLocation(str(path)), f"not readable JSON: {exc}") from None


def read_json_objects(path: str | Path) -> tuple[list[JsonObject], list[int]]:
    """Each line's JSON object in a JSON-lines log, and the numbers of the lines that are not one.

    A log is appended to as work finishes, so its last line may be torn by an interrupt — even inside a multi-byte
    character (hence ``errors="replace"``). Such lines are the caller's to report or skip; they never stop the read.
    """
    path = Path(path)
    try:
        data = read_capped(path, MAX_JSON_BYTES)
    except OSError as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read it: {exc.strerror or exc}") from None
    objects: list[JsonObject] = []
    skipped: list[int] = []
    for number, line in enumerate(data.decode("utf-8", "replace").splitlines(), start=1):
        if not line.strip():
            continue
        entry: Any = None
        if _too_deep(line, MAX_JSON_DEPTH) is None:
            try:
                entry = json.loads(line)
            except (ValueError, RecursionError):  # torn, or an integer too long to convert
                entry = None
        if isinstance(entry, dict):
            objects.append(entry)
        else:
            skipped.append(number)
    return objects, skipped


# ---- checking JSON against a JSON Schema (jsonschema loads on first use: it is slow to import) --------------------
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")
# Keywords whose error is about the object itself (a key missing or unexpected), not about a value it holds.
_OBJECT_KEYWORDS = ("required", "additionalProperties", "dependentRequired")


def json_path(parts: Sequence[str | int], keep: int = 12) -> str:
    """``("tree", "left", "threshold")`` → ``tree.left.threshold``; a long path keeps its two ends."""
    text = [f"[{p}]" if isinstance(p, int) else f".{p}" if _KEY.fullmatch(p) else f"[{json.dumps(p)}]" for p in parts]
    if len(text) > keep:
        text = [*text[:4], f".…({len(text) - keep} more)…", *text[-(keep - 4) :]]
    return "".join(text).removeprefix(".")


def describe(value: Any) -> str:
    """A JSON value as a message shows what was found: ``NaN``, ``"float16"``, ``an array of 3 items``."""
    if value is None or isinstance(value, bool):
        return json.dumps(value)
    if isinstance(value, float) and not math.isfinite(value):
        return "NaN" if value != value else "Infinity" if value > 0 else "-Infinity"
    if isinstance(value, int | float):
        text = repr(value)
        return text if len(text) <= 40 else f"a number of {len(text)} digits"
    if isinstance(value, str):
        text = json.dumps(value, ensure_ascii=False)
        return text if len(text) <= 60 else text[:56] + '…"'
    if isinstance(value, list):
        return f"an array of {len(value)} items" if value else "an empty array"
    if isinstance(value, dict):
        return "an object" if value else "an empty object"
    return f"a {type(value).__name__}"


def json_validator(schema: Mapping[str, Any]) -> Validator:
    """A JSON Schema (draft 2020-12) validator; the schema's ``description`` of a value is what messages expect."""
    from jsonschema import Draft202012Validator

    return Draft202012Validator(schema)


def _problem(error: ValidationError) -> str:
    keys = error.instance if isinstance(error.instance, dict) else {}
    schema = error.schema if isinstance(error.schema, dict) else {}
    wanted = error.validator_value
    if error.validator == "required" and isinstance(wanted, list):
        return "missing " + ", ".join(json.dumps(k) for k in wanted if k not in keys)
    if error.validator == "additionalProperties":
        extra = [k for k in keys if k not in schema.get("properties", {})]
        return f"unexpected key {json.dumps(extra[0]) if extra else '?'}"
    if error.validator == "dependentRequired" and isinstance(wanted, dict):
        for key, needs in wanted.items():
            missing = [json.dumps(k) for k in needs if key in keys and k not in keys]
            if missing:
                return f"a node with {json.dumps(key)} needs {', '.join(missing)} too"
    expected = schema.get("description")
    if expected is None:
        return error.message
    if error.validator == "uniqueItems" and isinstance(error.instance, list):
        seen: set[str] = set()
        for v in (v for v in error.instance if isinstance(v, str)):
            if v in seen:
                return f"expected {expected}, got {describe(v)} twice"
            seen.add(v)
    return f"expected {expected}, got {describe(error.instance)}"


def schema_error(
    validator: Validator, obj: Any, where: str | Path | SourceLocation, root: Sequence[str | int] = ()
) -> InputError | None:
    """The first problem ``validator`` finds in ``obj`` as an ``InputError`` (``where``: ``root.path: expected …``),
    or None. ``root`` is where ``obj`` sits in its file, for validating parts of a document one by one."""
    from jsonschema.exceptions import best_match

    error = best_match(validator.iter_errors(obj))
    if error is None:
        return None
    path = json_path([*root, *error.absolute_path])
    return InputError(where, f"{path}: {_problem(error)}" if path else _problem(error))


def validate_json(obj: Any, schema: Mapping[str, Any], where: str | Path | SourceLocation) -> None:
    """Refuse ``obj`` (an ``InputError`` naming ``where`` and the JSON path) unless it matches ``schema``."""
    error = schema_error(json_validator(schema), obj, where)
    if error is not None:
        raise error
