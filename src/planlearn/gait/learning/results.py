"""What the gait result files share: their formats' checks, and the settings a resumed run compares.

Each file has one owner, the module of its result class: the attempt
(:class:`~planlearn.gait.learning.attempt.Attempt`, ``gait learn --json``), the experiment
(:class:`~planlearn.gait.learning.experiment.Experiment`, ``gait experiment --json``), the comparison
(:class:`~planlearn.gait.learning.comparison.Comparison`, ``gait compare --json``) and the robot run
(:class:`~planlearn.hardware.run_state.RobotRunRecord`). Files written before formats were named have no
``"format"`` key; they are read as version 1.

An attempt's result depends on every field of its configuration and on the domain file's *contents*, so each
resumable file records both (``config`` and ``domain_sha256``); a rerun whose settings differ is refused, naming
each differing setting. The same domain under another spelling of its path is the same domain.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from planlearn.errors import InputError, SourceLocation
from planlearn.formats import FormatError, JsonObject
from planlearn.io import json_validator, schema_error
from planlearn.records import differences

NUMBER: JsonObject = {"type": "number", "description": "a number"}
INTEGER: JsonObject = {"type": "integer", "description": "an integer"}
COUNT: JsonObject = {"type": "integer", "minimum": 0, "description": "a non-negative integer"}
BOOLEAN: JsonObject = {"type": "boolean", "description": "true or false"}
TEXT: JsonObject = {"type": "string", "description": "a string"}
NUMBERS: JsonObject = {"type": "array", "items": NUMBER, "description": "an array of numbers"}
# The ranges a result's numbers can have: a walk of a trial, a seed, a count of trials, a perturbation scale, a
# parameter (radians, seconds, fractions), a wall time. A value beyond them was not written by planlearn.
MAX_WALK_M = 100.0  # no trial of a tethered robot walks 100 m
SEED: JsonObject = {"type": "integer", "minimum": 0, "maximum": 2**63 - 1, "description": "a seed (an integer ≥ 0)"}
TRIALS: JsonObject = {"type": "integer", "minimum": 0, "maximum": 1_000_000,
                      "description": "a number of trials from 0 to 1000000"}  # fmt: skip
DISTANCE: JsonObject = {"type": "number", "minimum": -MAX_WALK_M, "maximum": MAX_WALK_M,
                        "description": f"a distance walked of -{MAX_WALK_M:g} to {MAX_WALK_M:g} m"}  # fmt: skip
DISTANCES: JsonObject = {"type": "array", "items": DISTANCE, "description": "an array of distances walked"}
SCALE: JsonObject = {"type": "number", "exclusiveMinimum": 0, "maximum": 100,
                     "description": "a perturbation scale > 0 and at most 100"}  # fmt: skip
PARAMETER: JsonObject = {"type": "number", "minimum": -1e6, "maximum": 1e6,
                         "description": "a parameter value of -1e6 to 1e6"}  # fmt: skip
DURATION: JsonObject = {"type": "number", "minimum": 0, "maximum": 1e8, "description": "a duration in seconds ≥ 0"}


def versioned(obj: Any, fmt: str) -> Mapping[str, Any]:
    """``obj`` as a JSON object of format ``fmt``.

    Args:
        obj: a file's JSON.
        fmt: the format, ``"planlearn.gait.experiment/1"``.

    Returns:
        ``obj``, whose ``"format"`` is ``fmt`` or absent (a version-1 file written before formats were named, when
        ``fmt`` is a ``…/1``).

    Raises:
        FormatError: ``obj`` is not an object, or names another format.
    """
    if not isinstance(obj, Mapping):
        raise FormatError(f"expected a JSON object, got {type(obj).__name__}")
    found = obj.get("format", fmt if fmt.endswith("/1") else None)
    if found != fmt:
        raise FormatError(f'expected "format": {fmt!r}, got {found!r}')
    return obj


def checked(obj: Mapping[str, Any], schema: Mapping[str, Any]) -> Mapping[str, Any]:
    """``obj``, checked against a JSON Schema.

    Args:
        obj: the JSON object.
        schema: the schema (each value's ``description`` is what an error says was expected).

    Returns:
        ``obj``.

    Raises:
        FormatError: the first mismatch, with its place in the object (``attempts[2].trials: expected …``).
    """
    error = schema_error(json_validator(schema), obj, "")
    if error is not None:
        raise FormatError(error.message)
    return obj


def domain_sha256(path: str | Path) -> str:
    """The digest of a domain file's bytes (the planner reads nothing else of it).

    Args:
        path: the domain file.

    Returns:
        The first 16 hex digits of its SHA-256.

    Raises:
        InputError: the file cannot be read.
    """
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except OSError as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read the domain file: {exc.strerror or exc}") from None


def setting_differences(saved: Mapping[str, Any], config: JsonObject, defaults: JsonObject | None = None) -> list[str]:
    """What differs between a file's recorded settings and this run's.

    Args:
        saved: the file's JSON object (its ``config`` and ``domain_sha256``).
        config: this run's settings (a ``GaitConfig.to_json()``).
        defaults: the settings a file that does not record one had (``GaitConfig.defaults_json()``): such a setting
            is no difference where ``config`` has it at its default. None: every unrecorded setting differs.

    Returns:
        Each difference as ``"hill.max_trials: 150 in the file, 300 now"``; the domain by its contents (by its
        path, resolved, for a file that records no contents).
    """
    recorded = saved.get("config")
    if not isinstance(recorded, Mapping):
        return ["config: the file records none"]
    old, new = dict(recorded), dict(config)
    old_domain, domain = old.pop("domain_path", None), str(new.pop("domain_path"))
    diffs = differences(old, new, defaults or {})
    if "domain_sha256" in saved:
        if saved["domain_sha256"] != domain_sha256(domain):
            diffs.append(f"domain file contents: {domain} is not the domain the file's attempts used")
    elif old_domain is None or Path(str(old_domain)).resolve() != Path(domain).resolve():
        diffs.append(f"domain_path: {old_domain!r} in the file, {domain!r} now")
    return diffs
