"""``gait compare``'s result: every learner on every search space, the same seeds (:class:`Comparison`, the
``gait compare --json`` file, format ``planlearn.gait.comparison/1``); its configuration is
:class:`~planlearn.gait.learning.config.CompareConfig`.

A cell is (optimiser, space). The file keeps every finished attempt of every cell; a rerun resumes them and may add
cells or attempts. Its settings (the gait configuration with the budget, the domain's contents and the versions of
the optimisation libraries) are compared on resume, and a mismatch is refused naming each setting.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import statistics
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from planlearn.errors import InputError, SourceLocation
from planlearn.formats import FormatError, JsonObject, SavedJson
from planlearn.gait.learning.attempt import Attempt, record_schema, resumed_attempt_problem
from planlearn.gait.learning.config import CONFIG_SCHEMA, CompareConfig, GaitConfig, cell_name
from planlearn.gait.learning.results import COUNT, TEXT, checked, setting_differences, versioned
from planlearn.io import read_json
from planlearn.records import differences, listed

LIBRARIES = ("cma", "optuna")


def library_versions() -> dict[str, str]:
    """The installed versions of the optimisation libraries (a learner's attempts depend on them).

    Returns:
        Each library's version, or ``"not installed"``.
    """
    out = {}
    for name in LIBRARIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


# ---- the records --------------------------------------------------------------------------------------------
CELL_ATTEMPT_SCHEMA = record_schema("a cell's attempt record", optimizer=TEXT, space=TEXT, parameters=COUNT,
                                    redraws=COUNT)  # fmt: skip


@dataclass(frozen=True)
class CellAttempt:
    """One attempt of one cell: the attempt (its ``learner`` the cell's optimiser), the cell's space, how many
    parameters it searches, and the infeasible proposals re-drawn (not trials)."""

    attempt: Attempt
    space: str
    parameters: int
    redraws: int

    def __post_init__(self) -> None:
        if self.attempt.learner is None:
            raise ValueError("a cell's attempt names its learner (Attempt.learner)")

    @property
    def cell(self) -> str:
        """The cell's name."""
        return cell_name(str(self.attempt.learner), self.space)

    def to_record(self) -> JsonObject:
        """The record the comparison file keeps (the attempt's, with the learner as ``optimizer``)."""
        record = self.attempt.to_record()
        record.pop("learner", None)
        return {"optimizer": self.attempt.learner, "space": self.space, "parameters": self.parameters, **record,
                "redraws": self.redraws}  # fmt: skip

    @classmethod
    def from_record(cls, obj: Any) -> CellAttempt:
        """The cell attempt a record of the comparison file holds.

        Args:
            obj: the record.

        Returns:
            The cell attempt.

        Raises:
            FormatError: a field is missing or of the wrong type.
        """
        r = checked(obj, CELL_ATTEMPT_SCHEMA)
        return cls(Attempt.from_record(r, str(r["optimizer"])), r["space"], int(r["parameters"]), int(r["redraws"]))


@dataclass(frozen=True)
class CellSummary:
    """A cell's row: successes within the budget; mean, median, min and max trials of the successes; the mean with
    each failure counted at the budget (a lower bound of what the learner would need); the attempts' wall time
    (summed); the parameters searched."""

    attempts: int
    successes: int
    mean: float | None
    median: float | None
    min: int | None
    max: int | None
    mean_at_budget: float | None
    wall_time_s: float
    parameters: int | None

    @classmethod
    def of(cls, records: Iterable[CellAttempt], max_trials: int) -> CellSummary:
        """A cell's row.

        Args:
            records: the cell's attempts.
            max_trials: their budget (a failure counts as this many trials in ``mean_at_budget``).

        Returns:
            The summary.
        """
        rows = list(records)
        trials = [r.attempt.trials for r in rows if r.attempt.success]
        charged = [r.attempt.trials if r.attempt.success else max_trials for r in rows]
        return cls(
            attempts=len(rows), successes=len(trials),
            mean=statistics.fmean(trials) if trials else None, median=statistics.median(trials) if trials else None,
            min=min(trials) if trials else None, max=max(trials) if trials else None,
            mean_at_budget=statistics.fmean(charged) if charged else None,
            wall_time_s=sum(r.attempt.wall_time_s for r in rows), parameters=rows[0].parameters if rows else None,
        )  # fmt: skip

    def to_json(self) -> JsonObject:
        """The summary as the file records it (a key per field)."""
        return dataclasses.asdict(self)


def format_markdown(summary: Mapping[str, CellSummary], max_trials: int) -> str:
    """The comparison's Markdown table, as ``gait compare`` prints it.

    Args:
        summary: each cell's row, by the cell's name.
        max_trials: the budget (named in the failures-at-the-budget column).

    Returns:
        One row per cell: successes within the budget, trials of the successes, the mean with failures at the
        budget, wall time (the attempts' own, summed).
    """

    def num(v: float | None) -> str:
        return "–" if v is None else f"{v:.1f}" if isinstance(v, float) else str(v)

    head = (
        "| optimiser | space | parameters | successes | mean trials | median trials"
        f" | mean, failures at {max_trials} | wall time (s) |"
    )
    lines = [head, "|---|---|---:|---:|---:|---:|---:|---:|"]
    for cell, r in summary.items():
        optimizer, space = cell.split("/", 1)
        lines.append(
            f"| {optimizer} | {space} | {num(r.parameters)} | {r.successes}/{r.attempts} | {num(r.mean)}"
            f" | {num(r.median)} | {num(r.mean_at_budget)} | {r.wall_time_s:.0f} |"
        )
    return "\n".join(lines)


# ---- the comparison -----------------------------------------------------------------------------------------
COMPARISON_SCHEMA: JsonObject = {
    "type": "object",
    "required": ["config", "max_trials", "cells"],
    "properties": {
        "config": CONFIG_SCHEMA,
        "max_trials": COUNT,
        "domain_sha256": TEXT,
        "libraries": {"type": "object", "additionalProperties": TEXT, "description": "an object of versions"},
        "cells": {
            "type": "object",
            "additionalProperties": {
                "type": "array",
                "items": CELL_ATTEMPT_SCHEMA,
                "description": "a cell's attempt records (an array)",
            },
            "description": "the attempts by cell (an object)",
        },
    },
}


@dataclass(frozen=True)
class Comparison(SavedJson):
    """A comparison's attempts by cell, and what they were made with.

    ``gait`` is the configuration every attempt shares ([`CompareConfig.shared`][]: the budget as its hill
    climber's, the learner each cell's own). A run's result holds the cells and attempts it was asked for, its
    first seed, the attempts per cell, its wall time and how many attempts it ran (the rest came from the file); a
    file holds every attempt it kept, and records none of those four.

    Examples:
        >>> print(Comparison.load("compare.json").table())  # doctest: +SKIP
    """

    FORMAT: ClassVar[str] = "planlearn.gait.comparison/1"
    KIND: ClassVar[str] = "a gait comparison"

    gait: GaitConfig
    """The configuration every attempt shares."""
    max_trials: int
    """The trial budget of every attempt."""
    cells: Mapping[str, tuple[CellAttempt, ...]]
    """Each cell's attempts (``learner × space``), by cell name."""
    libraries: Mapping[str, str] = field(default_factory=dict)
    """The learners' libraries and their versions."""
    domain_sha256: str | None = None
    """The action domain's digest: a resume refuses another domain."""
    seed: int | None = None
    """A run's first seed (None in a file)."""
    attempts: int | None = None
    """A run's attempts per cell (None in a file)."""
    wall_time_s: float | None = None
    """How long a run took (seconds; None in a file)."""
    attempts_run: int | None = None
    """How many attempts a run ran; the rest came from the file (None in a file)."""

    def summary(self) -> dict[str, CellSummary]:
        """Each cell's figures: successes, the trials they took (mean, median, min, max), the mean at the budget.

        Returns:
            Each cell's row, by cell name, in the cells' order.
        """
        return {cell: CellSummary.of(records, self.max_trials) for cell, records in self.cells.items()}

    def table(self) -> str:
        """The comparison as ``gait compare`` prints it.

        Returns:
            A Markdown table, one row per cell.
        """
        return format_markdown(self.summary(), self.max_trials)

    def to_json(self) -> JsonObject:
        """The comparison as ``save`` writes it.

        Returns:
            The format, settings, domain digest, library versions, budget, cells and summaries (and a run's seed,
            attempts, wall time and attempts run).
        """
        out: JsonObject = {"format": self.FORMAT, "config": self.gait.to_json()}
        if self.domain_sha256 is not None:
            out["domain_sha256"] = self.domain_sha256
        out |= {
            "libraries": dict(self.libraries),
            "max_trials": self.max_trials,
            "cells": {cell: [r.to_record() for r in records] for cell, records in self.cells.items()},
            "summary": {cell: s.to_json() for cell, s in self.summary().items()},
        }
        run = {"seed": self.seed, "attempts": self.attempts, "wall_time_s": self.wall_time_s,
               "attempts_run": self.attempts_run}  # fmt: skip
        return out | {k: v for k, v in run.items() if v is not None}

    @classmethod
    def from_json(cls, obj: Any) -> Comparison:
        """The comparison of a file [`to_json`][] wrote.

        Args:
            obj: the file's JSON (with its format key, or an older version-1 file without one).

        Returns:
            The comparison (its summaries are recomputed from its attempts).

        Raises:
            FormatError: another format, or a field missing or of the wrong type (the message says which).
        """
        o = checked(versioned(obj, cls.FORMAT), COMPARISON_SCHEMA)
        cells = {str(c): tuple(CellAttempt.from_record(r) for r in rs) for c, rs in o["cells"].items()}
        counts = {k: int(o[k]) if isinstance(o.get(k), int) else None for k in ("seed", "attempts", "attempts_run")}
        wall = o.get("wall_time_s")
        return cls(
            GaitConfig.from_json(o["config"]), int(o["max_trials"]), cells, dict(o.get("libraries", {})),
            o.get("domain_sha256"), wall_time_s=float(wall) if isinstance(wall, int | float) else None, **counts,
        )  # fmt: skip


def finished_cells(path: Path, config: CompareConfig) -> dict[str, dict[int, CellAttempt]]:
    """What a resumed comparison already has.

    Args:
        path: the comparison file (it need not exist).
        config: the resumed run's comparison.

    Returns:
        The file's finished attempts by cell and seed ({} when there is no file).

    Raises:
        InputError: the file is not a comparison file, or holds attempts of other settings (each named).
    """
    if not path.exists():
        return {}
    saved = read_json(path, allow_nan=True)  # best_distance_m is -Infinity when an attempt ran no trials
    where = SourceLocation(str(path))
    if not isinstance(saved, dict) or not isinstance(saved.get("cells"), dict):
        raise InputError(where, "is not a gait comparison file (expected an object with 'config' and 'cells')")
    diffs = setting_differences(saved, config.settings(), GaitConfig.defaults_json())
    diffs += differences({"libraries": saved.get("libraries", {})}, {"libraries": library_versions()})
    if diffs:
        raise InputError(where, f"holds attempts of other settings ({listed(diffs)}); use another --json or delete it")
    try:
        comparison = Comparison.from_json(saved)
    except (FormatError, TypeError, ValueError) as exc:
        raise InputError(where, f"is not a gait comparison file ({exc})") from None
    for cell, records in comparison.cells.items():
        problem = resumed_attempt_problem([r.attempt for r in records], config.gait, config.max_trials)
        if problem is not None:
            raise InputError(where, f"was not written by this run (cell {cell}: {problem}); use another --json or "
                             "delete it")  # fmt: skip
    return {cell: {r.attempt.seed: r for r in records} for cell, records in comparison.cells.items()}
