"""The learning state of a run on the robot (``gait learn --robot robot.toml --json run.json``), saved after every
trial so that a battery change or a crash resumes exactly.

The file is a ``gait learn --json`` record (the fields of :class:`~planlearn.gait.learning.experiment.AttemptRecord`:
seed,
success, trials, best distance and parameters so far, …; ``--init-from`` reads it) plus what a resume needs:

- the settings the trials were made with: ``config`` (a ``GaitConfig``), ``domain_sha256`` (the domain file's
  contents), ``seed``, ``robot_file`` (the robot file's ``name``) and ``tracker`` (``operator`` or ``camera``): a
  resume with any other is refused, naming each difference
  (:func:`planlearn.gait.learning.results.setting_differences`);
- ``history``: each trial's free-parameter vector (``params``, in the space's order; JSON keeps a float exactly) and
  its outcome (``distance_m``, ``success``, ``reason``, ``time_s``);
- ``finished``: the learner has stopped (a success, or the budget spent).

Each save rewrites the whole file atomically (:func:`planlearn.io.atomic_write_json`); the run holds the file's lock
(:func:`planlearn.locks.exclusive`) for as long as it writes it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planlearn.errors import InputError
from planlearn.gait.learning.experiment import GaitConfig
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.results import domain_sha256, setting_differences
from planlearn.io import atomic_write_json, read_json
from planlearn.records import differences, listed

FORMAT = "planlearn.gait.robots.robot-run/1"


@dataclass(frozen=True)
class RecordedTrial:
    """One trial run on the robot: where (the free parameters) and what it gave."""

    params: tuple[float, ...]
    outcome: TrialOutcome

    def to_json(self) -> dict[str, Any]:
        o = self.outcome
        return {"params": list(self.params), "distance_m": o.distance_m, "success": o.success, "reason": o.reason,
                "time_s": o.sim_time_s}  # fmt: skip

    @classmethod
    def from_json(cls, obj: Any, where: str) -> RecordedTrial:
        if not isinstance(obj, Mapping):
            raise InputError(where, "expected a trial object with params, distance_m, success, reason, time_s")
        params = obj.get("params")
        if not isinstance(params, list) or not all(_is_number(v) for v in params):
            raise InputError(where, "params: expected a list of numbers")
        numbers = [obj.get(k) for k in ("distance_m", "time_s")]
        if not all(_is_number(v) for v in numbers) or not isinstance(obj.get("success"), bool):
            raise InputError(where, "expected numbers distance_m and time_s and a true/false success")
        reason = obj.get("reason")
        if not isinstance(reason, str):
            raise InputError(where, "reason: expected a string")
        outcome = TrialOutcome(float(obj["distance_m"]), obj["success"], reason, float(obj["time_s"]))
        return cls(tuple(float(v) for v in params), outcome)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


@dataclass
class RunState:
    """The trials a run has so far, the settings they were made with, and the wall time of earlier sessions."""

    path: Path | None
    config: dict[str, Any]  # GaitConfig.to_json()
    run: dict[str, Any]  # the other settings: seed, robot_file, tracker
    trials: list[RecordedTrial] = field(default_factory=list)
    earlier_wall_time_s: float = 0.0

    @classmethod
    def open(cls, path: Path | None, config: Mapping[str, Any], run: Mapping[str, Any]) -> RunState:
        """The state of ``path`` (empty when it does not exist yet, or with no path); refused when it was made
        with other settings or is not a run file."""
        state = cls(path, dict(config), dict(run))
        if path is None or not path.exists():
            return state
        saved = read_json(path)
        if not isinstance(saved, dict) or saved.get("format") != FORMAT:
            raise InputError(path, f"is not the learning state of a run on a robot (format {FORMAT}); use another "
                             "--json")  # fmt: skip
        recorded = {k: saved.get(k) for k in state.run}
        diffs = setting_differences(saved, state.config, GaitConfig.defaults_json()) + differences(recorded, state.run)
        if diffs:
            raise InputError(path, f"was made with other settings ({listed(diffs)}); run it with those, or use "
                             "another --json")  # fmt: skip
        history = saved.get("history")
        if not isinstance(history, list):
            raise InputError(path, "history: expected the list of trials")
        state.trials = [RecordedTrial.from_json(t, f"{path}: history[{i}]") for i, t in enumerate(history)]
        wall = saved.get("wall_time_s", 0.0)
        state.earlier_wall_time_s = float(wall) if _is_number(wall) else 0.0
        return state

    def add(self, params: Iterable[float], outcome: TrialOutcome) -> None:
        self.trials.append(RecordedTrial(tuple(map(float, params)), outcome))

    def best(self) -> tuple[int, float]:
        """The index of the best trial so far (the first of the longest walks; the last trial if it succeeded,
        as the learners report) and its distance; (-1, -inf) before any trial."""
        if not self.trials:
            return -1, -math.inf
        if self.trials[-1].outcome.success:
            return len(self.trials) - 1, self.trials[-1].outcome.distance_m
        distances = [t.outcome.distance_m for t in self.trials]
        top = max(distances)
        return distances.index(top), top

    def save(self, record: Mapping[str, Any], finished: bool) -> None:
        """Rewrite the file with ``record`` (an AttemptRecord's JSON), the settings and every trial."""
        if self.path is None:
            return
        atomic_write_json(self.path, self.to_json(record, finished))

    def to_json(self, record: Mapping[str, Any], finished: bool) -> dict[str, Any]:
        return {
            "format": FORMAT,
            **record,
            "config": self.config,
            "domain_sha256": domain_sha256(str(self.config["domain_path"])),
            **self.run,
            "finished": finished,
            "history": [t.to_json() for t in self.trials],
        }
