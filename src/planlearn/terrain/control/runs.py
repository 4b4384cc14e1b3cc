"""One evaluation's records: each controller's :class:`Run` on a field, a field's :class:`FieldResult`, and a
controller's :class:`ControllerSummary` over the fields. They are written and read inside an evaluation's file,
whose owner is :mod:`planlearn.terrain.control.evaluation` (docs/reference/formats/evaluation-json.md)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planlearn.errors import InputError
from planlearn.formats import FormatError, JsonObject, JsonValue
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Outcome
from planlearn.terrain.world.sources import FieldSource, source_from_json, source_json

POSE_DECIMALS = 4  # 0.1 mm and 0.1 mrad: far below what a figure shows, and the JSON stays small
_RUN_KEYS = ("outcome", "reason", "detail", "actions", "distance_m", "wall_s", "action_sequence", "path")
Pose3 = tuple[float, float, float]


def path_of(start: Outcome, outcomes: Sequence[Outcome]) -> tuple[Pose3, ...]:
    """The tracked poses, (x_m, y_m, yaw_rad) at the start and after each action, rounded as the JSON keeps them."""
    return tuple(
        (round(o.pose.x_m, POSE_DECIMALS), round(o.pose.y_m, POSE_DECIMALS), round(o.pose.yaw_rad, POSE_DECIMALS))
        for o in (start, *outcomes)
    )


@dataclass(frozen=True)
class Run:
    """One controller's run on one field.

    Attributes:
        success: it crossed the field.
        reason: ``"success"``, or how it failed: ``"stuck"``, ``"flipped"``, ``"left-field"``, ``"timeout"``,
            ``"physics"``, ``"no-path"`` (none found) or ``"path-ended"`` (a path used up, the world off the plan).
        detail: what the rover's run said of its end.
        actions: actions driven.
        distance_m: x gained from the start.
        wall_s: wall time of the run (the instructor's search included).
        action_sequence: the actions driven, in order.
        path: the tracked pose (x_m, y_m, yaw_rad) at the start and after each action.
        figures: the controller's own figures (decision times, expansions, …).
    """

    success: bool
    reason: str
    detail: str
    actions: int
    distance_m: float
    wall_s: float = 0.0
    action_sequence: tuple[str, ...] = ()
    path: tuple[Pose3, ...] = ()
    figures: Mapping[str, JsonValue] = field(default_factory=dict)

    def number(self, name: str) -> float | None:
        """A figure of the controller's that is one number.

        Args:
            name: the figure's name (``expanded``, ``decisions``, …).

        Returns:
            Its value; None when the controller reports none, or not a number."""
        value = self.figures.get(name)
        return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None

    def numbers(self, name: str) -> tuple[float, ...]:
        """A figure of the controller's that is a list of numbers.

        Args:
            name: the figure's name (``decision_ms``, ``expanded`` per decision, …).

        Returns:
            Its numbers; empty when the controller reports none."""
        value = self.figures.get(name)
        if not isinstance(value, list | tuple):
            return ()
        return tuple(float(v) for v in value if isinstance(v, int | float) and not isinstance(v, bool))

    def to_json(self) -> JsonObject:
        """The run as the evaluation file holds it.

        Returns:
            Its attributes, ``outcome`` (``"success"``/``"failure"``) for ``success``, the figures inline.
        """
        return {
            "outcome": "success" if self.success else "failure",
            "reason": self.reason,
            "detail": self.detail,
            "actions": self.actions,
            "distance_m": self.distance_m,
            "wall_s": self.wall_s,
            **self.figures,
            "action_sequence": list(self.action_sequence),
            "path": [list(p) for p in self.path],
        }

    @classmethod
    def from_json(cls, obj: Any) -> Run:
        """The run a :meth:`to_json` object holds.

        Args:
            obj: the object.

        Returns:
            The run.

        Raises:
            FormatError: a value of the wrong kind (the message names it).
        """
        if not isinstance(obj, Mapping):
            raise FormatError(f"a run is an object, got {type(obj).__name__}")
        if obj["outcome"] not in ("success", "failure"):
            raise FormatError(f"a run's outcome is 'success' or 'failure', got {obj['outcome']!r}")
        path = tuple(_pose(p) for p in obj.get("path", ()))
        run = cls(
            success=obj["outcome"] == "success",
            reason=_text(obj["reason"], "reason"),
            detail=_text(obj.get("detail", ""), "detail"),
            actions=_count(obj["actions"], "actions"),
            distance_m=number(obj.get("distance_m", 0.0), "distance_m"),
            wall_s=number(obj.get("wall_s", 0.0), "wall_s"),
            action_sequence=tuple(_text(a, "action_sequence") for a in obj.get("action_sequence", ())),
            path=path,
            figures={k: v for k, v in obj.items() if k not in _RUN_KEYS},
        )
        _check_run(run)
        return run


MAX_ACTIONS = 100_000  # one-second actions: more than a day of driving
MAX_DISTANCE_M = 1_000.0  # a field is at most 100 m long


def _check_run(run: Run) -> None:
    """A run's numbers in their ranges and agreeing with each other, as planlearn writes them."""
    if run.actions > MAX_ACTIONS:
        raise FormatError(f"actions: expected at most {MAX_ACTIONS}, got {run.actions}")
    if run.action_sequence and len(run.action_sequence) != run.actions:
        raise FormatError(f"actions is {run.actions}, but action_sequence has {len(run.action_sequence)}")
    if not abs(run.distance_m) <= MAX_DISTANCE_M:
        raise FormatError(f"distance_m: expected -{MAX_DISTANCE_M:g} to {MAX_DISTANCE_M:g} m, got {run.distance_m!r}")
    if not 0 <= run.wall_s <= 1e7:
        raise FormatError(f"wall_s: expected 0 to 1e7 s, got {run.wall_s!r}")


@dataclass(frozen=True)
class FieldResult:
    """Every controller's run on one field.

    Attributes:
        source: where the field came from (enough to rebuild it).
        field_sha256: the terrain's fingerprint when it was driven (a figure drawn later checks it).
        runs: each controller's run, by name, in the evaluation's order.
    """

    source: FieldSource
    field_sha256: str
    runs: Mapping[str, Run]

    @property
    def field_id(self) -> str:
        """The field's id."""
        return self.source.field_id

    def to_json(self) -> JsonObject:
        """The field's results as the evaluation file holds them.

        Returns:
            The field's id, its source (with the terrain's fingerprint) and each controller's run.
        """
        return {
            "field": self.field_id,
            "source": {**source_json(self.source), "field_sha256": self.field_sha256},
            "controllers": {name: run.to_json() for name, run in self.runs.items()},
        }

    @classmethod
    def from_json(cls, obj: Any) -> FieldResult:
        """The field's results a :meth:`to_json` object holds.

        Args:
            obj: the object.

        Returns:
            The field's results.

        Raises:
            FormatError: a value of the wrong kind, or a source that does not rebuild a field.
        """
        if not isinstance(obj, Mapping):
            raise FormatError(f"a field's results are an object, got {type(obj).__name__}")
        fid = _text(obj["field"], "field")
        source = obj["source"]
        runs = obj["controllers"]
        if not isinstance(runs, Mapping):
            raise FormatError(f"field {fid!r}: 'controllers' is an object of runs by name")
        try:
            parsed = {str(name): Run.from_json(run) for name, run in runs.items()}
        except (FormatError, KeyError, TypeError, ValueError) as exc:
            raise FormatError(f"field {fid!r}: {_why(exc)}") from None
        sha = source.get("field_sha256", "") if isinstance(source, Mapping) else ""
        try:
            rebuilt = source_from_json(fid, source)
        except InputError as exc:  # the source's own message; the file is named by whoever reads it
            raise FormatError(exc.message) from None
        return cls(rebuilt, str(sha), parsed)


@dataclass(frozen=True)
class ControllerSummary:
    """One controller over the fields of an evaluation.

    Attributes:
        fields: fields driven.
        successes: fields crossed.
        failures: failures by reason, most first.
        mean_actions: actions per run.
        mean_actions_success: actions per crossing (None without one).
        mean_distance_m: x gained per run.
    """

    fields: int
    successes: int
    failures: Mapping[str, int]
    mean_actions: float
    mean_actions_success: float | None
    mean_distance_m: float

    @property
    def success_rate(self) -> float:
        """Successes over fields, rounded to 4 decimals (0 without fields)."""
        return round(self.successes / self.fields, 4) if self.fields else 0.0

    @classmethod
    def of(cls, runs: Sequence[Run]) -> ControllerSummary:
        """The summary of a controller's runs.

        Args:
            runs: its run on each field.

        Returns:
            The counts and means over them."""
        wins = [r for r in runs if r.success]
        return cls(
            fields=len(runs),
            successes=len(wins),
            failures=dict(Counter(r.reason for r in runs if not r.success).most_common()),
            mean_actions=round(float(np.mean([r.actions for r in runs])), 2) if runs else 0.0,
            mean_actions_success=round(float(np.mean([r.actions for r in wins])), 2) if wins else None,
            mean_distance_m=round(float(np.mean([r.distance_m for r in runs])), 3) if runs else 0.0,
        )

    def rate(self) -> str:
        """The success rate as the tables print it.

        Returns:
            ``successes/fields = rate`` (``7/10 = 70%``)."""
        return f"{self.successes}/{self.fields} = {self.success_rate:.0%}"

    def to_json(self) -> JsonObject:
        """The summary as the evaluation file holds it.

        Returns:
            Its attributes and ``success_rate``, by name.
        """
        return {
            "fields": self.fields,
            "successes": self.successes,
            "success_rate": self.success_rate,
            "failures": dict(self.failures),
            "mean_actions": self.mean_actions,
            "mean_actions_success": self.mean_actions_success,
            "mean_distance_m": self.mean_distance_m,
        }


def format_table(summary: Mapping[str, ControllerSummary], world: WorldPhysics = NOMINAL_WORLD) -> str:
    """Success rate, failure reasons and mean actions per controller, as a Markdown table; below it, a line naming
    the reality gap when the world was not nominal."""
    lines = ["| controller | success | failures | mean actions (successes) |", "|---|---|---|---|"]
    for name, s in summary.items():
        fails = ", ".join(f"{k} {v}" for k, v in s.failures.items()) or "—"
        ok = "—" if s.mean_actions_success is None else f"{s.mean_actions_success:.1f}"
        lines.append(f"| {name} | {s.rate()} | {fails} | {s.mean_actions:.1f} ({ok}) |")
    if not world.nominal:
        lines += ["", f"Reality gap: {world.describe()}; the planners' model is nominal."]
    return "\n".join(lines)


def _why(exc: BaseException) -> str:
    return f"missing key {exc}" if isinstance(exc, KeyError) else str(exc)


def _text(value: Any, name: str) -> str:
    if not isinstance(value, str):
        raise FormatError(f"{name} is a string, got {value!r}")
    return value


def _count(value: Any, name: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise FormatError(f"{name} is a whole number ≥ 0, got {value!r}")
    return value


def number(value: Any, name: str) -> float:
    """``value`` as a number (a :class:`~planlearn.formats.FormatError` naming ``name`` otherwise)."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise FormatError(f"{name} is a number, got {value!r}")
    return float(value)


def _pose(value: Any) -> Pose3:
    """[x, y] or [x, y, yaw]; NaN where a run ended in a physics failure."""
    if not isinstance(value, list | tuple) or len(value) not in (2, 3):
        raise FormatError(f"a pose is [x, y, yaw], got {value!r}")
    x, y, *rest = (number(v, "a pose's value") for v in value)
    return (x, y, rest[0] if rest else math.nan)
