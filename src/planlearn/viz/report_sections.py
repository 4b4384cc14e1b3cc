"""Which kind of result a file of the run holds (recognised by its format, or by what its reader reads, never by
its name), and the report's gait sections: experiments and attempts. The terrain sections are
:mod:`planlearn.viz.report_terrain`.

Every value read from a file reaches the page through :func:`planlearn.viz.html.esc` or a helper of that module
that calls it; a file of the right kind but the wrong shape raises one of ``planlearn.viz.html.CONTENT_ERRORS``,
which the report turns into a note.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from planlearn.formats import FormatError, JsonValue
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.experiment import PAPER, PAPER_NAME, Experiment
from planlearn.terrain.control.evaluation import FORMAT as EVAL_FORMAT
from planlearn.terrain.learning.trees import FORMAT as TREE_FORMAT
from planlearn.viz.gait_plots import plot_learning_curves, plot_trials_histogram
from planlearn.viz.html import ReportRun, clip, esc, num, outcome_cell, table


def kind_of(obj: Any) -> str:
    if not isinstance(obj, dict):
        return "other"
    if obj.get("format") == EVAL_FORMAT:
        return "evaluation"
    if obj.get("format") == TREE_FORMAT:
        return "tree"
    return _gait_kind(obj) or "other"


def _gait_kind(obj: Mapping[str, JsonValue]) -> str | None:
    """A gait experiment or attempt by its format; a file without one (written before formats were named) by what
    the experiment's or the attempt's loader reads; another gait format that holds an attempt's record (a robot
    run's state file) as an attempt."""
    fmt = obj.get("format")
    if fmt == Experiment.FORMAT:
        return "gait-experiment"
    if fmt == Attempt.FORMAT:
        return "gait-attempt"
    readers: dict[str, Callable[[Any], object]] = {"gait-experiment": Experiment.from_json} if fmt is None else {}
    if fmt is None or (isinstance(fmt, str) and fmt.startswith("planlearn.gait.")):
        readers["gait-attempt"] = Attempt.from_record
    for kind, read in readers.items():
        try:
            read(obj)
        except (FormatError, TypeError, ValueError, RecursionError):
            continue
        return kind
    return None


_ATTEMPT_HEADER = ["seed", "learner", "outcome", "trials", "best distance (m)", "mass scale", "friction scale",
                   "restarts", "wall (s)"]  # fmt: skip


def gait_experiment(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> str:
    """An experiment file: its row beside the paper's (named by its learner), its settings, each attempt and its
    learner, the figures."""
    experiment = Experiment.from_json(obj)
    cfg, attempts = experiment.config, experiment.attempts
    kind = "plan-constrained" if cfg.constrained else "unconstrained ablation"
    keys = ("attempts", "successes", "min", "max", "mean", "median")
    parts = [
        f"<h3>{esc(run.rel(path))}: gait experiment ({esc(clip(cfg.optimizer, 200))}, {kind})</h3>",
        table(
            ["", *keys],
            [
                [experiment.name(), *(getattr(experiment.summary(), k) for k in keys)],
                [PAPER_NAME, *(getattr(PAPER, k) for k in keys)],
            ],
            digits=1,
        ),
        '<p class="muted">Trials statistics are over the successful attempts, as the paper reports them. '
        f"Learner {esc(clip(cfg.optimizer))}; target {esc(f'{cfg.target_m:g}')} m; trial budget "
        f"{num(cfg.hill.max_trials)}; "
        f"time limit {num(cfg.time_limit_s, 0)} s per trial.</p>",
    ]
    rows = [
        [
            a.seed,
            a.learner or cfg.optimizer,
            outcome_cell(a.success, "success" if a.success else "failure"),
            a.trials,
            a.best_distance_m,
            a.mass_scale,
            a.friction_scale,
            a.restarts,
            a.wall_time_s,
        ]
        for a in attempts
    ]
    parts.append(table(_ATTEMPT_HEADER, rows, left=2))
    for suffix, draw, caption in (
        (".curves.png", lambda out: plot_learning_curves(attempts, out, cfg.target_m), "distance per trial"),
        (".trials.png", lambda out: plot_trials_histogram(attempts, out), "trials needed"),
    ):
        png = run.beside(path, suffix)
        parts.append(run.file_figure(png, caption) if png else run.drawn_figure(draw, caption))
    return "\n".join(parts)


def gait_attempt(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> str:
    """An attempt's record (``gait learn --json``, or a robot run's state file): its outcome, curve, parameters."""
    attempt = Attempt.from_record(obj)
    verdict = "reached the target" if attempt.success else "did not reach the target"
    parts = [
        f"<h3>{esc(run.rel(path))}: gait learning attempt, seed {esc(clip(attempt.seed))}</h3>",
        f"<p>{verdict} after {num(attempt.trials)} trials; best distance {num(attempt.best_distance_m)} m; learner "
        f"{esc(clip(attempt.learner)) if attempt.learner else '(not recorded)'}.</p>",
        run.drawn_figure(lambda out: plot_learning_curves([attempt], out), "distance per trial"),
        "<details><summary>learned parameters</summary>",
        table(["parameter", "value"], [[k, v] for k, v in attempt.best_params.items()], digits=4),
        "</details>",
    ]
    return "\n".join(parts)
