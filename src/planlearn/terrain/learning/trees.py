"""The situation-action rules (§2.1): a decision tree from the instructor's examples, saved as plain JSON.

Two learners, one model form (``TreeModel``, a binary tree of ``feature <= threshold`` tests):

* ``sklearn`` (default): ``DecisionTreeClassifier`` with the entropy criterion (C4.5's information gain) and
  C4.5-like pruning through ``min_samples_leaf`` (J48's ``-M``) and cost-complexity pruning ``ccp_alpha``.
  Missing values (NaN) are handled natively: each split learns which side the missing go to (the side that gains
  most; with no missing values at that node in training, the side with more samples).
* ``j48``: Weka's real J48 (C4.5 revision 8) through ``python-weka-wrapper3`` (optional extra ``weka``, needs a
  JDK). J48's textual tree is parsed (``parse_j48``) into the same form. J48 splits missing values fractionally
  across both branches; in the JSON form they go to the branch that held more training weight. J48 prints
  thresholds to 6 decimals, which is what the model keeps.

The model is never a pickle: ``save_model``/``load_model`` write and read JSON (nested nodes with feature,
threshold, missing side, children, class and class distribution), and inference is this module's own traversal.
Reading checks the JSON against :mod:`~planlearn.terrain.learning.model_schema` (node by node, at most ``MAX_DEPTH``
= 500 levels deep): a bad model is one ``InputError`` naming the file and the JSON path of the bad value.
``TreeModel.require_features`` refuses, before any work, a feature configuration the model was not trained on.
``format_rules`` prints the tree as nested if/else rules with region and feature names, like the paper's Table 1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from planlearn.errors import InputError
from planlearn.io import JsonObject, atomic_write_json, read_json
from planlearn.terrain.learning.model_schema import (
    FORMAT,
    TreeNode,
    check_document,
    check_stated_size,
    feature_mismatch,
    read_nodes,
)


@dataclass(frozen=True, eq=False)
class TreeModel:
    """A binary decision tree in flat arrays (node 0 the root; ``feature`` −1 marks a leaf).

    Make one with ``fit_tree`` or read one with ``load_model``; ``predict_one`` is the controller's call,
    ``format_rules`` prints it like the paper's Table 1.
    """

    feature_names: tuple[str, ...]
    """The features a feature vector holds, in order (``FeatureExtractor.names``)."""
    classes: tuple[str, ...]
    """The actions the tree decides between."""
    feature: np.ndarray
    """Per node (int): the index of the feature it tests; −1 at a leaf."""
    threshold: np.ndarray
    """Per node (float64): a vector goes left when its feature is at most this."""
    left: np.ndarray
    """Per node (int): the left child, −1 at a leaf."""
    right: np.ndarray
    """Per node (int): the right child, −1 at a leaf."""
    missing_left: np.ndarray
    """Per node (bool): whether a missing (NaN) feature goes left."""
    label: np.ndarray
    """Per node (int): the index in ``classes`` of the node's decision."""
    distribution: np.ndarray
    """Per node and class, shape (nodes, classes): the training weight of each class at the node."""
    learner: str = "sklearn"
    """Which learner made the tree (``sklearn``, ``j48``)."""
    params: JsonObject | None = None
    """The learner's settings."""
    input_dtype: str = "float32"
    """What features are cast to before the tests: scikit-learn compares ``float32(x) <= threshold``, J48 doubles."""
    provenance: JsonObject | None = None
    """How the tree was made (a shipped tree records the command, data and figures)."""

    def __post_init__(self) -> None:
        # Python lists for the per-decision walk: indexing them is several times faster than numpy scalars.
        walk = (self.feature, self.threshold, self.left, self.right, self.missing_left, self.label)
        object.__setattr__(self, "_walk", tuple(a.tolist() for a in walk))

    # ---- inference ---------------------------------------------------------------------------------------
    def _leaf(self, x: Sequence[float]) -> int:
        feature, threshold, left, right, missing_left, _ = self._walk  # type: ignore[attr-defined]
        node = 0
        while feature[node] >= 0:
            v = x[feature[node]]
            if v != v:  # NaN
                node = left[node] if missing_left[node] else right[node]
            else:
                node = left[node] if v <= threshold[node] else right[node]
        return node

    def _cast(self, X: np.ndarray) -> np.ndarray:
        return np.asarray(X, dtype=self.input_dtype).astype(np.float64)

    def predict_one(self, x: np.ndarray) -> str:
        """The action for one feature vector (the closed-loop controller's call).

        Args:
            x: the features, in ``feature_names`` order; NaN where missing.

        Returns:
            The action's name.
        """
        return self.classes[self._walk[5][self._leaf(self._cast(x).tolist())]]  # type: ignore[attr-defined]

    def apply(self, X: np.ndarray) -> np.ndarray:
        """The leaf each feature vector reaches.

        Args:
            X: feature vectors, one per row (a single vector is one row).

        Returns:
            The node index of each row's leaf.
        """
        return np.array([self._leaf(row) for row in self._cast(np.atleast_2d(X)).tolist()], dtype=np.intp)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """The action for every feature vector.

        Args:
            X: feature vectors, one per row.

        Returns:
            The actions' names, one per row.
        """
        return np.array(self.classes, dtype=object)[self.label[self.apply(X)]].astype(str)

    # ---- size ----------------------------------------------------------------------------------------------
    @property
    def n_nodes(self) -> int:
        """Nodes in the tree, internal and leaves."""
        return len(self.feature)

    @property
    def n_leaves(self) -> int:
        """Leaves in the tree."""
        return int((self.feature < 0).sum())

    @property
    def depth(self) -> int:
        """The longest path from the root to a leaf, in tests (0 for a single leaf)."""
        depth = np.zeros(self.n_nodes, dtype=int)
        for i in range(self.n_nodes):  # parents come before children in both constructions
            for child in (self.left[i], self.right[i]):
                if child >= 0:
                    depth[child] = depth[i] + 1
        return int(depth.max())

    def require_features(self, names: Sequence[str], where: str | Path) -> None:
        """Refuse features other than the model's: the check before any work that would otherwise fail in a worker.

        Args:
            names: the feature names a run's feature configuration gives.
            where: the model's file, for the message.

        Raises:
            InputError: the names differ from ``feature_names`` (the message says how).
        """
        if tuple(names) != self.feature_names:
            raise InputError(where, feature_mismatch(self.feature_names, tuple(names)))

    def n_rules(self) -> int:
        """How many rules ``format_rules`` prints: leaves, once subtrees that decide one action throughout are one.

        Returns:
            The number of rules.
        """
        return sum(1 for line in format_rules(self).splitlines() if line.lstrip().startswith("→"))


# ---- from the learners -----------------------------------------------------------------------------------
def from_sklearn(clf: Any, feature_names: Sequence[str], params: JsonObject | None = None) -> TreeModel:
    """Copy a fitted ``DecisionTreeClassifier``'s structure (not its pickle) into a ``TreeModel``."""
    t = clf.tree_
    leaf = t.children_left < 0
    counts = t.value[:, 0, :] * t.weighted_n_node_samples[:, None]  # sklearn ≥ 1.4 stores fractions
    return TreeModel(
        feature_names=tuple(feature_names),
        classes=tuple(str(c) for c in clf.classes_),
        feature=np.where(leaf, -1, t.feature).astype(np.intp),
        threshold=np.where(leaf, np.nan, t.threshold).astype(np.float64),
        left=t.children_left.astype(np.intp),
        right=t.children_right.astype(np.intp),
        missing_left=t.missing_go_to_left.astype(bool) & ~leaf,
        label=np.argmax(t.value[:, 0, :], axis=1).astype(np.intp),
        distribution=counts,
        learner="sklearn",
        params=params,
        input_dtype="float32",
    )


def tree_from_nodes(
    nodes: Sequence[TreeNode], names: Sequence[str], classes: Sequence[str], learner: str, input_dtype: str
) -> TreeModel:
    """Build a model from nodes in pre-order (parents before children): internal nodes ``{"feature": index,
    "threshold", "left", "right"}``, leaves ``{"feature": -1, "label": class index, "dist": weights}``. Optional
    ``"label"`` and ``"missing_left"`` on internal nodes; by default a missing value goes to the child with more
    training weight, and a node decides its majority class."""
    n = len(nodes)
    dist = np.zeros((n, len(classes)))
    for i in reversed(range(n)):  # children after parents: sum upwards
        if nodes[i]["feature"] < 0:
            dist[i] = nodes[i]["dist"]
        else:
            dist[i] = dist[nodes[i]["left"]] + dist[nodes[i]["right"]]
    internal = [node["feature"] >= 0 for node in nodes]
    return TreeModel(
        feature_names=tuple(names),
        classes=tuple(classes),
        feature=np.array([node["feature"] for node in nodes], dtype=np.intp),
        threshold=np.array([node.get("threshold", math.nan) for node in nodes]),
        left=np.array([node.get("left", -1) for node in nodes], dtype=np.intp),
        right=np.array([node.get("right", -1) for node in nodes], dtype=np.intp),
        missing_left=np.array(
            [
                ok and bool(node.get("missing_left", dist[node["left"]].sum() >= dist[node["right"]].sum()))
                for ok, node in zip(internal, nodes, strict=True)
            ]
        ),
        label=np.array([node.get("label", int(np.argmax(dist[i]))) for i, node in enumerate(nodes)], dtype=np.intp),
        distribution=dist,
        learner=learner,
        input_dtype=input_dtype,
    )


# ---- JSON ------------------------------------------------------------------------------------------------
def _node_json(model: TreeModel, i: int) -> JsonObject:
    dist = {c: round(float(w), 6) for c, w in zip(model.classes, model.distribution[i], strict=True) if w > 0}
    node: JsonObject = {"class": model.classes[model.label[i]], "samples": round(float(sum(dist.values())), 6)}
    if model.feature[i] >= 0:
        node |= {
            "feature": model.feature_names[model.feature[i]],
            # sklearn's missing-vs-present splits have threshold +inf; JSON has no infinity, so it is the string "inf"
            "threshold": float(model.threshold[i]) if np.isfinite(model.threshold[i]) else str(model.threshold[i]),
            "missing": "left" if model.missing_left[i] else "right",
        }
    node["distribution"] = dist
    if model.feature[i] >= 0:
        node["left"] = _node_json(model, int(model.left[i]))  # x <= threshold
        node["right"] = _node_json(model, int(model.right[i]))
    return node


def model_to_json(model: TreeModel) -> JsonObject:
    return {
        "format": FORMAT,
        "learner": model.learner,
        "params": model.params or {},
        "input_dtype": model.input_dtype,
        "feature_names": list(model.feature_names),
        "classes": list(model.classes),
        "leaves": model.n_leaves,
        "depth": model.depth,
        **({"provenance": model.provenance} if model.provenance else {}),
        "tree": _node_json(model, 0),
    }


def model_from_json(obj: Any, where: str = "<model>") -> TreeModel:
    """Rebuild a model from ``model_to_json``'s form. Anything else is an ``InputError`` naming ``where`` and the
    JSON path of the problem: the schema (:mod:`~planlearn.terrain.learning.model_schema`), then each node of the
    tree (read from an explicit stack, at most ``MAX_DEPTH`` levels and ``MAX_NODES`` nodes)."""
    names, classes = check_document(obj, where)
    nodes = read_nodes(obj["tree"], names, classes, where)
    model = tree_from_nodes(nodes, names, classes, obj["learner"], obj["input_dtype"])
    check_stated_size(obj, model.n_leaves, model.depth, where)
    return replace(model, params=obj.get("params") or None, provenance=obj.get("provenance") or None)


def save_model(model: TreeModel, path: str | Path) -> None:
    """Write a model as JSON (never a pickle), atomically.

    Args:
        model: the tree.
        path: the JSON file to write (its directory is made if missing).
    """
    atomic_write_json(path, model_to_json(model))


def load_model(path: str | Path) -> TreeModel:
    """Read a model's JSON file, checked node by node.

    Args:
        path: the JSON file (``save_model``'s form).

    Returns:
        The tree.

    Raises:
        InputError: a file that cannot be read or is not a tree model, naming the JSON path of the bad value.
    """
    return model_from_json(read_json(path), str(path))


# ---- rules -----------------------------------------------------------------------------------------------
def _value(name: str, v: float) -> str:
    if name.endswith("_rad"):
        return f"{v:.3f} ({math.degrees(v):.0f}°)"
    return f"{v:.3f}"


def _uniform(model: TreeModel, i: int) -> bool:
    """Every leaf below node i decides the same action."""
    if model.feature[i] < 0:
        return True
    labels = set()
    stack = [i]
    while stack:
        j = stack.pop()
        if model.feature[j] < 0:
            labels.add(int(model.label[j]))
        else:
            stack.extend((int(model.left[j]), int(model.right[j])))
    return len(labels) == 1


def format_rules(model: TreeModel, indent: str = "  ") -> str:
    """The tree as nested if/else rules, like Table 1 of the paper.

    A subtree that decides one action throughout is one rule; each rule shows its training weight and how much of it
    agrees. A missing (NaN) feature goes where ``(or missing)`` says.

    Args:
        model: the tree.
        indent: what each level of nesting is indented by.

    Returns:
        The rules, one per line.
    """
    lines: list[str] = []

    def leaf(i: int, pad: str) -> None:
        dist = model.distribution[i]
        total = float(dist.sum())
        share = float(dist[model.label[i]]) / total if total else 0.0
        lines.append(f"{pad}→ {model.classes[model.label[i]]}  ({total:.0f} examples, {share:.0%})")

    def walk(i: int, pad: str) -> None:
        if _uniform(model, i):
            leaf(i, pad)
            return
        name = model.feature_names[model.feature[i]]
        miss_left = bool(model.missing_left[i])
        threshold = float(model.threshold[i])
        if not math.isfinite(threshold):  # scikit-learn's split of present values (left) against missing ones
            if miss_left:  # both go left: no test at all
                walk(int(model.left[i]), pad)
                return
            lines.append(f"{pad}if {name} is known then")
            walk(int(model.left[i]), pad + indent)
            lines.append(f"{pad}else")
            walk(int(model.right[i]), pad + indent)
            return
        lines.append(f"{pad}if {name} <= {_value(name, threshold)}{' or missing' if miss_left else ''} then")
        walk(int(model.left[i]), pad + indent)
        lines.append(f"{pad}else{'' if miss_left else ' (or missing)'}")
        walk(int(model.right[i]), pad + indent)

    walk(0, "")
    return "\n".join(lines)
