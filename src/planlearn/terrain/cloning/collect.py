"""The resumable examples writer behind ``terrain instruct``, ``terrain dagger`` and re-recording.

Jobs run in parallel (one field each); each finished field is appended to the CSV in one write, *then* recorded
in a log beside it (``examples.fields.jsonl``: one JSON line per field with its status and counts, failed searches
included). On restart, fields in the log are skipped and rows of any field the log does not list (an
interruption between the two writes) are dropped, so examples are never lost twice or duplicated. A field whose
terrain changed since it was logged (its fingerprint) is refused. Missing feature values are empty cells.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np

from planlearn.errors import InputError, SourceLocation
from planlearn.io import JsonObject, atomic_write_json, atomic_write_text, naming, read_json, read_json_objects
from planlearn.locks import exclusive
from planlearn.parallel import make_executor
from planlearn.records import differences, listed, plain
from planlearn.terrain.learning.examples import ID_COLUMNS, LABEL_COLUMN
from planlearn.terrain.learning.features import FeatureConfig, feature_names
from planlearn.terrain.learning.sensing import FieldSetup


@dataclass(frozen=True)
class FieldExamples:
    """What one field contributed: rows of features (one per step of the path) and the search's figures."""

    field_id: str
    status: str  # the instructor's: found / exhausted / budget
    actions: tuple[str, ...]
    features: np.ndarray
    expanded: int
    simulated_steps: int
    search_s: float
    replay_exact: bool  # the replay's outcomes equal the search's, bit for bit
    field_sha256: str = ""  # StepField.fingerprint() of the field it ran on ("" : not recorded)

    def log_entry(self) -> dict[str, object]:
        return {
            "field": self.field_id,
            "status": self.status,
            "examples": len(self.actions),
            "actions": list(self.actions),
            "expanded": self.expanded,
            "simulated_steps": self.simulated_steps,
            "search_s": round(self.search_s, 3),
            "replay_exact": self.replay_exact,
        } | ({"field_sha256": self.field_sha256} if self.field_sha256 else {})


def header(config: FeatureConfig | None = None) -> list[str]:
    return [*ID_COLUMNS, *feature_names(config or FeatureConfig()), LABEL_COLUMN]


def settings_path(out: str | Path) -> Path:
    """Where the settings an examples CSV was made with are recorded: ``examples.csv`` → ``examples.settings.json``."""
    out = Path(out)
    return out.with_name(out.stem + ".settings.json")


def _check_settings(out: Path, log: Path, settings: Mapping[str, Any]) -> None:
    """Record the run's settings beside a new output, or refuse to resume one made with other settings."""
    record = settings_path(out)
    if record.exists():
        recorded = read_json(record)
        diffs = differences(recorded, settings) if isinstance(recorded, dict) else ["the record is not an object"]
        if diffs:
            raise InputError(
                SourceLocation(str(out)),
                f"was made with other settings ({listed(diffs)}; recorded in {record.name}); write to another "
                f"--out, or delete it with its {log.name} and {record.name}",
            )
        return
    if read_log(log):
        raise InputError(
            SourceLocation(str(log)),
            f"holds fields of a run that recorded no settings (an earlier planlearn), so a resume could mix two "
            f"settings; delete it and {out.name}, or write to another --out",
        )
    atomic_write_json(record, plain(settings))


def log_path(out: str | Path) -> Path:
    out = Path(out)
    return out.with_name(out.stem + ".fields.jsonl")


def _format(value: float) -> str:
    return "" if math.isnan(value) else repr(float(value))


def _rows_text(result: FieldExamples) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    for step, (row, action) in enumerate(zip(result.features, result.actions, strict=True)):
        writer.writerow([result.field_id, step, *map(_format, row), action])
    return buf.getvalue()


def _append(path: Path, text: str) -> None:
    """One write, flushed to disk before the next (the CSV block must be durable before its log line)."""
    if not text:
        return
    try:
        with open(path, "a", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
    except OSError as exc:
        raise naming(exc, path) from None


def read_log(path: Path) -> dict[str, JsonObject]:
    """Finished fields by id; a torn line (an interrupted append) or any other line not a field's entry is ignored."""
    if not path.exists():
        return {}
    entries, _torn = read_json_objects(path)
    return {str(entry["field"]): entry for entry in entries if "field" in entry}


def _check_fingerprints(log: Path, done: dict[str, JsonObject], jobs: Sequence[_Job]) -> None:
    """Refuse to resume onto fields that changed since they were logged (ids name a seed or a file, not terrain)."""
    for job in jobs:
        logged = done.get(job.field_id, {}).get("field_sha256")
        if logged and logged != job.setup.source.load().fingerprint():
            raise InputError(
                SourceLocation(str(log)),
                f"field {job.field_id!r} was logged on other terrain than it has now (the generator or the CSV "
                "changed); delete this log and its CSV, or write to another --out",
            )


def _reconcile(out: Path, log: Path, expected_header: list[str]) -> dict[str, JsonObject]:
    """Make the CSV and the log agree; return the fields that are done. Rewrites only when they disagree."""
    done = read_log(log)
    if not out.exists() or out.stat().st_size == 0:  # none yet, or an empty file (made by hand, or by `touch`)
        done = {k: v for k, v in done.items() if v.get("examples") == 0}  # rows lost with the CSV: redo them
        atomic_write_text(out, ",".join(expected_header) + "\n")
    else:
        text = out.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        if not lines or lines[0].rstrip("\r\n").split(",") != expected_header:
            raise InputError(
                SourceLocation(str(out), 1), "the existing examples file has other columns; use another --out"
            )
        kept, counts = [lines[0]], dict.fromkeys(done, 0)
        for line in lines[1:]:
            fid = next(csv.reader([line]), [""])[0]
            if fid in done and line.endswith("\n"):
                kept.append(line)
                counts[fid] += 1
        bad = {fid for fid, n in counts.items() if n != done[fid].get("examples")}
        if bad:  # a field whose rows do not match its log entry is redone from scratch
            kept = [kept[0]] + [ln for ln in kept[1:] if next(csv.reader([ln]))[0] not in bad]
            done = {k: v for k, v in done.items() if k not in bad}
        if len(kept) != len(lines) or bad:
            atomic_write_text(out, "".join(kept))
    atomic_write_text(log, "".join(json.dumps(v) + "\n" for v in done.values()))
    return done


@dataclass(frozen=True)
class InstructSummary:
    fields: int  # fields asked for
    skipped: int  # already done by an earlier run
    ran: int
    found: int  # of those run, paths found
    examples: int  # rows written in this run
    not_exact: tuple[str, ...]  # fields whose replay differed from the search (should be empty)


class _Job(Protocol):
    @property
    def field_id(self) -> str: ...

    @property
    def setup(self) -> FieldSetup: ...


J = TypeVar("J", bound=_Job)


def collect(
    jobs: Sequence[J],
    run: Callable[[J], FieldExamples],
    out: str | Path,
    features: FeatureConfig,
    workers: int = 2,
    progress: bool = True,
    max_fields: int | None = None,
    desc: str = "fields",
    *,
    settings: Mapping[str, Any],
) -> InstructSummary:
    """Run the jobs whose ids are not yet in ``out`` (in parallel) and append each one's rows as it finishes.

    ``settings`` are everything besides the fields that changes the rows (search budget, rover, features, …): they
    are recorded beside a new ``out`` and a resume under other settings is refused, naming the differences. One
    process writes ``out`` at a time (a second one is refused)."""
    out = Path(out)
    with exclusive(out):
        return _collect(jobs, run, out, features, workers, progress, max_fields, desc, settings)


def _collect(
    jobs: Sequence[J],
    run: Callable[[J], FieldExamples],
    out: Path,
    features: FeatureConfig,
    workers: int,
    progress: bool,
    max_fields: int | None,
    desc: str,
    settings: Mapping[str, Any],
) -> InstructSummary:
    from tqdm import tqdm

    log = log_path(out)
    jobs = list({j.field_id: j for j in jobs}.values())
    _check_settings(out, log, settings)
    done = _reconcile(out, log, header(features))
    _check_fingerprints(log, done, jobs)
    todo = [j for j in jobs if j.field_id not in done]
    skipped = len(jobs) - len(todo)
    if max_fields is not None:
        todo = todo[:max_fields]
    ran = found = examples = 0
    not_exact: list[str] = []
    bar = tqdm(total=len(todo), desc=desc, unit="field", disable=None if progress else True, dynamic_ncols=True)
    try:
        for _, result in make_executor(workers).map_unordered(run, todo):
            _append(out, _rows_text(result))
            _append(log, json.dumps(result.log_entry()) + "\n")
            ran += 1
            found += result.status == "found"
            examples += len(result.actions)
            if not result.replay_exact:
                not_exact.append(result.field_id)
            bar.update(1)
            bar.set_postfix(found=f"{found}/{ran}", examples=examples)
    finally:
        bar.close()
    return InstructSummary(len(jobs), skipped, ran, found, examples, tuple(not_exact))
