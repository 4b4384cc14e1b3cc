"""The paper's experiment (§6): independent learning attempts, each from its own seeded random start, and the
experiment's file (:class:`Experiment`, ``gait experiment --json``, format ``planlearn.gait.experiment/1``).

Attempt i uses seed ``seed + i`` (so ``gait learn --seed`` reproduces it alone). The problem is solved once and
sent to the attempts, which run in parallel processes; after each one finishes the file is rewritten atomically with
every finished attempt, so an interrupted experiment resumes from the attempts it already has. A rerun with fewer
attempts, other seeds or more keeps every finished attempt in the file (the result holds the ones asked for). The
file records the configuration and the domain file's contents, and a rerun whose settings differ is refused, naming
each differing setting (:func:`~planlearn.gait.learning.results.setting_differences`).
"""

from __future__ import annotations

import contextlib
import statistics
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from planlearn.errors import InputError, SourceLocation
from planlearn.formats import FormatError, JsonObject, SavedJson
from planlearn.gait.learning.attempt import ATTEMPT_SCHEMA, Attempt, resumed_attempt_problem, run_attempt
from planlearn.gait.learning.config import CONFIG_SCHEMA, GaitConfig
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.learning.results import (
    INTEGER,
    TEXT,
    checked,
    domain_sha256,
    setting_differences,
    versioned,
)
from planlearn.gait.robots.registry import DEFAULT_ROBOT, robot_spec
from planlearn.io import read_json
from planlearn.locks import exclusive
from planlearn.parallel import make_executor
from planlearn.records import listed


@dataclass(frozen=True)
class Summary:
    """The paper's row of an experiment: attempts, successes, and the trials of the successful attempts (min, max,
    mean, median; None without a success), as the paper reports them."""

    attempts: int
    """Attempts made."""
    successes: int
    """Attempts that reached the target."""
    min: int | None
    """The fewest trials a success took."""
    max: int | None
    """The most trials a success took."""
    mean: float | None
    """The successes' mean trials."""
    median: float | None
    """The successes' median trials."""

    @classmethod
    def of(cls, attempts: Iterable[Attempt]) -> Summary:
        """The paper's row of some attempts.

        Args:
            attempts: the attempts.

        Returns:
            Their summary.
        """
        rows = list(attempts)
        trials = [a.trials for a in rows if a.success]
        if not trials:
            return cls(len(rows), 0, None, None, None, None)
        return cls(len(rows), len(trials), min(trials), max(trials), statistics.fmean(trials),
                   statistics.median(trials))  # fmt: skip

    def to_json(self) -> JsonObject:
        """The summary as the experiment file records it.

        Returns:
            A key per field.
        """
        return {"attempts": self.attempts, "successes": self.successes, "min": self.min, "max": self.max,
                "mean": self.mean, "median": self.median}  # fmt: skip


PAPER = Summary(attempts=15, successes=14, min=9, max=92, mean=42.0, median=None)
"""The paper's own row (Cycloid II, §6; it gives no median)."""
PAPER_NAME = "paper (Cycloid II, §6)"


def format_table(rows: Mapping[str, Summary]) -> str:
    """A plain-text table of summaries, as ``gait experiment`` prints it.

    Args:
        rows: a summary per row name (``PAPER_NAME: PAPER`` for the paper's row).

    Returns:
        The table, one row per name (``–`` where a value is None).
    """
    width = max(28, *(len(name) for name in rows))
    head = f"{'':{width}s} {'attempts':>8s} {'successes':>9s} {'min':>5s} {'max':>5s} {'mean':>6s} {'median':>6s}"
    lines = [head, "-" * len(head)]
    for name, s in rows.items():

        def cell(v: float | None, w: int) -> str:
            return f"{'–':>{w}s}" if v is None else f"{v:>{w}.1f}" if isinstance(v, float) else f"{v:>{w}}"

        lines.append(
            f"{name:{width}s} {cell(s.attempts, 8)} {cell(s.successes, 9)} {cell(s.min, 5)} {cell(s.max, 5)}"
            f" {cell(s.mean, 6)} {cell(s.median, 6)}"
        )
    return "\n".join(lines)


EXPERIMENT_SCHEMA: JsonObject = {
    "type": "object",
    "required": ["config", "attempts"],
    "properties": {
        "config": CONFIG_SCHEMA,
        "seed": INTEGER,
        "domain_sha256": TEXT,
        "attempts": {"type": "array", "items": ATTEMPT_SCHEMA, "description": "the attempts' records (an array)"},
    },
}


@dataclass(frozen=True)
class Experiment(SavedJson):
    """An experiment: its configuration, its first seed, its attempts, and the wall time of the run that returned it.

    Examples:
        >>> experiment = Experiment.load("runs/gait.json")  # doctest: +SKIP
        >>> experiment.summary().successes  # doctest: +SKIP
        15
    """

    FORMAT: ClassVar[str] = "planlearn.gait.experiment/1"
    KIND: ClassVar[str] = "a gait experiment"

    config: GaitConfig
    """What every attempt depends on besides its seed."""
    seed: int
    """The first seed: attempt i ran on seed ``seed + i``."""
    attempts: tuple[Attempt, ...]
    """The attempts (a file holds every attempt it kept, in seed order)."""
    wall_time_s: float | None = None
    """How long the run that returned it took (seconds; None for a file, which records none)."""
    domain_sha256: str | None = None
    """The digest of the domain file its attempts used."""

    def summary(self) -> Summary:
        """The paper's row of the attempts.

        Returns:
            Attempts, successes, and the trials of the successes (min, max, mean, median).
        """
        return Summary.of(self.attempts)

    def name(self) -> str:
        """The experiment's row name in [`table`][].

        Returns:
            ``"planlearn (tpe-centred, plan-constrained)"``: the learner, constrained or the ablation, and the
            robot's name when it is not the cycloid.
        """
        c = self.config
        name = f"planlearn ({c.optimizer}, " + ("plan-constrained" if c.constrained else "unconstrained")
        if c.robot == DEFAULT_ROBOT:
            return name + ")"
        try:
            robot = robot_spec(c.robot).name
        except InputError:  # a description file that is gone: its path says which robot it was
            robot = c.robot
        return f"{name}, {robot})"

    def table(self) -> str:
        """The experiment's summary beside the paper's row, as ``gait experiment`` prints it.

        Returns:
            A plain-text table of the two rows.
        """
        return format_table({self.name(): self.summary(), PAPER_NAME: PAPER})

    def to_json(self) -> JsonObject:
        """The experiment as ``save`` writes it.

        Returns:
            The format, configuration, domain digest, first seed, attempts and their summary (and the wall time).
        """
        out: JsonObject = {"format": self.FORMAT, "config": self.config.to_json()}
        if self.domain_sha256 is not None:
            out["domain_sha256"] = self.domain_sha256
        out |= {"seed": self.seed, "attempts": [a.to_record() for a in self.attempts],
                "summary": self.summary().to_json()}  # fmt: skip
        if self.wall_time_s is not None:
            out["wall_time_s"] = self.wall_time_s
        return out

    @classmethod
    def from_json(cls, obj: Any) -> Experiment:
        """The experiment of a file [`to_json`][] wrote.

        Args:
            obj: the file's JSON (with its format key, or an older version-1 file without one).

        Returns:
            The experiment (its summary is recomputed from its attempts; attempts that name no learner get the
            configuration's).

        Raises:
            FormatError: another format, or a field missing or of the wrong type (the message says which).
            TypeError: a hill-climber or realism setting that does not exist.
            ValueError: a setting out of its range.
        """
        o = checked(versioned(obj, cls.FORMAT), EXPERIMENT_SCHEMA)
        config = GaitConfig.from_json(o["config"])
        attempts = tuple(Attempt.from_record(r, config.optimizer) for r in o["attempts"])
        seed = int(o["seed"]) if "seed" in o else min((a.seed for a in attempts), default=0)
        wall = o.get("wall_time_s")
        return cls(config, seed, attempts, float(wall) if isinstance(wall, int | float) else None,
                   o.get("domain_sha256"))  # fmt: skip


def finished_attempts(path: Path, config: GaitConfig) -> dict[int, Attempt]:
    """What a resumed experiment already has.

    Args:
        path: the experiment file (it need not exist).
        config: the resumed run's configuration.

    Returns:
        The file's finished attempts by seed ({} when there is no file).

    Raises:
        InputError: the file is not an experiment file, or holds attempts of other settings (each named).
    """
    if not path.exists():
        return {}
    saved = read_json(path, allow_nan=True)  # best_distance_m is -Infinity when an attempt ran no trials
    where = SourceLocation(str(path))
    if not isinstance(saved, dict) or not isinstance(saved.get("attempts"), list):
        raise InputError(where, "is not a gait experiment file (expected an object with 'config' and 'attempts')")
    diffs = setting_differences(saved, config.to_json(), GaitConfig.defaults_json())
    if diffs:
        raise InputError(where, f"holds attempts of other settings ({listed(diffs)}); use another --json or delete it")
    try:
        experiment = Experiment.from_json(saved)
    except (FormatError, TypeError, ValueError) as exc:
        raise InputError(where, f"is not a gait experiment file ({exc})") from None
    problem_ = resumed_attempt_problem(experiment.attempts, config)
    if problem_ is not None:
        raise InputError(where, f"was not written by this run ({problem_}); use another --json or delete it")
    return {a.seed: a for a in experiment.attempts}


def _attempt_job(job: tuple[int, GaitConfig, GaitProblem]) -> Attempt:
    seed, config, gait_problem = job
    return run_attempt(seed, config, gait_problem=gait_problem)


def run_experiment(
    attempts: int,
    seed: int,
    config: GaitConfig,
    workers: int = 2,
    json_path: str | Path | None = None,
    progress: bool = True,
    *,
    gait_problem: GaitProblem | None = None,
) -> Experiment:
    """The experiment: attempt i on seed ``seed + i``, in parallel, kept in ``json_path`` and resumed from it.

    Args:
        attempts: how many attempts.
        seed: the first attempt's seed.
        config: the configuration of every attempt.
        workers: parallel processes (or Ray CPUs, under ``use_executor``).
        json_path: the experiment file; an existing one with the same settings is resumed.
        progress: show a progress bar.
        gait_problem: the configuration's solved problem; None: solved here.

    Returns:
        The attempts asked for (the file keeps every one it has), and this run's wall time.

    Raises:
        InputError: the file is not an experiment file, or holds attempts of other settings.
    """
    from tqdm import tqdm

    path = Path(json_path) if json_path else None
    with exclusive(path) if path else contextlib.nullcontext():  # one writer per file
        done = finished_attempts(path, config) if path else {}
        seeds = [seed + i for i in range(attempts)]
        todo = [s for s in seeds if s not in done]
        t0 = time.perf_counter()
        sha = domain_sha256(config.domain_path)
        solved = (gait_problem or problem(config)) if todo else None
        jobs = [(s, config, solved) for s in todo if solved is not None]
        bar = tqdm(
            total=attempts,
            initial=attempts - len(todo),
            desc="attempts",
            disable=None if progress else True,
            unit="att",
        )
        with bar:
            for (s, _, _), attempt in make_executor(workers).map_unordered(_attempt_job, jobs):
                done[s] = attempt
                if path:  # after each attempt: an interruption keeps it
                    kept = tuple(done[k] for k in sorted(done))
                    Experiment(config, min(done), kept, domain_sha256=sha).save(path)
                bar.update(1)
    return Experiment(config, seed, tuple(done[s] for s in seeds), time.perf_counter() - t0, sha)
