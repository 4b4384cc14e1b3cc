"""The settings a resumable output was made with: recorded beside it, compared on every resume.

A resumed run must produce what an uninterrupted run with the same settings would: rows made under other settings
(another search budget, another domain) would mix two experiments in one file. :func:`differences` names every
setting that differs between the record and this run, as ``key: old in the file, new now``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

_MISSING = object()


def plain(settings: Mapping[str, Any]) -> dict[str, Any]:
    """``settings`` as JSON would give them back (tuples become lists), so a record compares equal to its source."""
    return dict(json.loads(json.dumps(settings)))


def flatten(obj: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested settings as dotted keys: ``{"hill": {"max_trials": 150}}`` → ``{"hill.max_trials": 150}``."""
    out: dict[str, Any] = {}
    for key, value in obj.items():
        if isinstance(value, Mapping):
            out |= flatten(value, f"{prefix}{key}.")
        else:
            out[f"{prefix}{key}"] = value
    return out


def differences(recorded: Mapping[str, Any], current: Mapping[str, Any]) -> list[str]:
    """Every setting that differs, as ``key: old in the file, new now`` (sorted by key)."""
    old, new = flatten(plain(recorded)), flatten(plain(current))
    return [
        f"{key}: {_shown(old.get(key, _MISSING))} in the file, {_shown(new.get(key, _MISSING))} now"
        for key in sorted(old.keys() | new.keys())
        if old.get(key, _MISSING) != new.get(key, _MISSING)
    ]


def listed(diffs: list[str], most: int = 6) -> str:
    """The first ``most`` differences joined for one line of error."""
    return "; ".join(diffs[:most]) + (f"; and {len(diffs) - most} more" if len(diffs) > most else "")


def _shown(value: object) -> str:
    return "(not recorded)" if value is _MISSING else repr(value)
