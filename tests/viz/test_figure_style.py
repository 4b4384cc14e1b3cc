"""Every figure reads the same way: its legend beside or below the data (never over it, never cut off), whole-number
ticks on the axes that count, and one colour per controller and per learner whatever else the figure shows."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.quiver import Quiver
from matplotlib.transforms import Bbox

from planlearn.gait.learning.attempt import Attempt
from planlearn.terrain.control.evaluation import Evaluation
from planlearn.terrain.world.stepfield import read_csv
from planlearn.viz import style
from planlearn.viz.gait_compare_plots import plot_comparison
from planlearn.viz.gait_plots import plot_learning_curves, plot_trials_histogram
from planlearn.viz.region_plot import plot_region_layout
from planlearn.viz.terrain_plots import plot_evaluation_summary, plot_height_map
from planlearn.viz.tree_plots import plot_tree

DATA = Path(__file__).resolve().parents[1] / "data" / "fields"
CONTROLLERS = ["tree", "instructor", "envisage", "always-forward", "random"]


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[Figure]]:
    """The figures the plot functions draw, kept open (they are saved, so drawn, before ``plt.close``)."""
    kept: list[Figure] = []
    close = plt.close
    monkeypatch.setattr(plt, "close", kept.append)
    yield kept
    for fig in kept:
        close(fig)


def _one(drawn: list[Figure], draw: Callable[[], object]) -> Figure:
    draw()
    assert len(drawn) == 1, "one figure per call"
    return drawn.pop()


def _attempt(seed: int, learner: str | None, trials: int, success: bool = True) -> Attempt:
    distances = tuple(np.linspace(0.01, 0.55 if success else 0.3, trials))
    return Attempt(seed=seed, success=success, trials=trials, best_distance_m=max(distances), best_params={},
                   distances_m=distances, mass_scale=1.0, friction_scale=1.0, wall_time_s=1.0,
                   learner=learner)  # fmt: skip


def _evaluation(evaluation_json: Callable[[str], dict[str, Any]], names: list[str]) -> Evaluation:
    """The fixture's evaluation with each of ``names`` driving (the paths of its two runs, in turn)."""
    record = evaluation_json(str(DATA / "random_seed0.csv"))
    runs = list(record["fields"][0]["controllers"].values())
    record["controllers"] = names
    record["fields"][0]["controllers"] = {n: runs[i % len(runs)] for i, n in enumerate(names)}
    del record["summary"]
    return Evaluation.from_json(record)


def _figures(tmp_path: Path, evaluation_json: Callable[[str], dict[str, Any]], small_tree: Any
             ) -> dict[str, Callable[[], object]]:  # fmt: skip
    field = read_csv(DATA / "random_seed0.csv")
    paths = {n: [(-0.6, 0.1 * i - 0.2, 0.0), (0.5, 0.1 * i, 0.1), (1.5, 0.0, 0.0)] for i, n in enumerate(CONTROLLERS)}
    attempts = [_attempt(s, "tpe", 5 + 7 * s) for s in range(6)] + [_attempt(9, "tpe", 40, success=False)]
    cells = {"tpe/constrained": attempts, "hill-climb/box": [_attempt(0, "hill-climb", 12)]}
    out = tmp_path / "f.png"
    return {
        "height map": lambda: plot_height_map(field, out, paths, outcomes=dict.fromkeys(CONTROLLERS, "success")),
        "summary": lambda: plot_evaluation_summary(_evaluation(evaluation_json, CONTROLLERS), out),
        "learning curves": lambda: plot_learning_curves(attempts, out),
        "trials histogram": lambda: plot_trials_histogram(attempts, out),
        "comparison": lambda: plot_comparison(cells, 40, out, "title"),
        "tree": lambda: plot_tree(small_tree, out),
        "regions": lambda: plot_region_layout(out),
    }


def _data_boxes(fig: Figure) -> list[tuple[str, Bbox]]:
    """The window extent of every axes and of every artist drawn in one (lines, bars, images, texts, …)."""
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    boxes = []
    for ax in fig.axes:
        if ax.axison:
            boxes.append((f"axes {ax.get_label() or ax.get_title()!r}", ax.get_window_extent(renderer)))
        for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.images, *ax.texts]:
            if isinstance(artist, Quiver):  # its own extent is not in pixels: the arrows' feet are
                box = Bbox.null()
                box.update_from_data_xy(artist.get_offset_transform().transform(artist.get_offsets()))
            else:
                box = artist.get_window_extent(renderer)
            if artist.get_visible() and box.width > 0 and box.height > 0 and np.isfinite(box.bounds).all():
                boxes.append((repr(artist), box))
    return boxes


@pytest.mark.parametrize(
    "name", ["height map", "summary", "learning curves", "trials histogram", "comparison", "tree", "regions"]
)
def test_no_legend_lies_over_the_data(tmp_path: Path, drawn: list[Figure], evaluation_json, small_tree,
                                      name: str) -> None:  # fmt: skip
    fig = _one(drawn, _figures(tmp_path, evaluation_json, small_tree)[name])
    legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends, f"the {name} figure has a legend"
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for legend in legends:
        box = legend.get_window_extent(renderer)
        inside = fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1 and fig.bbox.y0 <= box.y0 and box.y1 <= fig.bbox.y1
        assert inside, f"the {name} figure's legend is cut off"
        over = [what for what, data in _data_boxes(fig) if box.overlaps(data)]
        assert not over, f"the {name} figure's legend lies over {over[:3]}"


def _whole(values: np.ndarray) -> bool:
    return bool(np.allclose(values, np.round(values)))


def test_axes_that_count_have_whole_number_ticks(tmp_path: Path, drawn: list[Figure], evaluation_json,
                                                 small_tree) -> None:  # fmt: skip
    figures = _figures(tmp_path, evaluation_json, small_tree)
    curves = _one(drawn, figures["learning curves"]).axes[0]
    hist = _one(drawn, figures["trials histogram"]).axes[0]
    left, right = _one(drawn, figures["comparison"]).axes[:2]
    for what, axis in [("trial", curves.xaxis), ("trials", hist.xaxis), ("attempts", hist.yaxis),
                       ("trials to success", left.xaxis), ("trials", right.xaxis)]:  # fmt: skip
        lo, hi = sorted(axis.get_view_interval())
        ticks = np.array([t for t in axis.get_majorticklocs() if lo <= t <= hi])
        assert len(ticks) >= 2 and _whole(ticks), (what, ticks)
        labels = [t.get_text().replace("−", "-") for t in axis.get_ticklabels() if t.get_text()]
        assert all(label.lstrip("-").isdigit() for label in labels), (what, labels)


def _line_colours(fig: Figure) -> dict[str, tuple[float, ...]]:
    """Each labelled line's colour, by the label's first word (the controller's or the learner's name)."""
    return {str(line.get_label()).split(" ")[0].rstrip(","): to_rgba(line.get_color())
            for ax in fig.axes for line in ax.lines if not str(line.get_label()).startswith("_")}  # fmt: skip


def test_a_controller_has_one_colour_in_every_figure(tmp_path: Path, drawn: list[Figure], evaluation_json) -> None:
    field = read_csv(DATA / "random_seed0.csv")
    path = [(-0.6, 0.0, 0.0), (0.5, 0.1, 0.1)]
    first = ["envisage", "my-rover", "instructor"]
    second = ["random", "instructor", "someone-else", "tree", "my-rover", "envisage"]

    def height_map(names: list[str]) -> dict[str, tuple[float, ...]]:
        paths = dict.fromkeys(names, path)
        return _line_colours(_one(drawn, lambda: plot_height_map(field, tmp_path / "m.png", paths)))

    maps = [height_map(first), height_map(second)]
    for name in first:
        assert maps[0][name] == maps[1][name], name
    assert maps[0]["envisage"] != maps[0]["instructor"]  # they were both blue once
    assert len(set(maps[1].values())) == len(second), "each controller of a figure its own colour"
    summary = _one(drawn, lambda: plot_evaluation_summary(_evaluation(evaluation_json, second), tmp_path / "s.png"))
    names = {t.get_text(): to_rgba(t.get_color()) for t in summary.axes[0].get_yticklabels()}
    assert all(names[n] == maps[1][n] for n in second), "the summary names each controller in its path's colour"


def test_a_learner_has_one_colour_in_every_figure(tmp_path: Path, drawn: list[Figure]) -> None:
    mine = [_attempt(0, "tpe", 8), _attempt(1, "my-learner", 9), _attempt(2, "cma-es", 11)]
    curves = _line_colours(_one(drawn, lambda: plot_learning_curves(mine, tmp_path / "c.png")))
    cells = {"cma-es/box": [mine[2]], "tpe/constrained": [mine[0]], "my-learner/constrained": [mine[1]]}
    compare = _one(drawn, lambda: plot_comparison(cells, 12, tmp_path / "x.png"))
    steps = {str(line.get_label()).split("/")[0]: to_rgba(line.get_color()) for line in compare.axes[1].lines}
    hist = _one(drawn, lambda: plot_trials_histogram(mine, tmp_path / "h.png"))
    legend = hist.legends[0]
    bars = {t.get_text().split(" ")[0]: to_rgba(h.get_facecolor()) for h, t in
            zip(legend.legend_handles, legend.get_texts(), strict=True) if isinstance(h, Rectangle)}  # fmt: skip
    for learner in ("tpe", "my-learner", "cma-es"):
        assert np.allclose(curves[learner], steps[learner]), learner
        assert np.allclose(bars[learner][:3], curves[learner][:3]), learner
    assert len({curves[n] for n in ("tpe", "my-learner", "cma-es")}) == 3


def test_palettes_are_by_name_never_by_position() -> None:
    builtins = style.controller_colours(CONTROLLERS)
    assert len(set(builtins.values())) == len(CONTROLLERS)
    assert set(builtins.values()).isdisjoint(style.CONTROLLER_CYCLE), "another controller never looks like one"
    alone = style.controller_colours(["user-controller"])["user-controller"]
    crowd = style.controller_colours(["tree", "zeta", "user-controller", "instructor"])
    assert crowd["user-controller"] == alone and crowd["tree"] == builtins["tree"]
    many = [f"mine-{i}" for i in range(len(style.CONTROLLER_CYCLE))]
    assert len(set(style.controller_colours(many).values())) == len(many), "clashing hashes told apart"
    learners = style.learner_colours(["hill-climb", "random", "cma-es", "tpe", "tpe-centred", "gp", None])
    assert len(set(learners.values())) == 7 and style.UNRECORDED_LEARNER in learners
    assert style.outcome_colours(["stuck"])["stuck"] == style.outcome_colours(["success", "flipped", "stuck"])["stuck"]
