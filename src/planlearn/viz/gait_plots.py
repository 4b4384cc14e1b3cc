"""Gait figures from an experiment's JSON: learning curves and the trials-needed histogram."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows
import matplotlib.pyplot as plt

from planlearn.errors import InputError
from planlearn.formats import FormatError, JsonObject
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.experiment import Experiment

PAPER_TRIALS = {"min": 9, "max": 92, "mean": 42.0}


def plot_learning_curves(attempts: Sequence[Attempt], out: str | Path, target_m: float = 0.5) -> Path:
    """Distance per trial, one line per attempt, the target as a dashed line.

    Args:
        attempts: the attempts.
        out: the PNG file to write.
        target_m: the trials' target distance.

    Returns:
        ``out``.
    """
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    for a in attempts:
        d = a.distances_m
        ax.plot(range(1, len(d) + 1), d, lw=1, marker=".", ms=3, alpha=0.8, label=f"seed {a.seed}")
    ax.axhline(target_m, color="k", ls="--", lw=1, label=f"target {target_m:g} m")
    ax.set_xlabel("trial")
    ax.set_ylabel("distance walked before falling (m)")
    ax.set_title("Gait learning: each attempt's trials")
    if len(attempts) <= 16:
        ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out


def plot_trials_histogram(attempts: Sequence[Attempt], out: str | Path) -> Path:
    """Trials needed by the successful attempts, with the paper's range and mean marked.

    Args:
        attempts: the attempts.
        out: the PNG file to write.

    Returns:
        ``out``.
    """
    trials = [a.trials for a in attempts if a.success]
    failed = sum(not a.success for a in attempts)
    fig, ax = plt.subplots(figsize=(6, 4), dpi=110)
    if trials:
        ax.hist(trials, bins=min(15, max(3, len(trials))), color="tab:blue", alpha=0.8, label="this run")
    ax.axvspan(PAPER_TRIALS["min"], PAPER_TRIALS["max"], color="tab:orange", alpha=0.15, label="paper: 9–92")
    ax.axvline(PAPER_TRIALS["mean"], color="tab:orange", lw=2, label="paper mean 42")
    ax.set_xlabel("trials to walk 50 cm")
    ax.set_ylabel("attempts")
    ax.set_title(f"Trials needed ({len(trials)} successes, {failed} failures)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out


def write_experiment_plots(json_path: str | Path, result: Experiment | JsonObject) -> list[Path]:
    """The experiment's figures beside its JSON: ``out.json`` → ``out.curves.png``, ``out.trials.png``.

    Args:
        json_path: the experiment's file (the figures are named after it).
        result: the experiment, or the JSON object of its file.

    Returns:
        The figures written.

    Raises:
        InputError: ``result`` is a JSON object that is not an experiment's (naming ``json_path`` and what is wrong).
    """
    base = Path(json_path)
    if not isinstance(result, Experiment):
        result = _experiment(result, base)
    stem = base.with_suffix("")
    return [
        plot_learning_curves(result.attempts, stem.with_suffix(".curves.png"), result.config.target_m),
        plot_trials_histogram(result.attempts, stem.with_suffix(".trials.png")),
    ]


def _experiment(obj: object, base: Path) -> Experiment:
    if not isinstance(obj, Mapping) or "config" not in obj or "attempts" not in obj:
        kind = 'expected "config" and "attempts", as `planlearn gait experiment --json` writes'
        raise InputError(base, f"not a gait experiment JSON ({kind})")
    try:
        return Experiment.from_json(obj)
    except (FormatError, KeyError, TypeError, ValueError) as exc:
        raise InputError(base, f"not a gait experiment JSON: {exc}") from None
