"""The tree learners, in one registry: name → an unfitted learner taking keyword hyperparameters.

Each learner stores its hyperparameters only; ``fit(X, y, feature_names)`` returns the learner with ``model_`` (a
:class:`~planlearn.terrain.learning.trees.TreeModel`) set, as scikit-learn's estimators do.

* ``sklearn`` (default): ``DecisionTreeClassifier`` with the entropy criterion (C4.5's information gain) and
  C4.5-like pruning through ``min_samples_leaf`` (J48's ``-M``) and cost-complexity pruning ``ccp_alpha``.
* ``j48``: Weka's real J48 (:mod:`planlearn.terrain.learning.j48`; optional extra ``weka``, needs a JDK).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Protocol

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.formats import JsonObject, JsonValue
from planlearn.terrain.learning.j48 import J48Learner
from planlearn.terrain.learning.trees import TreeModel, from_sklearn


class TreeLearner(Protocol):
    model_: TreeModel

    def fit(self, X: np.ndarray, y: np.ndarray, feature_names: Sequence[str]) -> TreeLearner: ...


@dataclass
class SklearnTreeLearner:
    """Entropy-criterion CART with C4.5-like pruning; ``fit`` returns self with ``model_`` set."""

    min_samples_leaf: int = knob(3, low=1, high=1_000_000)
    """Examples a leaf holds at least (J48's ``-M``)."""
    ccp_alpha: float = knob(0.0, low=0.0, high=10.0)
    """Cost-complexity pruning strength: a subtree stays only where it lowers the tree's weighted entropy (bits)
    by more than this for each leaf it adds (0: no pruning)."""
    max_depth: int | None = knob(None, low=1, high=10_000)
    """The tree's depth at most (None: unbounded)."""
    class_weight: str | None = knob(None, choices=("balanced",))
    """``"balanced"`` weighs each action by the inverse of its frequency (None: every row the same)."""
    random_state: int = knob(0, low=0, high=2**32 - 1)
    """Seeds scikit-learn's order of the features tried (ties between equal splits)."""

    def __post_init__(self) -> None:
        check_knobs(self)

    def fit(self, X: np.ndarray, y: np.ndarray, feature_names: Sequence[str]) -> SklearnTreeLearner:
        """Fit the tree to labelled rows.

        Args:
            X: the rows' features.
            y: each row's action.
            feature_names: the features' names, in column order.

        Returns:
            The learner, its ``model_`` (a :class:`~planlearn.terrain.learning.trees.TreeModel`) set.
        """
        from sklearn.tree import DecisionTreeClassifier

        clf = DecisionTreeClassifier(
            criterion="entropy",
            min_samples_leaf=self.min_samples_leaf,
            ccp_alpha=self.ccp_alpha,
            max_depth=self.max_depth,
            class_weight=self.class_weight,
            random_state=self.random_state,
        )
        clf.fit(X, y)
        self.estimator_ = clf
        params: JsonObject = {"min_samples_leaf": self.min_samples_leaf, "ccp_alpha": self.ccp_alpha,
                              "max_depth": self.max_depth, "class_weight": self.class_weight}  # fmt: skip
        self.model_ = from_sklearn(clf, feature_names, params)
        return self


# name → factory of an unfitted learner (keyword hyperparameters); each has fit(X, y, names) -> self, .model_
LEARNERS: Mapping[str, Callable[..., TreeLearner]] = MappingProxyType(
    {"sklearn": SklearnTreeLearner, "j48": J48Learner}
)


def fit_tree(X: np.ndarray, y: np.ndarray, feature_names: Sequence[str], learner: str = "sklearn",
             params: Mapping[str, JsonValue] | None = None) -> TreeModel:  # fmt: skip
    """A tree fitted to labelled rows.

    Args:
        X: the rows' features, one row per state.
        y: each row's action.
        feature_names: the features' names, in column order.
        learner: a name of ``LEARNERS`` (``sklearn``, ``j48``).
        params: the learner's hyperparameters.

    Returns:
        The tree.

    Raises:
        ValueError: an unknown learner.
    """
    if learner not in LEARNERS:
        raise ValueError(f"unknown learner {learner!r}; known: {', '.join(LEARNERS)}")
    return LEARNERS[learner](**dict(params or {})).fit(X, y, feature_names).model_
