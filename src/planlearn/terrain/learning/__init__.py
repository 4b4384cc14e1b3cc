"""Learning the situation-action rules: Figure 2's region features (``features``), sensing along a drive
(``sensing``), examples CSVs (``examples``), the tree model with its JSON and rules (``trees``), the learners
(``learners``: scikit-learn, Weka's J48 in ``j48``) and field-grouped cross-validation (``validation``)."""

from planlearn.terrain.learning.examples import Examples, read_examples
from planlearn.terrain.learning.features import REGIONS, FeatureConfig, FeatureExtractor, Region, feature_names
from planlearn.terrain.learning.learners import LEARNERS, SklearnTreeLearner, fit_tree
from planlearn.terrain.learning.sensing import FieldSetup, record, sense
from planlearn.terrain.learning.trees import TreeModel, format_rules, load_model, save_model

__all__ = [
    "LEARNERS",
    "REGIONS",
    "Examples",
    "FeatureConfig",
    "FeatureExtractor",
    "FieldSetup",
    "Region",
    "SklearnTreeLearner",
    "TreeModel",
    "feature_names",
    "fit_tree",
    "format_rules",
    "load_model",
    "read_examples",
    "record",
    "save_model",
    "sense",
]
