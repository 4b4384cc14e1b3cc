"""The gait result a command reads: ``--init-from`` and ``gait video --from`` take an experiment file (its best
attempt, or a seed's), a robot run's state file or a ``gait learn --json`` record, each by its format (a file written
before formats were named, by what it holds)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from planlearn.errors import InputError
from planlearn.formats import FormatError
from planlearn.io import read_json

if TYPE_CHECKING:  # the readers load when a command reads a file, so `planlearn --help` stays quick
    from planlearn.gait.learning.attempt import Attempt
    from planlearn.gait.learning.config import GaitConfig


def best_attempt_of(path: str, seed: int | None = None) -> tuple[Attempt, GaitConfig | None]:
    """The attempt a gait JSON holds, and the configuration it records.

    Args:
        path: an experiment file, a robot run's state file or a ``gait learn --json`` record.
        seed: an experiment's attempt to take; None: its best (:func:`pick_attempt`).

    Returns:
        The attempt, and the file's configuration (None for a ``gait learn --json`` record, which records none).

    Raises:
        InputError: the file is none of those, or one of them with a mistake (the message says where).
    """
    from planlearn.gait.learning.attempt import Attempt
    from planlearn.gait.learning.experiment import Experiment
    from planlearn.hardware.run_state import RobotRunRecord

    obj = read_json(path, allow_nan=True)  # an experiment file may hold -Infinity (an attempt with no trial)
    fmt = obj.get("format") if isinstance(obj, dict) else None
    try:
        if fmt == Experiment.FORMAT or (fmt is None and isinstance(obj, dict) and "attempts" in obj):
            experiment = Experiment.from_json(obj)
            return pick_attempt(experiment.attempts, seed, path), experiment.config
        if fmt == RobotRunRecord.FORMAT:
            run = RobotRunRecord.from_json(obj)
            return run.attempt, run.config
        if fmt == Attempt.FORMAT or (fmt is None and isinstance(obj, dict) and "best_params" in obj):
            return Attempt.from_json(obj), None
    except (FormatError, KeyError, TypeError, ValueError) as exc:
        what = f"missing key {exc}" if isinstance(exc, KeyError) else str(exc)
        raise InputError(path, f"is not a readable gait result: {what}") from None
    raise InputError(path, "is neither a gait experiment JSON nor a `gait learn --json` record")


def init_params(path: str) -> tuple[tuple[str, float], ...]:
    """``--init-from``: the best parameters of a run.

    Args:
        path: a file :func:`best_attempt_of` reads.

    Returns:
        The best attempt's parameters by name (a ``GaitConfig.start``).

    Raises:
        InputError: the file has no parameters, or one that is not a finite number.
    """
    attempt, _ = best_attempt_of(path)
    if not attempt.best_params:
        raise InputError(path, "best_params: expected an object of parameter names and numbers (the run had none?)")
    for name, value in attempt.best_params.items():
        if not math.isfinite(value):
            raise InputError(path, f"best_params.{name}: expected a finite number, got {value!r}")
    return tuple(attempt.best_params.items())


def pick_attempt(attempts: Sequence[Attempt], seed: int | None, where: str) -> Attempt:
    """One attempt of an experiment.

    Args:
        attempts: the experiment's attempts.
        seed: the attempt to take; None: the best.
        where: the file, for errors.

    Returns:
        The attempt of ``seed``, or the best: a success in the fewest trials, else the longest walk.

    Raises:
        InputError: there are no attempts, or none of ``seed``.
    """
    from planlearn.gait.learning.attempt import best_attempt

    if not attempts:
        raise InputError(where, "holds no attempts")
    if seed is not None:
        for a in attempts:
            if a.seed == seed:
                return a
        raise InputError(where, f"has no attempt with seed {seed}; seeds: {[a.seed for a in attempts]}")
    return best_attempt(attempts)
