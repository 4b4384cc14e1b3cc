"""The tree that ships with planlearn: trained by the pattern-mix recipe, the default model everywhere.

``planlearn terrain experiment --work W --pattern-mix random=4,rubble=3,diagonal-hill=1,perpendicular-hill=1,
pinnacle=1,valley=1`` trains it (400 fields searched by the instructor, three DAgger rounds of 60 fields); its
``provenance`` (the command, the commit, the training rows, the recipe's figures) travels inside the file.
:func:`load_tree` reads it, or a tree of your own.
"""

from __future__ import annotations

from pathlib import Path

from planlearn.terrain.learning.features import FeatureConfig, feature_names
from planlearn.terrain.learning.trees import TreeModel, load_model

PRETRAINED = Path(__file__).resolve().parent / "pretrained" / "mix-dagger.json"
"""The shipped tree's file."""


def load_tree(path: str | Path | None = None, features: FeatureConfig | None = None) -> TreeModel:
    """A learned tree, checked against the features the rover senses.

    Args:
        path: a model JSON (``terrain train``, ``terrain dagger``, ``terrain experiment``); None: the tree that
            ships with planlearn.
        features: the features it must have been trained on (the default extractor's).

    Returns:
        The tree (its ``provenance`` says how the shipped one was made).

    Raises:
        InputError: the file is not a tree model, or was trained on other features.

    Examples:
        >>> tree = load_tree()
        >>> tree.n_leaves > 10 and "forward" in tree.classes
        True
    """
    where = PRETRAINED if path is None else Path(path)
    model = load_model(where)
    model.require_features(feature_names(features or FeatureConfig()), where)
    return model
