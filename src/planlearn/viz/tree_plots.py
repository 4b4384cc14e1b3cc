"""The learned tree as a figure (PNG), from ``planlearn.terrain.learning.trees``'s JSON model form.

:func:`plot_tree` draws tests in the internal nodes, the action and training weight at the leaves, and a subtree
that decides one action throughout as one leaf (as ``format_rules`` prints it); :func:`write_tree_plot` writes it
beside the model (or any JSON: ``x.json`` → ``x.tree.png``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows
import matplotlib.pyplot as plt
from matplotlib.patches import Rectangle

from planlearn.viz.style import legend_below, save_figure

if TYPE_CHECKING:
    from planlearn.terrain.learning.trees import TreeModel


@dataclass(frozen=True)
class _Box:
    x: float
    depth: int
    text: str
    leaf: bool
    label: str  # the node's action
    parent: int  # index into the box list, −1 at the root
    edge: str  # "≤" or ">" from the parent


def _leaf_classes(node: Mapping[str, Any]) -> set[str]:
    if "feature" not in node:
        return {str(node["class"])}
    return _leaf_classes(node["left"]) | _leaf_classes(node["right"])


def _short(feature: str) -> str:
    """``region_near_left.mean_height_m`` → ``near_left.mean_height_m``: the figure's boxes are narrow."""
    return feature.removeprefix("region_")


def _threshold(feature: str, v: float) -> str:
    return f"{v:.3f} ({math.degrees(v):.0f}°)" if feature.endswith("_rad") else f"{v:.3f}"


def _layout(tree: Mapping[str, Any], max_depth: int | None) -> list[_Box]:
    boxes: list[_Box] = []
    next_x = [0.0]

    def walk(node: Mapping[str, Any], depth: int, parent: int, edge: str) -> float:
        me = len(boxes)
        cut = max_depth is not None and depth >= max_depth
        if "feature" not in node or len(_leaf_classes(node)) == 1 or cut:
            x = next_x[0]
            next_x[0] += 1.0
            dist = node.get("distribution", {})
            total = sum(dist.values())
            share = dist.get(node["class"], 0.0) / total if total else 0.0
            more = "\n(subtree cut)" if cut and "feature" in node and len(_leaf_classes(node)) > 1 else ""
            text = f"{node['class']}\n{total:.0f} ex., {share:.0%}{more}"
            boxes.append(_Box(x, depth, text, True, str(node["class"]), parent, edge))
            return x
        feature = str(node["feature"])
        missing = " or ?" if node.get("missing") == "left" else ""
        text = f"{_short(feature)}\n≤ {_threshold(feature, float(node['threshold']))}{missing}"
        boxes.append(_Box(0.0, depth, text, False, str(node["class"]), parent, edge))
        xl = walk(node["left"], depth + 1, me, "yes")
        xr = walk(node["right"], depth + 1, me, "no")
        boxes[me] = _Box((xl + xr) / 2, depth, text, False, str(node["class"]), parent, edge)
        return boxes[me].x

    walk(tree, 0, -1, "")
    return boxes


def plot_tree(
    model: TreeModel | Mapping[str, Any] | str | Path,
    out: str | Path,
    max_depth: int | None = 5,
    where: str = "<model>",
) -> Path:
    """The decision tree as a figure (a model, its JSON form, or the JSON file). Internal nodes show their test —
    left is "yes" (``x <= threshold``), "or ?" marks the side missing values take; leaves show the action, the
    training examples and the share that agree. Deeper than ``max_depth`` a subtree is drawn as its majority leaf.
    A JSON form that is not a valid model is an ``InputError`` naming the file (``where`` for a mapping)."""
    from planlearn.io import read_json
    from planlearn.terrain.learning.trees import TreeModel, model_from_json, model_to_json

    if isinstance(model, TreeModel):
        obj: Mapping[str, Any] = model_to_json(model)
    else:
        obj = model if isinstance(model, Mapping) else read_json(model)
        where = where if isinstance(model, Mapping) else str(model)
        # validated as load_model would: the drawing below reads the nodes as they are (and recursively, which the
        # depth limit keeps within Python's stack)
        model_from_json(obj if isinstance(obj, dict) else dict(obj), where)
    boxes = _layout(obj["tree"], max_depth)
    classes = list(obj.get("classes") or sorted({b.label for b in boxes}))
    colours = {c: plt.get_cmap("tab10")(i % 10) for i, c in enumerate(classes)}
    leaves = sum(b.leaf for b in boxes)
    depth = max(b.depth for b in boxes)
    # about 1.45 in per leaf and 1.1 in per level keep two-line boxes apart; the cap keeps the PNG openable
    size = (min(60.0, max(6.0, 1.45 * leaves)), max(3.0, 1.1 * (depth + 1) + 1))
    fig, ax = plt.subplots(figsize=size, dpi=100, layout="constrained")
    for b in boxes:
        if b.parent >= 0:
            p = boxes[b.parent]
            ax.plot([p.x, b.x], [-p.depth, -b.depth], color="0.5", lw=0.8, zorder=1)
            ax.text(
                (p.x + b.x) / 2,
                -(p.depth + b.depth) / 2,
                b.edge,
                fontsize=6,
                color="0.35",
                ha="center",
                va="center",
                bbox={"fc": "white", "ec": "none", "pad": 0.5},
                zorder=2,
            )
    for b in boxes:
        face = (*colours[b.label][:3], 0.35) if b.leaf else "white"
        ax.text(
            b.x,
            -b.depth,
            b.text,
            ha="center",
            va="center",
            fontsize=6.5 if b.leaf else 6,
            zorder=3,
            bbox={"boxstyle": "round,pad=0.3", "fc": face, "ec": colours[b.label] if b.leaf else "0.3"},
        )
    ax.set_xlim(-0.7, max(0.7, leaves - 0.3))
    ax.set_ylim(-depth - 0.6, 0.6)
    ax.axis("off")
    learner = obj.get("learner", "?")
    ax.set_title(
        f"Learned situation–action tree ({learner}): {obj.get('leaves', leaves)} leaves, depth "
        f"{obj.get('depth', depth)}; drawn: {leaves} leaves"
        + (f", cut at depth {max_depth}" if max_depth is not None and depth >= max_depth else ""),
        fontsize=9,
    )
    handles = [Rectangle((0, 0), 1, 1, fc=(*colours[c][:3], 0.35), ec=colours[c]) for c in classes]
    legend_below(fig, handles, classes, ncols=min(8, len(classes)), fontsize=7, frameon=False)
    return save_figure(fig, out)


def write_tree_plot(model_path: str | Path, model: TreeModel | Mapping[str, Any] | None = None) -> Path:
    """``model.json`` → ``model.tree.png`` beside it."""
    stem = Path(model_path).with_suffix("")
    return plot_tree(model if model is not None else model_path, stem.with_suffix(".tree.png"))
