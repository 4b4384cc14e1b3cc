"""What a field allows: the full-knowledge search with budgets growing until one finds a path — the reference a
controller's successes are measured against (the share of the *crossable* fields it crosses).

Each field is searched by the A* instructor (it knows the whole field) with each budget of
:attr:`OracleConfig.budgets` in turn, stopping at the first that finds a path. A field no budget crosses is
*uncrossable as far as the oracle knows*: its verdict says how far the search got, in which row and, for a generated
course, which pallet stopped it. The verdicts are kept in one JSON file (:func:`run_oracle`), written after every
field, so an interrupted run resumes where it stopped and a larger budget list searches only the fields still open.

``planlearn terrain oracle --count 20 --seed 100 --pattern rubble --out oracle.json``
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from planlearn.config import check_knobs
from planlearn.errors import InputError
from planlearn.formats import FormatError, JsonObject
from planlearn.io import atomic_write_json, read_json
from planlearn.locks import exclusive
from planlearn.parallel import Executor, make_executor
from planlearn.terrain.control.evaluation import Evaluation
from planlearn.terrain.control.instructor import Instructor, InstructorConfig
from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.sources import FieldSource, source_from_json, source_json

FORMAT, VERSION = "planlearn-oracle", 1


@dataclass(frozen=True)
class OracleConfig:
    """The oracle's searches.

    Raises:
        ValueError: budgets not increasing, or a search setting out of its range.
    """

    budgets: tuple[int, ...] = (400, 1000, 3000)
    """Expansions of each search in turn, increasing; a field is crossable if any finds a path."""
    search: InstructorConfig = field(default_factory=InstructorConfig)
    """Every other setting of the search (its own ``budget`` is replaced by each of ``budgets``)."""

    def __post_init__(self) -> None:
        check_knobs(self)
        if not self.budgets or any(b < 1 for b in self.budgets) or list(self.budgets) != sorted(set(self.budgets)):
            raise ValueError(f"OracleConfig.budgets must be increasing whole numbers ≥ 1, got {list(self.budgets)}")

    def to_json(self) -> JsonObject:
        """The settings as the oracle file records them."""
        return {"budgets": list(self.budgets), "weight": self.search.weight}


@dataclass(frozen=True)
class Verdict:
    """What the oracle found on one field.

    Attributes:
        source: the field.
        crossable: a search found a path.
        budget: the smallest budget that found one (None: none did), and the largest tried.
        tried: the largest budget searched.
        actions: the path's length (found), else the actions to the state nearest the goal.
        reached_x_m: how far along the field the search got (the goal line's x when found).
        stopped_row: uncrossable: the row the nearest state stands in front of (0-based; None when found).
        stopped_pallet: uncrossable on a generated course: its pallet (0-based).
        expanded: expansions of every search together.
        wall_s: wall time of every search together.
    """

    source: FieldSource
    crossable: bool
    budget: int | None
    tried: int
    actions: int
    reached_x_m: float
    stopped_row: int | None
    stopped_pallet: int | None
    expanded: int
    wall_s: float

    @property
    def stopped_at(self) -> str:
        """Where the search of an uncrossable field stopped, in words (``"row 11, pallet 1"``); empty when found."""
        if self.crossable:
            return ""
        return f"row {self.stopped_row}" + (
            "" if self.stopped_pallet is None else f", pallet {self.stopped_pallet + 1}"
        )

    def to_json(self) -> JsonObject:
        """The verdict as the oracle file holds it."""
        return {
            "source": source_json(self.source), "field": self.source.field_id, "crossable": self.crossable,
            "budget": self.budget, "tried": self.tried, "actions": self.actions,
            "reached_x_m": round(self.reached_x_m, 4), "stopped_row": self.stopped_row,
            "stopped_pallet": self.stopped_pallet, "expanded": self.expanded, "wall_s": round(self.wall_s, 2),
        }  # fmt: skip

    @classmethod
    def from_json(cls, obj: Any) -> Verdict:
        """The verdict a :meth:`to_json` object holds.

        Args:
            obj: the object.

        Returns:
            The verdict.

        Raises:
            FormatError: a value missing or of the wrong kind (the message names it).
        """
        try:
            source = source_from_json(str(obj["field"]), obj["source"], "oracle file")
            return cls(source, bool(obj["crossable"]), obj["budget"], int(obj["tried"]), int(obj["actions"]),
                       float(obj["reached_x_m"]), obj["stopped_row"], obj["stopped_pallet"], int(obj["expanded"]),
                       float(obj["wall_s"]))  # fmt: skip
        except (KeyError, TypeError, ValueError) as exc:
            raise FormatError(f"an oracle verdict: {exc}") from None


def verdict(source: FieldSource, config: OracleConfig = OracleConfig(), rover: RoverConfig | None = None,
            start_budget: int | None = None) -> Verdict:  # fmt: skip
    """The oracle on one field: each budget in turn (from ``start_budget`` on) until one finds a path.

    Args:
        source: the field.
        config: the budgets and the search.
        rover: the rover's configuration.
        start_budget: skip the budgets below it (those already known to fail).

    Returns:
        The verdict.
    """
    sim = Rover(source.load(), rover or RoverConfig())
    expanded, wall = 0, 0.0
    budgets = [b for b in config.budgets if start_budget is None or b >= start_budget]
    if not budgets:
        raise ValueError(f"no budget of {list(config.budgets)} is at least {start_budget}")
    for budget in budgets:
        found = Instructor(replace(config.search, budget=budget)).search(sim)
        expanded, wall = expanded + found.expanded, wall + found.wall_s
        if found.found:
            return Verdict(source, True, budget, budget, len(found.actions), round(found.final.pose.x_m, 4), None,
                           None, expanded, round(wall, 2))  # fmt: skip
    nearest = sim.reset()
    for action in found.partial_actions:  # where the largest search came nearest the goal
        nearest = sim.apply(action)
    x = nearest.pose.x_m
    row = min(sim.field.rows - 1, max(0, math.floor(x / sim.field.post_width_m) + 1))  # the row it faces
    pallet = None if source.path is not None else row // source.config.rows_per_pallet
    return Verdict(
        source, False, None, budgets[-1], len(found.partial_actions), round(x, 4), row, pallet, expanded, round(wall, 2)
    )  # rounded as the file keeps them, so a verdict read back is the same


def _job(args: tuple[FieldSource, OracleConfig, int | None]) -> Verdict:
    source, config, start = args
    return verdict(source, config, start_budget=start)


def run_oracle(sources: Sequence[FieldSource], out: str | Path, config: OracleConfig = OracleConfig(), *,
               workers: int = 2, executor: Executor | None = None,
               on_verdict: Callable[[Verdict], None] | None = None) -> list[Verdict]:  # fmt: skip
    """The oracle on every field, its verdicts kept in ``out`` (written after each field; resumed from it).

    A field already in ``out`` is not searched again, unless it was uncrossable there and ``config`` has larger
    budgets: those alone are searched then.

    Args:
        sources: the fields.
        out: the oracle file (JSON).
        config: the budgets and the search (the same weight as a file's, or it is refused).
        workers: processes (fields in parallel).
        executor: where the fields run (overrides ``workers``).
        on_verdict: called with each new verdict (a progress line).

    Returns:
        The verdicts, in the order of ``sources``.

    Raises:
        InputError: ``out`` is not an oracle file, or was made with another search weight.
        OutputLockedError: another process is writing ``out``.
    """
    with exclusive(out):
        known = _load(Path(out), config)
        jobs: list[tuple[FieldSource, OracleConfig, int | None]] = []
        for s in sources:
            v = known.get(s.field_id)
            if v is None:
                jobs.append((s, config, None))
            elif not v.crossable and v.tried < config.budgets[-1]:
                jobs.append((s, config, min(b for b in config.budgets if b > v.tried)))
        for _, new in (executor or make_executor(workers)).map_unordered(_job, jobs):
            old = known.get(new.source.field_id)
            if old is not None:  # the earlier budgets' cost counts too
                new = replace(new, expanded=new.expanded + old.expanded, wall_s=round(new.wall_s + old.wall_s, 2))
            known[new.source.field_id] = new
            _save(Path(out), config, known)
            if on_verdict is not None:
                on_verdict(new)
    return [known[s.field_id] for s in sources]


def _load(path: Path, config: OracleConfig) -> dict[str, Verdict]:
    if not path.exists():
        return {}
    obj, verdicts = _read(path)
    settings = obj.get("config")
    weight = settings.get("weight") if isinstance(settings, dict) else None
    if weight != config.search.weight:
        raise InputError(path, f"its searches were weighted {weight}, these {config.search.weight}: another --out")
    return verdicts


def _save(path: Path, config: OracleConfig, known: dict[str, Verdict]) -> None:
    atomic_write_json(path, {"format": FORMAT, "version": VERSION, "config": config.to_json(),
                             "fields": [v.to_json() for v in known.values()]})  # fmt: skip


def load_verdicts(path: str | Path) -> dict[str, Verdict]:
    """The verdicts an oracle file holds, by field id (whatever budgets and weight made them).

    Args:
        path: the oracle file.

    Returns:
        Its verdicts.

    Raises:
        InputError: no such file, or not an oracle file.
    """
    return _read(path)[1]


def _read(path: str | Path) -> tuple[JsonObject, dict[str, Verdict]]:
    """An oracle file's object and its verdicts, read once."""
    obj = read_json(path)
    if not isinstance(obj, dict) or obj.get("format") != FORMAT:
        raise InputError(path, f'not an oracle file (no "format": "{FORMAT}")')
    try:
        return obj, {v.source.field_id: v for v in (Verdict.from_json(x) for x in obj.get("fields", []))}
    except FormatError as exc:
        raise InputError(path, str(exc)) from None


def oracle_table(evaluation: Evaluation, verdicts: dict[str, Verdict]) -> str:
    """Each controller's successes against what the fields allow.

    Args:
        evaluation: the evaluation.
        verdicts: the oracle's verdicts of (at least) its fields, by field id.

    Returns:
        Markdown: per controller, the crossable fields it crossed (and the share) beside its raw success; then the
        fields the oracle found no path on, each with where its search stopped.

    Raises:
        ValueError: a field of the evaluation without a verdict (the message names them).
    """
    missing = [f.field_id for f in evaluation.fields if f.field_id not in verdicts]
    if missing:
        raise ValueError(f"no oracle verdict for {', '.join(missing[:5])}{' …' if len(missing) > 5 else ''}: run "
                         "terrain oracle on the same fields")  # fmt: skip
    mine = [verdicts[f.field_id] for f in evaluation.fields]
    n, open_ = len(mine), sum(v.crossable for v in mine)
    lines = [f"| controller | crossed of the {open_} crossable | share | raw success |", "|---|---|---|---|"]
    for name in evaluation.controllers:
        successes = {f.field_id: f.runs[name].success for f in evaluation.fields}
        crossed, crossable = crossable_share(successes, mine)
        share = f"{crossed / crossable:.2f}" if crossable else "—"
        lines.append(f"| {name} | {crossed}/{crossable} | {share} | {sum(successes.values())}/{n} |")
    for v in mine:
        if not v.crossable:
            lines.append(f"\nno path on {v.source.field_id} within {v.tried} expansions: the search got to "
                         f"x = {v.reached_x_m:.2f} m ({v.stopped_at})")  # fmt: skip
    return "\n".join(lines)


def crossable_share(successes: dict[str, bool], verdicts: Sequence[Verdict]) -> tuple[int, int]:
    """A controller's successes on the fields the oracle crossed.

    Args:
        successes: each field's success, by field id.
        verdicts: the oracle's verdicts.

    Returns:
        ``(crossed, crossable)``: how many of the crossable fields it crossed, and how many are crossable.
    """
    crossable = [v.source.field_id for v in verdicts if v.crossable and v.source.field_id in successes]
    return sum(successes[f] for f in crossable), len(crossable)
