"""The learning state of a run on the robot (``gait learn --robot robot.toml --json run.json``), saved after every
trial so that a battery change or a crash resumes exactly: :class:`RobotRunRecord`, format
``planlearn.hardware.robot-run/1``.

The file is an attempt's record (:class:`~planlearn.gait.learning.attempt.Attempt`: seed, success, trials, best
distance and parameters so far, …; ``--init-from`` reads it) plus what a resume needs:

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
from typing import Any, ClassVar

from planlearn.errors import InputError
from planlearn.formats import FormatError, JsonObject, SavedJson, expect_format
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.results import domain_sha256, setting_differences
from planlearn.hardware.tracker import MAX_DISTANCE_CM
from planlearn.io import read_json
from planlearn.records import differences, listed

FORMAT = "planlearn.hardware.robot-run/1"


MAX_TRIAL_M = MAX_DISTANCE_CM / 100  # what an operator can answer for a trial
MAX_TRIAL_S = 3600.0  # a trial's time limit is at most an hour
MAX_PARAMETER = 1e6


@dataclass(frozen=True)
class RecordedTrial:
    """One trial run on the robot: where (the free parameters) and what it gave."""

    params: tuple[float, ...]
    outcome: TrialOutcome

    def to_json(self) -> JsonObject:
        """The trial as the file's ``history`` keeps it."""
        o = self.outcome
        return {"params": list(self.params), "distance_m": o.distance_m, "success": o.success, "reason": o.reason,
                "time_s": o.sim_time_s}  # fmt: skip

    @classmethod
    def from_json(cls, obj: Any) -> RecordedTrial:
        """The trial of a ``history`` entry.

        Args:
            obj: the entry.

        Returns:
            The trial.

        Raises:
            FormatError: a field is missing or not a finite number, true/false or a string as it should be.
        """
        if not isinstance(obj, Mapping):
            raise FormatError("expected a trial object with params, distance_m, success, reason, time_s")
        params = obj.get("params")
        if not isinstance(params, list) or not all(_is_number(v) for v in params):
            raise FormatError("params: expected a list of numbers")
        numbers = [obj.get(k) for k in ("distance_m", "time_s")]
        if not all(_is_number(v) for v in numbers) or not isinstance(obj.get("success"), bool):
            raise FormatError("expected numbers distance_m and time_s and a true/false success")
        if not -MAX_TRIAL_M <= obj["distance_m"] <= MAX_TRIAL_M:
            raise FormatError(f"distance_m: expected -{MAX_TRIAL_M:g} to {MAX_TRIAL_M:g} m, got {obj['distance_m']!r}")
        if not 0 <= obj["time_s"] <= MAX_TRIAL_S:
            raise FormatError(f"time_s: expected 0 to {MAX_TRIAL_S:g} s, got {obj['time_s']!r}")
        if any(abs(v) > MAX_PARAMETER for v in params):
            raise FormatError(f"params: expected values of -{MAX_PARAMETER:g} to {MAX_PARAMETER:g}")
        reason = obj.get("reason")
        if not isinstance(reason, str):
            raise FormatError("reason: expected a string")
        outcome = TrialOutcome(float(obj["distance_m"]), obj["success"], reason, float(obj["time_s"]))
        return cls(tuple(float(v) for v in params), outcome)


def _extending(saved: Mapping[str, Any], config: JsonObject) -> JsonObject:
    """``config`` as the file's settings to compare: a larger trial budget than the file's is no difference (the run
    goes on with the same learner; a replay that proposes other trials is still refused)."""
    recorded = saved.get("config")
    hill, old_hill = config.get("hill"), recorded.get("hill") if isinstance(recorded, Mapping) else None
    if not (isinstance(hill, Mapping) and isinstance(old_hill, Mapping)):
        return config
    old, new = old_hill.get("max_trials"), hill.get("max_trials")
    if isinstance(old, int) and isinstance(new, int) and new > old:
        return {**config, "hill": {**hill, "max_trials": old}}
    return config


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _history(history: Any) -> list[RecordedTrial]:
    """The trials of a file's ``history``; a FormatError naming the entry that is wrong."""
    if not isinstance(history, list):
        raise FormatError("history: expected the list of trials")
    trials = []
    for i, t in enumerate(history):
        try:
            trials.append(RecordedTrial.from_json(t))
        except FormatError as exc:
            raise FormatError(f"history[{i}]: {exc}") from None
    return trials


@dataclass(frozen=True)
class RunSettings:
    """The settings of a run besides its configuration that a resume must match."""

    seed: int
    robot_file: str  # the robot file's name
    tracker: str  # "operator" or "camera"

    def to_json(self) -> JsonObject:
        """The settings as the file records them."""
        return {"seed": self.seed, "robot_file": self.robot_file, "tracker": self.tracker}


@dataclass(frozen=True)
class RobotRunRecord(SavedJson):
    """What a run's state file holds: the attempt so far, the settings it was made with, every trial, and whether
    the learner has stopped.

    Examples:
        >>> run = RobotRunRecord.load("run.json")  # doctest: +SKIP
        >>> print(run.table())  # doctest: +SKIP
    """

    FORMAT: ClassVar[str] = FORMAT
    KIND: ClassVar[str] = "a robot run's learning state"

    attempt: Attempt
    """The attempt so far: trials, best distance and parameters."""
    config: GaitConfig
    """What the attempt depends on besides its seed."""
    domain_sha256: str
    """The digest of the domain file the run used: a resume refuses another."""
    settings: RunSettings
    """The seed, robot file and tracker a resume must match."""
    finished: bool
    """Whether the learner has stopped (a success or the budget spent)."""
    history: tuple[RecordedTrial, ...]
    """Every trial: its parameters and outcome, in order."""

    def table(self) -> str:
        """The attempt as ``gait learn`` prints it.

        Returns:
            The outcome on one line, then each learned parameter and its value.
        """
        return self.attempt.table()

    def to_json(self) -> JsonObject:
        """The run as its state file holds it (what ``save`` writes).

        Returns:
            The format, the attempt's record, the configuration, the domain digest, the settings, ``finished`` and the
            history.
        """
        return {
            "format": self.FORMAT,
            **self.attempt.to_record(),
            "config": self.config.to_json(),
            "domain_sha256": self.domain_sha256,
            **self.settings.to_json(),
            "finished": self.finished,
            "history": [t.to_json() for t in self.history],
        }

    @classmethod
    def from_json(cls, obj: Any) -> RobotRunRecord:
        """The run a state file holds.

        Args:
            obj: the file's JSON (its ``format`` must be this one).

        Returns:
            The run; an attempt that names no learner gets the configuration's.

        Raises:
            FormatError: another format, or a field missing or of the wrong type.
            KeyError: a setting is missing.
        """
        o = expect_format(obj, [FORMAT])
        config = GaitConfig.from_json(o["config"])
        settings = RunSettings(int(o["seed"]), str(o["robot_file"]), str(o["tracker"]))
        if not isinstance(o.get("finished"), bool) or not isinstance(o.get("domain_sha256"), str):
            raise FormatError("expected a true/false finished and a domain_sha256 string")
        history = tuple(_history(o.get("history")))
        return cls(Attempt.from_record(o, config.optimizer), config, o["domain_sha256"], settings, o["finished"],
                   history)  # fmt: skip


@dataclass
class RunState:
    """The trials a run has so far, the settings they were made with, and the wall time of earlier sessions."""

    path: Path | None
    config: GaitConfig
    settings: RunSettings
    trials: list[RecordedTrial] = field(default_factory=list)
    earlier_wall_time_s: float = 0.0

    @classmethod
    def open(cls, path: Path | None, config: GaitConfig, settings: RunSettings) -> RunState:
        """The state a run resumes from.

        Args:
            path: the state file (None: nothing saved).
            config: the run's configuration.
            settings: the run's other settings.

        Returns:
            The file's trials and earlier wall time (none when the file does not exist yet, or with no path).

        Raises:
            InputError: the file is not a run file, was made with other settings (each named), or has a bad trial.
        """
        state = cls(path, config, settings)
        if path is None or not path.exists():
            return state
        saved = read_json(path)
        if not isinstance(saved, dict) or saved.get("format") != FORMAT:
            raise InputError(path, f"is not the learning state of a run on a robot (format {FORMAT}); use another "
                             "--json")  # fmt: skip
        run = settings.to_json()
        recorded = {k: saved.get(k) for k in run}
        now = _extending(saved, config.to_json())
        diffs = setting_differences(saved, now, GaitConfig.defaults_json()) + differences(recorded, run)
        if diffs:
            raise InputError(path, f"was made with other settings ({listed(diffs)}); run it with those, or use "
                             "another --json")  # fmt: skip
        try:
            state.trials = _history(saved.get("history"))
        except FormatError as exc:
            raise InputError(path, str(exc)) from None
        wall = saved.get("wall_time_s", 0.0)
        state.earlier_wall_time_s = float(wall) if _is_number(wall) else 0.0
        return state

    def add(self, params: Iterable[float], outcome: TrialOutcome) -> None:
        """Add a trial that ran on the robot.

        Args:
            params: the free parameters it ran.
            outcome: what the tracker measured.
        """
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

    def record(self, attempt: Attempt, finished: bool) -> RobotRunRecord:
        """The state file's contents.

        Args:
            attempt: the attempt so far, or the finished one.
            finished: whether the learner has stopped.

        Returns:
            The record of the run.
        """
        sha = domain_sha256(self.config.domain_path)
        return RobotRunRecord(attempt, self.config, sha, self.settings, finished, tuple(self.trials))

    def save(self, attempt: Attempt, finished: bool) -> None:
        """Rewrite the file (atomically) with the attempt, the settings and every trial; nothing without a path.

        Args:
            attempt: the attempt so far, or the finished one.
            finished: whether the learner has stopped.
        """
        if self.path is not None:
            self.record(attempt, finished).save(self.path)
