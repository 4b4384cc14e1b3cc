"""The decision tree: JSON round-trip with sklearn's exact predictions (NaN included), rules, J48 parsing."""

import json

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.learning.j48 import parse_j48, weka_available
from planlearn.terrain.learning.learners import SklearnTreeLearner
from planlearn.terrain.learning.trees import (
    format_rules,
    load_model,
    model_from_json,
    model_to_json,
    save_model,
)

NAMES = ("region_near_left.deviant_z_m", "region_near_right.deviant_z_m", "attitude.pitch_rad", "tracker.yaw_rad")


def synthetic(n: int = 600, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Bumps left or right → turn away; nose up → back; else forward; 10 % of values missing."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(0, 0.12, n), rng.uniform(0, 0.12, n), rng.normal(0, 0.2, n), rng.normal(0, 1, n)])
    y = np.where(X[:, 0] > 0.07, "forward-right", np.where(X[:, 1] > 0.07, "forward-left", "forward"))
    y = np.where(X[:, 2] < -0.3, "back", y)
    X[rng.random(X.shape) < 0.1] = np.nan
    return X, y


@pytest.fixture(scope="module")
def fitted() -> SklearnTreeLearner:
    X, y = synthetic()
    return SklearnTreeLearner(min_samples_leaf=2).fit(X, y, NAMES)


def test_json_round_trip_predicts_exactly_like_sklearn(fitted: SklearnTreeLearner, tmp_path) -> None:
    X, _ = synthetic(2000, seed=1)
    # Values on and a float32 rounding step either side of every threshold: the sklearn comparison semantics.
    t = fitted.estimator_.tree_
    for node in np.flatnonzero((t.children_left >= 0) & np.isfinite(t.threshold)):
        for v in (np.float32(t.threshold[node]), np.nextafter(np.float32(t.threshold[node]), np.float32(1))):
            row = np.full(len(NAMES), 0.01)
            row[t.feature[node]] = float(v)
            X = np.vstack([X, row])
    expected = fitted.estimator_.predict(X)
    assert np.isnan(X).any()
    np.testing.assert_array_equal(fitted.model_.predict(X), expected)
    save_model(fitted.model_, tmp_path / "model.json")
    text = (tmp_path / "model.json").read_text()
    assert "pickle" not in text and "Infinity" not in text and "NaN" not in text, "strict JSON"
    assert json.loads(text)["format"] == "planlearn.terrain.tree/1", "model files written before stay readable"
    loaded = load_model(tmp_path / "model.json")
    np.testing.assert_array_equal(loaded.predict(X), expected)
    assert [loaded.predict_one(x) for x in X[:200]] == list(expected[:200])
    assert (loaded.n_leaves, loaded.depth) == (fitted.estimator_.get_n_leaves(), fitted.estimator_.get_depth())


def test_json_holds_the_structure(fitted: SklearnTreeLearner) -> None:
    obj = model_to_json(fitted.model_)
    root = obj["tree"]
    assert root["feature"] in NAMES and {"threshold", "missing", "left", "right", "distribution", "class"} <= set(root)
    assert sum(root["distribution"].values()) == pytest.approx(600)
    with pytest.raises(InputError, match="not a planlearn tree model"):
        model_from_json({"format": "something else"}, "m.json")
    with pytest.raises(InputError, match=r'm\.json: tree: missing "distribution"'):
        model_from_json(obj | {"tree": {"class": "nope"}}, "m.json")


def test_rules_read_like_table_1(fitted: SklearnTreeLearner) -> None:
    rules = format_rules(fitted.model_)
    assert rules.startswith("if ") and "then" in rules and "\nelse" in rules
    assert "region_near_left.deviant_z_m <=" in rules and "→ back" in rules and "→ forward-right" in rules
    assert "°)" in rules, "angles are shown in degrees too"
    assert fitted.model_.n_rules() <= fitted.model_.n_leaves


J48_TEXT = """J48 pruned tree
------------------

region_near_left.deviant_z_m <= 0.070123
|   attitude.pitch_rad <= -0.3: back (40.0/2.0)
|   attitude.pitch_rad > -0.3
|   |   region_near_right.deviant_z_m <= 0.07: forward (300.5/10.25)
|   |   region_near_right.deviant_z_m > 0.07: forward-left (100.0)
region_near_left.deviant_z_m > 0.070123: forward-right (160.0/4.0)

Number of Leaves  : \t4

Size of the tree : \t7
"""


def test_parse_j48_text() -> None:
    classes = ("back", "forward", "forward-left", "forward-right")
    model = parse_j48(J48_TEXT, NAMES, classes)
    assert (model.n_leaves, model.depth, model.learner) == (4, 3, "j48")
    rows = np.array([[0.01, 0.01, 0.0, 0.0], [0.01, 0.01, -0.5, 0], [0.01, 0.09, 0.0, 0], [0.1, 0.0, 0.0, 0]])
    assert list(model.predict(rows)) == ["forward", "back", "forward-left", "forward-right"]
    # Missing: to the heavier branch (300.5 + 100 + 40 on the left of the root against 160).
    assert model.predict_one(np.array([np.nan, 0.0, 0.0, 0.0])) == "forward"
    assert model.distribution[0].sum() == pytest.approx(600.5)
    again = model_from_json(json.loads(json.dumps(model_to_json(model))))
    np.testing.assert_array_equal(again.predict(rows), model.predict(rows))
    single = parse_j48("J48 pruned tree\n------------------\n: forward (12.0/3.0)\n\nNumber of Leaves : 1\n", NAMES,
                       classes)  # fmt: skip
    assert single.n_leaves == 1 and single.predict_one(rows[0]) == "forward"
    with pytest.raises(ValueError):
        parse_j48("no tree here", NAMES, classes)


@pytest.mark.skipif(weka_available() is not None, reason=f"J48 unavailable: {weka_available()}")
def test_weka_j48_parsed_tree_predicts_like_weka() -> None:
    from planlearn.terrain.learning.j48 import J48Learner

    X, y = synthetic(400, seed=2)
    learner = J48Learner().fit(X, y, NAMES)
    assert "J48 pruned tree" in learner.text_
    test, _ = synthetic(300, seed=3)
    complete = test[~np.isnan(test).any(axis=1)]  # J48 splits missing values fractionally; the JSON form does not
    np.testing.assert_array_equal(learner.model_.predict(complete), learner.weka_predict(complete))
    assert "if " in format_rules(learner.model_)


def test_j48_refuses_a_single_action_by_name() -> None:
    from planlearn.terrain.learning.j48 import j48_refuses

    assert j48_refuses(np.array(["forward", "back", "forward"])) is None
    assert "one action only (forward)" in (j48_refuses(np.array(["forward"] * 4)) or "")


@pytest.mark.skipif(weka_available() is not None, reason=f"J48 unavailable: {weka_available()}")
def test_weka_j48_on_one_action_says_so_in_one_line() -> None:
    from planlearn.errors import PlanlearnError
    from planlearn.terrain.learning.j48 import J48Learner

    with pytest.raises(PlanlearnError, match="Weka's J48 needs two at least"):
        J48Learner().fit(np.zeros((5, len(NAMES))), np.array(["forward"] * 5), NAMES)
