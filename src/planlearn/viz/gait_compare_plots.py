"""The figure of ``gait compare``: trials-to-success distributions and success-vs-trials curves, one per cell."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from planlearn.errors import InputError
from planlearn.formats import FormatError, JsonObject
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.comparison import Comparison
from planlearn.viz.style import learner_colours, legend_beside, new_figure, save_figure, whole_numbers

_STYLES = ("-", "--", ":", "-.")


def success_curve(attempts: Sequence[Attempt], max_trials: int) -> np.ndarray:
    """How many of some attempts had succeeded within t trials.

    Args:
        attempts: the attempts.
        max_trials: their budget.

    Returns:
        The fraction of attempts that had succeeded by trial t, for t = 1 … max_trials.
    """
    if not attempts:
        return np.zeros(max_trials)
    t = np.arange(1, max_trials + 1)
    won = np.array([a.trials for a in attempts if a.success], dtype=float)
    return (won[None, :] <= t[:, None]).sum(axis=1) / len(attempts)


def plot_comparison(cells: Mapping[str, Sequence[Attempt]], max_trials: int, out: str | Path, title: str = "") -> Path:
    """Left: each cell's trials to success (a dot per successful attempt, the median marked, failures counted
    beside the label). Right: the share of attempts that succeeded within t trials, per cell (colour by optimiser,
    the learner's colour of :mod:`planlearn.viz.style`; line style by space), the legend beside it.

    Args:
        cells: each cell's attempts, by the cell's name (``"tpe/constrained"``).
        max_trials: the attempts' trial budget.
        out: the PNG file to write.
        title: the figure's title.

    Returns:
        ``out``.
    """
    names = list(cells)
    optimizers = list(dict.fromkeys(c.split("/", 1)[0] for c in names))
    spaces = list(dict.fromkeys(c.split("/", 1)[-1] for c in names))
    colours = learner_colours(optimizers)
    fig, (left, right) = new_figure(14, max(4.5, 0.35 * len(names) + 2), ncols=2)
    rng = np.random.default_rng(0)  # the dots' vertical jitter only, so a figure is the same every time
    for row, cell in enumerate(names):
        recs = cells[cell]
        optimizer, space = cell.split("/", 1)
        won = [a.trials for a in recs if a.success]
        colour = colours[optimizer]
        left.scatter(won, row + rng.uniform(-0.15, 0.15, len(won)), s=14, color=colour, alpha=0.8)
        if won:
            left.plot([np.median(won)] * 2, [row - 0.3, row + 0.3], color="k", lw=2)
        style = _STYLES[spaces.index(space) % len(_STYLES)]
        curve = success_curve(recs, max_trials)
        right.step(np.arange(1, max_trials + 1), curve, where="post", color=colour, ls=style, label=cell)
    labels = [f"{c}  ({sum(not a.success for a in cells[c])} failed)" for c in names]
    left.set_yticks(range(len(names)), labels, fontsize=8)
    left.invert_yaxis()
    left.set_xlim(0, max_trials * 1.02)
    left.set_xlabel("trials to success (black: median)")
    left.set_title("Trials to success, per attempt")
    right.set_xlim(1, max_trials)
    right.set_ylim(0, 1.02)
    right.set_xlabel("trials")
    right.set_ylabel("attempts succeeded (share)")
    right.set_title("Success within t trials")
    whole_numbers(left.xaxis, right.xaxis)
    if names:
        legend_beside(fig, fontsize=7, title="optimiser/space", title_fontsize=7)
    if title:
        fig.suptitle(title)
    return save_figure(fig, out)


def write_comparison_plot(json_path: str | Path, result: Comparison | JsonObject) -> Path:
    """The comparison's figure beside its JSON: ``out.json`` → ``out.compare.png``.

    Args:
        json_path: the comparison's file (the figure is named after it).
        result: the comparison, or the JSON object of its file.

    Returns:
        The figure written.

    Raises:
        InputError: ``result`` is a JSON object that is not a comparison's (naming ``json_path``).
    """
    base = Path(json_path)
    if not isinstance(result, Comparison):
        try:
            result = Comparison.from_json(result)
        except (FormatError, KeyError, TypeError, ValueError) as exc:
            raise InputError(base, f"not a gait comparison ({exc}; as `gait compare --json` writes)") from None
    cells = {cell: [r.attempt for r in records] for cell, records in result.cells.items()}
    seed, attempts = ("?" if v is None else v for v in (result.seed, result.attempts))
    title = f"{attempts} attempts per cell from seed {seed}"
    return plot_comparison(cells, result.max_trials, base.with_suffix(".compare.png"), title)
