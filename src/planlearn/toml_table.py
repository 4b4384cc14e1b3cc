"""One TOML table turned into checked values: the one place planlearn's TOML files are read key by key.

The robot description (:mod:`planlearn.gait.robots.spec`) and the robot file (:mod:`planlearn.hardware.robot_file`)
both read TOML tables the same way: unknown keys are refused (a typo is not a silent default), a missing key is
refused unless it has a default, and every value is checked for its kind and range. Every error is one
:class:`~planlearn.errors.InputError` naming the file and the dotted key (``joints.l_knee.max_rad``,
``binding."theta(Knee.x, FL)".fl_knee``) and saying what was expected, so a user can find and fix it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from planlearn.errors import InputError, SourceLocation

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _quoted(key: str) -> str:
    """A key as TOML writes it in a dotted path: bare if it can be, else in double quotes."""
    return key if _BARE_KEY.fullmatch(key) else f'"{key}"'


def _finite(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)


class TomlTable:
    """One TOML table and its dotted key, so every error names the file and the key; unknown keys are refused.

    ``known`` lists the keys the table may hold (``None``: any key, for tables keyed by the user's names).
    Odd keys are written in the path as TOML writes them (``"theta(Knee.x, FL)"``). A nested table (:meth:`table`,
    :meth:`section`) inherits the file.
    """

    def __init__(
        self,
        where: SourceLocation,
        data: Mapping[str, Any],
        known: tuple[str, ...] | None,
        key: str = "",
    ) -> None:
        self.where, self.data, self.key = where, data, key
        unknown = sorted(set(data) - set(known)) if known is not None else []
        if unknown:
            raise self.error(unknown[0], f"unknown key; expected one of {', '.join(known or ())}")

    def name_of(self, name: str) -> str:
        """The dotted key of ``name`` in this table: ``joints.l_knee.`` + ``max_rad``."""
        return f"{self.key}{_quoted(name)}"

    def error(self, name: str, message: str) -> InputError:
        return InputError(self.where, f"{self.name_of(name)}: {message}")

    def get(self, name: str, default: Any = None) -> Any:
        """The raw value of ``name``; ``default`` if it is absent, and absent with no default is an error."""
        if name not in self.data:
            if default is None:
                raise self.error(name, "missing")
            return default
        return self.data[name]

    # ---- numbers --------------------------------------------------------------------------------------------------
    def number(self, name: str, default: float | None = None, lo: float = -math.inf, hi: float = math.inf) -> float:
        """A finite number in [lo, hi]: "expected a number" if it is none, the range if it is outside it."""
        v = self.get(name, default)
        if not _finite(v):
            raise self.error(name, f"expected a number, got {v!r}")
        if not lo <= v <= hi:
            raise self.error(name, f"expected a number in [{lo:g}, {hi:g}], got {v!r}")
        return float(v)

    def number_in(self, name: str, default: float | None = None, lo: float = -math.inf, hi: float = math.inf) -> float:
        """A finite number in [lo, hi], as :meth:`number`, but every wrong value (not a number, not finite, out of
        range) gets the one message naming the range."""
        v = self.get(name, default)
        if not (_finite(v) and lo <= v <= hi):
            raise self.error(name, f"expected a number in [{lo:g}, {hi:g}], got {v!r}")
        return float(v)

    def positive(self, name: str, default: float | None = None, hi: float = math.inf) -> float:
        """A number in (0, hi]."""
        v = self.number(name, default)
        if not 0 < v <= hi:
            raise self.error(name, f"expected a positive number up to {hi:g}, got {v!r}")
        return v

    def integer(self, name: str, default: int | None = None, lo: int = 0, hi: int = 2**31) -> int:
        """An integer in lo … hi (a float such as 3.0 is refused, and so is a boolean)."""
        v = self.get(name, default)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise self.error(name, f"expected an integer in {lo} … {hi}, got {v!r}")
        return v

    # ---- other values ---------------------------------------------------------------------------------------------
    def boolean(self, name: str, default: bool) -> bool:
        v = self.get(name, default)
        if not isinstance(v, bool):
            raise self.error(name, f"expected true or false, got {v!r}")
        return v

    def text(self, name: str, default: str | None = None) -> str:
        """A non-empty string."""
        v = self.get(name, default)
        if not isinstance(v, str) or not v:
            raise self.error(name, f"expected a non-empty string, got {v!r}")
        return v

    def names(self, name: str) -> tuple[str, ...]:
        """A non-empty list of non-empty strings, each once; required."""
        v = self.get(name)
        if not isinstance(v, list) or not v or not all(isinstance(s, str) and s for s in v):
            raise self.error(name, f"expected a non-empty list of names, got {v!r}")
        if len(set(v)) != len(v):
            raise self.error(name, f"{next(s for s in v if v.count(s) > 1)!r} is listed twice")
        return tuple(v)

    def path(self, name: str) -> str:
        """A file named relative to the TOML file (``where.path``), which must exist; the result is absolute."""
        p = Path(self.where.path).parent / self.text(name)
        if not p.is_file():
            raise self.error(name, f"no such file {p}")
        return str(p.resolve())

    # ---- nested tables --------------------------------------------------------------------------------------------
    def table(self, name: str, known: tuple[str, ...] | None) -> TomlTable:
        """A nested table that must be present and hold at least one key."""
        v = self.get(name)
        if not isinstance(v, dict) or not v:
            raise self.error(name, f"expected a non-empty table, got {v!r}")
        return self._child(name, v, known)

    def section(self, name: str, known: tuple[str, ...] | None, required: bool = False) -> TomlTable:
        """A nested table of settings that may be empty (all defaults) and, unless ``required``, absent: an absent
        one is an empty table."""
        v = self.data.get(name)
        if v is None and required:
            raise self.error(name, "missing table")
        if v is not None and not isinstance(v, dict):
            raise self.error(name, f"expected a table, got {v!r}")
        return self._child(name, v or {}, known)

    def _child(self, name: str, data: Mapping[str, Any], known: tuple[str, ...] | None) -> TomlTable:
        return TomlTable(self.where, data, known, f"{self.name_of(name)}.")
