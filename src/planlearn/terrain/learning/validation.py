"""How well a tree generalises: field-grouped cross-validation, and the summary ``terrain train`` prints.

Cross-validation holds out whole fields (all steps of a field in one fold): steps of one path are strongly
correlated, so splitting rows at random would measure memory of a field rather than generalisation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planlearn.terrain.learning.examples import Examples
from planlearn.terrain.learning.learners import TreeLearner
from planlearn.terrain.learning.trees import TreeModel


@dataclass(frozen=True)
class CVResult:
    folds: int
    accuracy: float  # pooled over the held-out rows of every fold
    fold_accuracy: tuple[float, ...]


def field_folds(fields: tuple[str, ...], folds: int, seed: int = 0) -> list[np.ndarray]:
    """Row masks of ``folds`` held-out sets, each a random share of the fields (seeded)."""
    ids = np.array(sorted(set(fields)))
    order = np.random.default_rng(seed).permutation(len(ids))
    fold_of = {ids[i]: k % folds for k, i in enumerate(order)}
    which = np.array([fold_of[f] for f in fields])
    return [which == k for k in range(folds)]


def cross_validate(data: Examples, make: Callable[[], TreeLearner], folds: int = 5, seed: int = 0) -> CVResult:
    """Accuracy on held-out fields: train on the other folds' fields, predict the held-out rows."""
    correct, scores = 0, []
    for held in field_folds(data.fields, folds, seed):
        if held.all() or not held.any():
            continue
        model: TreeModel = make().fit(data.X[~held], data.y[~held], data.feature_names).model_
        hits = model.predict(data.X[held]) == data.y[held]
        correct += int(hits.sum())
        scores.append(float(hits.mean()))
    n = sum(1 for _ in scores)
    return CVResult(n, correct / len(data) if n else float("nan"), tuple(scores))


def train_summary(model: TreeModel, data: Examples, cv: CVResult | None = None) -> str:
    acc = float((model.predict(data.X) == data.y).mean())
    counts = ", ".join(f"{a} {n}" for a, n in zip(*np.unique(data.y, return_counts=True), strict=True))
    text = (
        f"{model.learner} tree: {model.n_leaves} leaves ({model.n_rules()} rules as printed), depth {model.depth}; "
        f"{len(data)} examples from {len(set(data.fields))} fields ({counts}); training accuracy {acc:.1%}"
    )
    if cv is not None:
        text += f"; {cv.folds}-fold field-grouped CV accuracy {cv.accuracy:.1%}"
    return text
