"""The settings a resumable output was made with: recorded beside it, compared on every resume.

A resumed run must produce what an uninterrupted run with the same settings would: rows made under other settings
(another search budget, another domain) would mix two experiments in one file. :func:`differences` names every
setting that differs between the record and this run, as ``key: old in the file, new now``. Settings may be given
as dataclass instances (recorded as their fields); a field added to such a class after a file was written, and at
its default in this run, is no difference — the file's run had it too, before it had a name.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, is_dataclass

from planlearn.io import JsonObject, JsonValue

_MISSING = object()


def _encode(value: object) -> dict[str, object]:
    if is_dataclass(value) and not isinstance(value, type):
        return asdict(value)
    raise TypeError(f"not a setting: {type(value).__name__}")


def plain(settings: Mapping[str, object]) -> JsonObject:
    """``settings`` as JSON would give them back (tuples become lists, dataclasses their fields), so a record
    compares equal to its source."""
    return dict(json.loads(json.dumps(settings, default=_encode)))


def default_settings(settings: Mapping[str, object]) -> dict[str, object]:
    """The dataclass instances among ``settings`` (at any depth of mappings) at their classes' defaults, as their
    fields; other values are left out (their defaults are unknown here)."""
    out: dict[str, object] = {}
    for key, value in settings.items():
        if isinstance(value, Mapping):
            out[key] = default_settings(value)
        elif is_dataclass(value) and not isinstance(value, type):
            try:
                fresh = type(value)()
            except TypeError:  # a field without a default: the class has no default instance
                continue
            out[key] = asdict(fresh)
    return out


def flatten(obj: Mapping[str, JsonValue], prefix: str = "") -> dict[str, JsonValue]:
    """Nested settings as dotted keys: ``{"hill": {"max_trials": 150}}`` → ``{"hill.max_trials": 150}``."""
    out: dict[str, JsonValue] = {}
    for key, value in obj.items():
        if isinstance(value, Mapping):
            out |= flatten(value, f"{prefix}{key}.")
        else:
            out[f"{prefix}{key}"] = value
    return out


def differences(
    recorded: Mapping[str, object], current: Mapping[str, object], defaults: Mapping[str, object] | None = None
) -> list[str]:
    """Every setting that differs, as ``key: old in the file, new now`` (sorted by key). A key the file does not
    record is no difference where this run has it at its default: ``defaults`` (the same shape as ``current``), or
    by default the defaults of the dataclasses in ``current`` (:func:`default_settings`)."""
    old, new = flatten(plain(recorded)), flatten(plain(current))
    base = flatten(plain(default_settings(current) if defaults is None else defaults))

    def added_at_default(key: str) -> bool:
        return key not in old and key in new and key in base and base[key] == new[key]

    return [
        f"{key}: {_shown(old.get(key, _MISSING))} in the file, {_shown(new.get(key, _MISSING))} now"
        for key in sorted(old.keys() | new.keys())
        if old.get(key, _MISSING) != new.get(key, _MISSING) and not added_at_default(key)
    ]


def listed(diffs: list[str], most: int = 6) -> str:
    """The first ``most`` differences joined for one line of error."""
    return "; ".join(diffs[:most]) + (f"; and {len(diffs) - most} more" if len(diffs) > most else "")


def _shown(value: object) -> str:
    return "(not recorded)" if value is _MISSING else repr(value)
