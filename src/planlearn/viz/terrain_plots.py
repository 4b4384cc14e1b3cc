"""Terrain figures (PNG): the height map with controllers' paths, the evaluation summary.

* :func:`plot_height_map` draws a step field from above (x along travel to the right, y left up, as in
  ``planlearn.terrain.world.stepfield``) with any number of paths — the instructor's, the tree's … — each a sequence
  of tracked poses ``(x, y[, yaw])``, its start, its end (○ success, × failure) and the goal line.
* :func:`evaluation_paths` reads every run's recorded path from an
  :class:`~planlearn.terrain.control.evaluation.Evaluation`; :func:`field_of` rebuilds a field from its recorded
  source (checking its terrain is what was driven); :func:`trace_paths` drives controllers on a field to get them.
* :func:`plot_evaluation` writes an evaluation's figures beside its JSON; :func:`plot_evaluation_summary` is its
  outcome per controller.
* Figure 2 (the feature regions) is :mod:`planlearn.viz.region_plot`; the learned tree is
  :mod:`planlearn.viz.tree_plots`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from planlearn.errors import InputError
from planlearn.terrain.control.controllers import Controller
from planlearn.terrain.control.evaluation import Evaluation, FieldResult
from planlearn.terrain.control.policies import NoPathError
from planlearn.terrain.world.rover import RoverConfig
from planlearn.terrain.world.stepfield import StepField, read_csv
from planlearn.viz.style import (
    controller_colours,
    controller_line,
    legend_below,
    new_figure,
    outcome_colours,
    save_figure,
)
from planlearn.viz.terrain_film import record_terrain_run

PathLike = np.ndarray | Sequence[Sequence[float]]


# ---- height map with paths ---------------------------------------------------------------------------------
def plot_height_map(
    field: StepField,
    out: str | Path,
    paths: Mapping[str, PathLike] | None = None,
    *,
    outcomes: Mapping[str, str] | None = None,
    goal_x_m: float | None = None,
    title: str | None = None,
) -> Path:
    """The field's post heights from above with each path drawn over it.

    ``paths`` maps a label to poses (n, 2 or 3): x, y and optionally yaw, m and rad; ``outcomes`` maps a label to
    ``"success"`` or a failure reason for the end marker and the legend. ``goal_x_m`` defaults to the default
    rover's goal line (``RoverConfig.goal_margin_m`` past the last row). Each controller has its colour of
    :mod:`planlearn.viz.style`; paths drawn first are drawn wider, so paths that coincide stay visible.
    """
    tracks = {k: np.asarray(v, dtype=float).reshape(len(v), -1) for k, v in (paths or {}).items() if len(v)}
    goal = field.length_m + RoverConfig().goal_margin_m if goal_x_m is None else goal_x_m
    half = field.width_m / 2
    xs = [0.0, goal + 0.1] + [float(v) for p in tracks.values() for v in p[:, 0] if np.isfinite(v)]
    x_lo, x_hi = min(xs) - 0.15, max(xs) + 0.15
    aspect = (half * 2 + 0.3) / (x_hi - x_lo)
    legend_rows = (len(tracks) + 1) // 2 + 1  # two columns under a title line
    fig, ax = new_figure(9, max(3.5, 7.2 * aspect + 1.1 + (0.22 * legend_rows + 0.3 if tracks else 0.0)))
    ax.set_facecolor("0.93")  # the floor around the field
    # heights_m.T with the origin at the lower left: x to the right, y up (column 0 is the robot's right, −y)
    im = ax.imshow(
        field.heights_m.T,
        origin="lower",
        extent=(0.0, field.length_m, -half, half),
        cmap="terrain",
        vmin=0.0,
        vmax=max(0.05, float(field.heights_m.max())),
        interpolation="nearest",
    )
    fig.colorbar(im, ax=ax, shrink=0.8, pad=0.02, label="post height (m)")
    ax.axvline(goal, color="k", ls="--", lw=1, alpha=0.7)
    ax.text(goal, half + 0.04, "goal", ha="center", va="bottom", fontsize=8)
    colours = controller_colours(tracks)
    for i, (label, pts) in enumerate(tracks.items()):
        _draw_path(ax, label, pts, (outcomes or {}).get(label), colours[label], 1.2 + 0.8 * (len(tracks) - 1 - i))
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(-half - 0.15, half + 0.15)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the course (m)")
    ax.set_ylabel("y, left + (m)")
    ax.set_title(title or f"Step field {field.rows} × {field.cols} posts, paths from above", fontsize=10)
    if tracks:
        legend_below(fig, ncols=min(2, len(tracks)), title="■ start   ○ reached the goal   × failed", title_fontsize=8)
    return save_figure(fig, out)


def _draw_path(ax: Any, label: str, pts: np.ndarray, result: str | None, colour: str, lw: float) -> None:
    """One path: its poses, heading ticks where yaw is known, a square at the start and ○ or × at the end."""
    shown = label if result is None else f"{label} ({result}, {len(pts) - 1} actions)"
    ax.plot(pts[:, 0], pts[:, 1], color=colour, ls=controller_line(label), lw=lw, marker=".", ms=5, label=shown)
    if pts.shape[1] >= 3:  # heading ticks at each pose: which way the rover faced
        ax.quiver(pts[:, 0], pts[:, 1], np.cos(pts[:, 2]), np.sin(pts[:, 2]), color=colour, width=0.003, scale=40,
                  alpha=0.6)  # fmt: skip
    ax.plot(*pts[0, :2], marker="s", color=colour, ms=6)
    ok = result is None or result == "success"
    ax.plot(*pts[-1, :2], marker="o" if ok else "X", color=colour, ms=8 if ok else 10, mfc="none" if ok else colour,
            mew=2)  # fmt: skip


@dataclass(frozen=True)
class TracedPaths:
    paths: dict[str, np.ndarray]
    outcomes: dict[str, str]


def trace_paths(field: StepField, controllers: Sequence[Controller], field_id: str = "",
                max_actions: int | None = None) -> TracedPaths:  # fmt: skip
    """Run each controller on the field (no video) and collect its poses (``plot field``)."""
    paths: dict[str, np.ndarray] = {}
    outcomes: dict[str, str] = {}
    for controller in controllers:
        try:
            run = record_terrain_run(controller, field, None, field_id=field_id, max_actions=max_actions)
        except NoPathError:
            outcomes[controller.name] = "no-path"
            continue
        paths[controller.name] = np.array([(p.x_m, p.y_m, p.yaw_rad) for p in run.poses])
        outcomes[controller.name] = "success" if run.outcome.success else run.outcome.status.value
    return TracedPaths(paths, outcomes)


def evaluation_paths(evaluation: Evaluation) -> dict[str, tuple[dict[str, np.ndarray], dict[str, str]]]:
    """field id → (controller → poses, controller → outcome) for every field of the evaluation."""
    out: dict[str, tuple[dict[str, np.ndarray], dict[str, str]]] = {}
    for f in evaluation.fields:
        paths = {name: np.asarray(run.path, dtype=float) for name, run in f.runs.items() if run.path}
        outcomes = {name: "success" if run.success else run.reason for name, run in f.runs.items() if run.path}
        if paths:
            out[f.field_id] = (paths, outcomes)
    return out


def field_of(result: FieldResult, base: str | Path | None = None, where: str = "evaluation JSON") -> StepField | None:
    """The field a result was driven on, rebuilt from its source (a CSV as given or relative to ``base``; None when
    it is not there), refused (``InputError`` naming ``where``) when its terrain is no longer what was driven."""
    source = result.source
    found = source.load() if source.path is None else None
    for candidate in () if source.path is None else (Path(source.path), Path(base or ".") / source.path):
        if candidate.is_file():
            found = read_csv(candidate, source.post_width_m)
            break
    if found is not None and result.field_sha256 and found.fingerprint() != result.field_sha256:
        why = "the generator or the CSV changed; its paths would be drawn on other terrain"
        raise InputError(where, f"field {result.field_id!r}: the terrain its source names now is not what was "
                                f"evaluated ({why})")  # fmt: skip
    return found


def plot_evaluation_summary(evaluation: Evaluation, out: str | Path) -> Path:
    """Per controller: successes and failures by reason, stacked, as fractions of the fields.

    Each controller's name is written in its colour (:mod:`planlearn.viz.style`, as its path on the height maps);
    each outcome has its own colour, the same in every summary.

    Args:
        evaluation: the evaluation.
        out: the PNG to write.

    Returns:
        The PNG written.
    """
    summary = evaluation.summary()
    names = list(summary)
    reasons = sorted({r for s in summary.values() for r in s.failures})
    colours = outcome_colours(["success", *reasons])
    fig, ax = new_figure(7, 0.6 * len(names) + 2.0)
    left = np.zeros(len(names))
    fields = np.array([max(1, s.fields) for s in summary.values()], dtype=float)
    parts = [("success", [s.successes for s in summary.values()])]
    parts += [(r, [s.failures.get(r, 0) for s in summary.values()]) for r in reasons]
    for label, counts in parts:
        frac = np.array(counts, dtype=float) / fields
        ax.barh(names, frac, left=left, color=colours[label], label=label, edgecolor="white")
        left += frac
    for i, s in enumerate(summary.values()):
        ax.text(1.01, i, f"{s.successes}/{s.fields}", va="center", fontsize=8)
    for tick, colour in zip(ax.get_yticklabels(), controller_colours(names).values(), strict=True):
        tick.set_color(colour)
        tick.set_fontweight("bold")
    ax.set_xlim(0, 1.12)
    ax.invert_yaxis()
    ax.set_xlabel("fraction of fields (successes / fields at the right)")
    ax.set_title("Closed-loop evaluation: outcome per controller", fontsize=10)
    legend_below(fig, ncols=min(4, len(parts)), fontsize=7)
    return save_figure(fig, out)


def plot_evaluation(evaluation: Evaluation, path: str | Path, max_fields: int = 4) -> list[Path]:
    """An evaluation's figures, named after ``path`` (its JSON, saved or not): ``out.json`` → ``out.summary.png``
    (each controller's outcomes) and ``out.<field>.map.png`` (the field from above with every controller's path) for
    the first ``max_fields`` fields (a field whose CSV is not there is skipped).

    Args:
        evaluation: the evaluation (:func:`~planlearn.terrain.control.evaluate.evaluate`, or ``Evaluation.load``).
        path: where its JSON is or would be; the figures go beside it.
        max_fields: height maps of at most this many fields.

    Returns:
        The figures written.
    """
    json_path = path
    base = Path(json_path)
    stem = base.with_suffix("")
    written = [plot_evaluation_summary(evaluation, stem.with_suffix(".summary.png"))]
    recorded = evaluation_paths(evaluation)
    for result in evaluation.fields[:max_fields]:
        fid = result.field_id
        field = field_of(result, base.parent, str(base))
        if field is None or fid not in recorded:
            continue
        paths, outcomes = recorded[fid]
        out = map_png_path(base, fid)
        written.append(plot_height_map(field, out, paths, outcomes=outcomes, title=f"{fid}: paths from above"))
    return written


def map_png_path(json_path: str | Path, field_id: str) -> Path:
    """Where ``plot_evaluation`` puts a field's map: ``out.json`` → ``out.<field>.map.png``."""
    base = Path(json_path)
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(field_id).stem if field_id.endswith(".csv") else field_id)
    return base.with_name(f"{base.stem}.{safe}.map.png")
