"""One look for every figure: a colour per controller, per learner and per run outcome; legends beside or below
the axes, never over the data; whole-number ticks on the axes that count; and the one way a figure is saved.

Colours are by name, never by position, so a controller (or a learner) has the same colour in every figure:
the built-ins have theirs fixed here, and any other name (a user's controller, a learner registered later) takes
one of a fixed cycle of colours none of the built-ins use, chosen by a hash of the name (CRC-32, the same in every
process). Two other names in one figure that hash alike are told apart there: the later of them (by name) takes
the next free colour of the cycle.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows
import matplotlib.pyplot as plt
from matplotlib.axis import Axis
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.ticker import MaxNLocator

# The terrain controllers (planlearn.terrain.control.controllers' registry): colour, line style, marker.
CONTROLLER_COLOURS: Mapping[str, str] = {
    "tree": "tab:red",
    "instructor": "tab:blue",
    "envisage": "tab:orange",
    "always-forward": "0.3",
    "random": "tab:purple",
}
CONTROLLER_LINES: Mapping[str, str] = {"tree": "--", "always-forward": ":", "random": "-."}
CONTROLLER_CYCLE = ("tab:green", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "navy", "darkgoldenrod", "teal")

# The gait learners (planlearn.gait.learning.optimizers' registry).
LEARNER_COLOURS: Mapping[str, str] = {
    "hill-climb": "tab:blue",
    "random": "tab:brown",
    "cma-es": "tab:green",
    "tpe": "tab:orange",
    "tpe-centred": "tab:red",
    "gp": "tab:purple",
}
LEARNER_CYCLE = ("tab:pink", "tab:olive", "tab:cyan", "navy", "darkgoldenrod", "teal")
UNRECORDED_LEARNER = "learner not recorded"  # an attempt's record from before records named their learner
UNRECORDED_COLOUR = "0.5"

# How a terrain run ended (planlearn.terrain.world.rover.Status, and the instructor's "no-path"): the summary's bars.
OUTCOME_COLOURS: Mapping[str, str] = {
    "success": "tab:green",
    "stuck": "#fc8d62",
    "flipped": "#8da0cb",
    "left-field": "#e78ac3",
    "timeout": "#e5c494",
    "physics": "#ffd92f",
    "no-path": "#b3b3b3",
}
OUTCOME_CYCLE = ("#66c2a5", "#a6d854", "#d9a0a0", "#9fc5e8")


def _palette(names: Iterable[str], fixed: Mapping[str, str], cycle: Sequence[str]) -> dict[str, str]:
    """Each name's colour: its fixed one, else the cycle's colour its hash picks (the next free one on a clash)."""
    names = list(dict.fromkeys(names))
    colours = {n: fixed[n] for n in names if n in fixed}
    taken: set[str] = set()
    for name in sorted(n for n in names if n not in fixed):
        start = zlib.crc32(name.encode("utf-8", "backslashreplace")) % len(cycle)
        free = [cycle[(start + k) % len(cycle)] for k in range(len(cycle))]
        colours[name] = next((c for c in free if c not in taken), free[0])
        taken.add(colours[name])
    return {n: colours[n] for n in names}


def controller_colours(names: Iterable[str]) -> dict[str, str]:
    """The colour of each controller of a figure, by name (the same in every figure)."""
    return _palette(names, CONTROLLER_COLOURS, CONTROLLER_CYCLE)


def controller_line(name: str) -> str:
    """A controller's line style: dashed, dotted or dash-dotted for the built-ins that share a path, else solid."""
    return CONTROLLER_LINES.get(name, "-")


def learner_name(learner: str | None) -> str:
    """The name a figure gives a learner (an attempt's record before records named it says so)."""
    return UNRECORDED_LEARNER if learner is None else learner


def learner_colours(names: Iterable[str | None]) -> dict[str, str]:
    """The colour of each learner of a figure, by name (:func:`learner_name`; the same in every figure)."""
    fixed = {**LEARNER_COLOURS, UNRECORDED_LEARNER: UNRECORDED_COLOUR}
    return _palette((learner_name(n) for n in names), fixed, LEARNER_CYCLE)


def outcome_colours(outcomes: Iterable[str]) -> dict[str, str]:
    """The colour of each way a run ended (``success``, ``stuck``, … ``no-path``), by name."""
    return _palette(outcomes, OUTCOME_COLOURS, OUTCOME_CYCLE)


def new_figure(width_in: float, height_in: float, ncols: int = 1, **kwargs: Any) -> tuple[Figure, Any]:
    """A figure in constrained layout (which keeps room for a legend outside the axes) and its axes."""
    return plt.subplots(1, ncols, figsize=(width_in, height_in), dpi=110, layout="constrained", **kwargs)


def legend_beside(fig: Figure, handles: Sequence[Any] | None = None, labels: Sequence[str] | None = None,
                  **kwargs: Any) -> Legend:  # fmt: skip
    """The figure's legend to the right of its axes (every labelled artist, or ``handles`` and ``labels``)."""
    kwargs = {"fontsize": 8, "loc": "outside right upper", **kwargs}
    return fig.legend(*(() if handles is None else (handles, labels)), **kwargs)


def legend_below(fig: Figure, handles: Sequence[Any] | None = None, labels: Sequence[str] | None = None,
                 ncols: int = 2, **kwargs: Any) -> Legend:  # fmt: skip
    """The figure's legend under its axes, in ``ncols`` columns."""
    return legend_beside(fig, handles, labels, loc="outside lower center", ncols=ncols, **kwargs)


def whole_numbers(*axes: Axis) -> None:
    """Ticks at whole numbers only, on axes that count (trials, attempts, fields, actions)."""
    for axis in axes:
        axis.set_major_locator(MaxNLocator(integer=True))


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Write the figure (its directory made if need be) and close it."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out
