"""Gait figures from an experiment's JSON: learning curves and the trials-needed histogram."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows
import matplotlib.pyplot as plt

from planlearn.errors import InputError
from planlearn.io import validate_json

PAPER_TRIALS = {"min": 9, "max": 92, "mean": 42.0}

# What the figures read of `planlearn gait experiment --json` (the file has more; the rest is not looked at).
_NUMBER = {"type": "number", "description": "a number"}
EXPERIMENT_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["config", "attempts"],
    "properties": {
        "config": {
            "type": "object",
            "properties": {"target_m": _NUMBER},
            "description": "the experiment's configuration (an object)",
        },
        "attempts": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["seed", "success", "trials", "distances_m"],
                "properties": {
                    "seed": {"type": "integer", "description": "an integer"},
                    "success": {"type": "boolean", "description": "true or false"},
                    "trials": {"type": "integer", "minimum": 0, "description": "a non-negative integer"},
                    "distances_m": {"type": "array", "items": _NUMBER, "description": "an array of numbers"},
                },
                "description": "an attempt's record (an object)",
            },
            "description": "the attempts' records (an array)",
        },
    },
}


def plot_learning_curves(attempts: Sequence[Mapping[str, Any]], out: str | Path, target_m: float = 0.5) -> Path:
    """Distance per trial, one line per attempt, the target as a dashed line."""
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    for rec in attempts:
        d = rec["distances_m"]
        ax.plot(range(1, len(d) + 1), d, lw=1, marker=".", ms=3, alpha=0.8, label=f"seed {rec['seed']}")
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


def plot_trials_histogram(attempts: Sequence[Mapping[str, Any]], out: str | Path) -> Path:
    """Trials needed by the successful attempts, with the paper's range and mean marked."""
    trials = [r["trials"] for r in attempts if r["success"]]
    failed = sum(not r["success"] for r in attempts)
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


def write_experiment_plots(json_path: str | Path, result: Mapping[str, Any]) -> list[Path]:
    """The experiment's figures beside its JSON: ``out.json`` → ``out.curves.png``, ``out.trials.png``. Another
    kind of JSON, or one without what the figures read, is an ``InputError`` naming ``json_path``."""
    base = Path(json_path)
    if not isinstance(result, Mapping) or "config" not in result or "attempts" not in result:
        kind = 'expected "config" and "attempts", as `planlearn gait experiment --json` writes'
        raise InputError(base, f"not a gait experiment JSON ({kind})")
    validate_json(dict(result), EXPERIMENT_SCHEMA, base)
    stem = base.with_suffix("")
    attempts = result["attempts"]
    target = float(result["config"].get("target_m", 0.5))
    return [
        plot_learning_curves(attempts, stem.with_suffix(".curves.png"), target),
        plot_trials_histogram(attempts, stem.with_suffix(".trials.png")),
    ]
