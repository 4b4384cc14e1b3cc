"""Gait figures from an experiment's JSON: learning curves and the trials-needed histogram, each learner in its colour
of :mod:`planlearn.viz.style`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from planlearn.errors import InputError
from planlearn.formats import FormatError, JsonObject
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.experiment import Experiment
from planlearn.viz.style import learner_colours, learner_name, legend_beside, new_figure, save_figure, whole_numbers

PAPER_TRIALS = {"min": 9, "max": 92, "mean": 42.0}


def plot_learning_curves(attempts: Sequence[Attempt], out: str | Path, target_m: float = 0.5) -> Path:
    """Distance per trial, one line per attempt in its learner's colour (lighter for later seeds), the target as a
    dashed line; the legend beside the axes names each attempt (up to 16 of them) or each learner.

    Args:
        attempts: the attempts.
        out: the PNG file to write.
        target_m: the trials' target distance.

    Returns:
        ``out``.
    """
    fig, ax = new_figure(8.5, 4.5)
    colours = learner_colours(a.learner for a in attempts)
    by_learner = {name: [a for a in attempts if learner_name(a.learner) == name] for name in colours}
    for name, group in by_learner.items():
        for k, a in enumerate(group):
            d = a.distances_m
            shade = _shade(colours[name], k / max(1, len(group) - 1) if len(group) > 1 else 0.0)
            label = f"{name}, seed {a.seed}" if len(attempts) <= 16 else (name if k == 0 else None)
            ax.plot(range(1, len(d) + 1), d, lw=1, marker=".", ms=3, alpha=0.85, color=shade, label=label)
    ax.axhline(target_m, color="k", ls="--", lw=1, label=f"target {target_m:g} m")
    ax.set_xlabel("trial")
    ax.set_ylabel("distance walked before falling (m)")
    ax.set_title("Gait learning: each attempt's trials")
    whole_numbers(ax.xaxis)
    entries = 1 + (len(attempts) if len(attempts) <= 16 else len(colours))
    legend_beside(fig, fontsize=7, ncols=2 if entries > 9 else 1)
    return save_figure(fig, out)


def _shade(colour: str, lightness: float) -> tuple[float, float, float]:
    """``colour`` mixed with white by ``lightness`` × 55%: the attempts of one learner told apart."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    mix = 0.55 * lightness
    return (r + (1 - r) * mix, g + (1 - g) * mix, b + (1 - b) * mix)


def plot_trials_histogram(attempts: Sequence[Attempt], out: str | Path) -> Path:
    """Trials needed by the successful attempts (stacked by learner, in its colour), with the paper's range and
    mean marked.

    Args:
        attempts: the attempts.
        out: the PNG file to write.

    Returns:
        ``out``.
    """
    won = [a for a in attempts if a.success]
    failed = sum(not a.success for a in attempts)
    colours = learner_colours(a.learner for a in won)
    fig, ax = new_figure(7, 4)
    if won:
        groups = {n: [a.trials for a in won if learner_name(a.learner) == n] for n in colours}
        bins = _whole_bins([a.trials for a in won], min(15, max(3, len(won))))
        ax.hist(list(groups.values()), bins=bins, stacked=True, color=list(colours.values()), alpha=0.85,
                label=[f"{n} ({len(t)})" for n, t in groups.items()])  # fmt: skip
    ax.axvspan(PAPER_TRIALS["min"], PAPER_TRIALS["max"], color="0.5", alpha=0.15, label="paper: 9–92")
    ax.axvline(PAPER_TRIALS["mean"], color="0.25", ls="--", lw=1.5, label="paper mean 42")
    ax.set_xlabel("trials to walk 50 cm")
    ax.set_ylabel("attempts")
    ax.set_title(f"Trials needed ({len(won)} successes, {failed} failures)")
    whole_numbers(ax.xaxis, ax.yaxis)
    legend_beside(fig)
    return save_figure(fig, out)


def _whole_bins(values: Sequence[int], most: int) -> np.ndarray:
    """At most ``most`` bins of a whole number of trials each, their edges halfway between whole numbers."""
    lo, hi = min(values), max(values)
    width = max(1, math.ceil((hi - lo + 1) / most))
    return lo - 0.5 + width * np.arange(math.ceil((hi - lo + 1) / width) + 1)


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
