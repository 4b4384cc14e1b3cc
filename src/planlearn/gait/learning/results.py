"""The experiment file (``gait experiment --json F``): every finished attempt, kept across reruns.

A rerun resumes the attempts the file already has and adds new ones; a rerun with fewer attempts, other seeds or
more keeps every finished attempt in the file (the command reports the ones it was asked for). An attempt's
result depends on every field of the configuration and on the domain file's *contents*, so the file records both
(``config`` and ``domain_sha256``) and a rerun whose settings differ is refused, naming each differing setting. The
same domain under another spelling of its path is the same domain.
"""

from __future__ import annotations

import hashlib
import statistics
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from planlearn.errors import InputError, SourceLocation
from planlearn.io import atomic_write_json, read_json
from planlearn.records import differences, listed


def domain_sha256(path: str | Path) -> str:
    """The digest of a domain file's bytes (the planner reads nothing else of it)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except OSError as exc:
        raise InputError(SourceLocation(str(path)), f"cannot read the domain file: {exc.strerror or exc}") from None


def setting_differences(
    saved: Mapping[str, Any], config: Mapping[str, Any], defaults: Mapping[str, Any] | None = None
) -> list[str]:
    """What differs between a file's recorded settings and ``config`` (a ``GaitConfig.to_json()``: "hill.max_trials:
    150 in the file, 300 now"); the domain by its contents (by its path, resolved, for files written before contents
    were recorded). A setting the file does not record is no difference where ``config`` has it at ``defaults``
    (``GaitConfig.defaults_json()``: the file was written before the setting existed)."""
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


def load_attempts(
    path: Path, config: Mapping[str, Any], defaults: Mapping[str, Any] | None = None
) -> dict[int, dict[str, Any]]:
    """The finished attempts of an experiment file by seed ({} if there is none); a file of other settings, or
    not an experiment file, is refused (``defaults``: as in :func:`setting_differences`)."""
    if not path.exists():
        return {}
    saved = read_json(path, allow_nan=True)  # best_distance_m is -Infinity when an attempt ran no trials
    where = SourceLocation(str(path))
    if not isinstance(saved, dict) or not isinstance(saved.get("attempts"), list):
        raise InputError(where, "is not a gait experiment file (expected an object with 'config' and 'attempts')")
    diffs = setting_differences(saved, config, defaults)
    if diffs:
        raise InputError(where, f"holds attempts of other settings ({listed(diffs)}); use another --json or delete it")
    done: dict[int, dict[str, Any]] = {}
    for i, rec in enumerate(saved["attempts"]):
        if not isinstance(rec, dict) or not isinstance(rec.get("seed"), int) or isinstance(rec.get("seed"), bool):
            raise InputError(where, f"attempts[{i}]: expected an attempt record with an integer 'seed'")
        done[rec["seed"]] = rec
    return done


def save_attempts(path: Path, config: Mapping[str, Any], done: Mapping[int, dict[str, Any]]) -> None:
    """Rewrite the file (atomically) with every finished attempt, in seed order, and their summary."""
    records = [done[s] for s in sorted(done)]
    atomic_write_json(
        path,
        {
            "config": dict(config),
            "domain_sha256": domain_sha256(str(config["domain_path"])),
            "seed": min(done, default=0),  # the first seed in the file (an earlier format's key, kept)
            "attempts": records,
            "summary": summarise(records),
        },
    )


def summarise(records: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """The paper's row: trials statistics are over the successful attempts, as the paper reports them."""
    records = list(records)
    trials = [r["trials"] for r in records if r["success"]]
    return {
        "attempts": len(records),
        "successes": len(trials),
        "min": min(trials) if trials else None,
        "max": max(trials) if trials else None,
        "mean": statistics.fmean(trials) if trials else None,
        "median": statistics.median(trials) if trials else None,
    }


def best_attempt(attempts: Iterable[Mapping[str, Any]]) -> Mapping[str, Any]:
    """The best of a run's attempts, the one ``--init-from`` starts from: a success in the fewest trials, else the
    longest walk. ValueError for no attempts."""
    rows = list(attempts)
    if not rows:
        raise ValueError("no attempts")
    return min(rows, key=lambda a: (not a["success"], a["trials"] if a["success"] else -a["best_distance_m"]))
