"""The tree model's JSON form is checked where it is read: every absurd value, a tree too deep or too big, classes
that are not the rover's actions, features that do not match — one InputError naming the file and the JSON path."""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.learning import model_schema
from planlearn.terrain.learning.j48 import parse_j48
from planlearn.terrain.learning.learners import SklearnTreeLearner
from planlearn.terrain.learning.trees import (
    TreeModel,
    format_rules,
    load_model,
    model_from_json,
    model_to_json,
    save_model,
)

NAMES = ("a_m", "b_m", "pitch_rad")
CLASSES = ("back", "forward", "forward-left")
J48_TEXT = """J48 pruned tree
------------------

a_m <= 0.07
|   pitch_rad <= -0.3: back (40.0/2.0)
|   pitch_rad > -0.3: forward (300.5/10.25)
a_m > 0.07: forward-left (160.0/4.0)

Number of Leaves  : \t3
"""


@pytest.fixture(scope="module")
def sk_model() -> TreeModel:
    rng = np.random.default_rng(0)
    X = rng.normal(size=(300, 3))
    X[rng.random(X.shape) < 0.1] = np.nan
    y = np.where(X[:, 0] > 0.2, "forward-left", np.where(X[:, 2] < -0.5, "back", "forward"))
    y[np.isnan(X[:, 1])] = "back"  # missing itself tells: a missing-against-present split, threshold "inf"
    return SklearnTreeLearner(min_samples_leaf=2).fit(X, y, NAMES).model_


def chain(depth: int, names: tuple[str, ...] = NAMES) -> dict[str, Any]:
    """A valid model document whose tree is ``depth`` splits deep (left-leaning)."""
    node: dict[str, Any] = {"class": "forward", "samples": 1.0, "distribution": {"forward": 1.0}}
    for _ in range(depth):
        right = {"class": "back", "samples": 1.0, "distribution": {"back": 1.0}}
        node = {"class": "forward", "feature": names[0], "threshold": 0.5, "missing": "left", "left": node,
                "right": right, "samples": 2.0, "distribution": {"forward": 1.0, "back": 1.0}}  # fmt: skip
    return {"format": model_schema.FORMAT, "learner": "sklearn", "params": {}, "input_dtype": "float32",
            "feature_names": list(names), "classes": ["back", "forward"], "tree": node}  # fmt: skip


def test_model_to_json_is_byte_identical_after_a_round_trip(sk_model: TreeModel, tmp_path: Path) -> None:
    for i, model in enumerate((sk_model, parse_j48(J48_TEXT, NAMES, CLASSES))):
        save_model(model, tmp_path / f"m{i}.json")
        text = (tmp_path / f"m{i}.json").read_text()
        save_model(load_model(tmp_path / f"m{i}.json"), tmp_path / f"again{i}.json")
        assert (tmp_path / f"again{i}.json").read_text() == text
    assert '"threshold": "inf"' in (tmp_path / "m0.json").read_text(), "the test covers sklearn's missing splits"


# model_to_json's form of the J48 tree above, key order included, as every release has written it
J48_JSON = {
    "format": "planlearn.terrain.tree/1", "learner": "j48", "params": {}, "input_dtype": "float64",
    "feature_names": ["a_m", "b_m", "pitch_rad"], "classes": ["back", "forward", "forward-left"], "leaves": 3,
    "depth": 2,
    "tree": {
        "class": "forward", "samples": 500.5, "feature": "a_m", "threshold": 0.07, "missing": "left",
        "distribution": {"back": 45.125, "forward": 293.25, "forward-left": 162.125},
        "left": {
            "class": "forward", "samples": 340.5, "feature": "pitch_rad", "threshold": -0.3, "missing": "right",
            "distribution": {"back": 43.125, "forward": 291.25, "forward-left": 6.125},
            "left": {"class": "back", "samples": 40.0, "distribution": {"back": 38.0, "forward": 1.0,
                     "forward-left": 1.0}},
            "right": {"class": "forward", "samples": 300.5, "distribution": {"back": 5.125, "forward": 290.25,
                      "forward-left": 5.125}},
        },
        "right": {"class": "forward-left", "samples": 160.0, "distribution": {"back": 2.0, "forward": 2.0,
                  "forward-left": 156.0}},
    },
}  # fmt: skip


def test_model_json_text_is_as_before(tmp_path: Path) -> None:
    save_model(parse_j48(J48_TEXT, NAMES, CLASSES), tmp_path / "m.json")
    assert (tmp_path / "m.json").read_text() == json.dumps(J48_JSON, indent=2) + "\n"
    save_model(model_from_json(copy.deepcopy(J48_JSON)), tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == (tmp_path / "m.json").read_bytes()


Mutation = Callable[[dict[str, Any]], None]


def _first_split(tree: dict[str, Any]) -> dict[str, Any]:
    return tree if "feature" in tree else _first_split(tree["left"])


def _tree(o: dict[str, Any], *path: str) -> dict[str, Any]:
    node = o["tree"]
    for side in path:
        node = node[side]
    return node


# (what is wrong, how to make it so, the message expected)
CASES: list[tuple[str, Mutation, str]] = [
    ("NaN threshold", lambda o: _tree(o, "left").update(threshold=math.nan),
     r"m\.json: tree\.left\.threshold: expected a finite number or \"inf\", got NaN"),
    ("infinite threshold", lambda o: _tree(o).update(threshold=-math.inf), r"tree\.threshold: .*got -Infinity"),
    ("threshold -inf string", lambda o: _tree(o).update(threshold="-inf"), r"tree\.threshold: .*got \"-inf\""),
    ("threshold a bool", lambda o: _tree(o).update(threshold=True), r"tree\.threshold: .*got true"),
    ("huge threshold", lambda o: _tree(o).update(threshold=10**400), r"tree\.threshold: .*digits"),
    ("missing side", lambda o: _tree(o).update(missing="up"),
     r"tree\.missing: expected \"left\" or \"right\", got \"up\""),
    ("negative count", lambda o: _tree(o)["distribution"].update(forward=-3),
     r"tree\.distribution\.forward: expected a training weight \(0 to 1e15\), got -3"),
    ("NaN count", lambda o: _tree(o, "right")["distribution"].update({"forward-left": math.nan}),
     r"tree\.right\.distribution\.forward-left: expected a training weight \(0 to 1e15\), got NaN"),
    ("absurd weight", lambda o: _tree(o, "right")["distribution"].update(back=1e300),
     r"tree\.right\.distribution\.back: .*got 1e\+300"),
    ("negative samples", lambda o: _tree(o).update(samples=-1.0), r"tree\.samples: expected a training weight"),
    ("infinite samples", lambda o: _tree(o).update(samples=math.inf), r"tree\.samples: .*got Infinity"),
    ("float16", lambda o: o.update(input_dtype="float16"),
     r"input_dtype: expected \"float32\" or \"float64\", got \"float16\""),
    ("class not an action", lambda o: o.update(classes=["back", "jump", "forward-left"]),
     r"classes\[1\]: expected one of the rover's actions"),
    ("classes twice", lambda o: o.update(classes=["back", "back"]), r"classes: .*got \"back\" twice"),
    ("no classes", lambda o: o.update(classes=[]), r"classes: expected .*got an empty array"),
    ("node class unknown", lambda o: _tree(o, "left", "left").update({"class": "spin-left"}),
     r"tree\.left\.left\.class: expected one of the model's classes \(back, forward, forward-left\)"),
    ("distribution key unknown", lambda o: _tree(o)["distribution"].update(jump=1.0),
     r"tree\.distribution: expected keys"),
    ("feature unknown", lambda o: _tree(o, "left").update(feature="c_m"),
     r"tree\.left\.feature: expected one of the model's feature_names \(a_m, b_m, pitch_rad\), got \"c_m\""),
    ("feature names twice", lambda o: o.update(feature_names=["a_m", "a_m", "pitch_rad"]),
     r"feature_names: .*\"a_m\" twice"),
    ("feature name a number", lambda o: o.update(feature_names=["a_m", 3, "pitch_rad"]),
     r"feature_names\[1\]: .*got 3"),
    ("split without a side", lambda o: _tree(o).pop("left"), r"tree: a node with \"feature\" needs \"left\" too"),
    ("leaf with a side", lambda o: _tree(o, "right").update(left={}), r"tree\.right: a node with \"left\" needs"),
    ("node not an object", lambda o: _tree(o).update(right=[1, 2]), r"tree\.right: expected a tree node .*array of 2"),
    ("no distribution", lambda o: _tree(o, "right").pop("distribution"), r"tree\.right: missing \"distribution\""),
    ("unknown key", lambda o: _tree(o).update(treshold=1.0), r"tree: unexpected key \"treshold\""),
    ("unknown top key", lambda o: o.update(comment="x"), r"m\.json: unexpected key \"comment\""),
    ("no learner", lambda o: o.pop("learner"), r"m\.json: missing \"learner\""),
    ("leaves stated wrong", lambda o: o.update(leaves=7), r"leaves: the file says 7, but its tree has 3"),
    ("depth stated wrong", lambda o: o.update(depth=1), r"depth: the file says 1, but its tree has 2"),
    ("another format", lambda o: o.update(format="planlearn.terrain.tree/2"), r"not a planlearn tree model"),
]  # fmt: skip


@pytest.mark.parametrize(("mutate", "match"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_absurd_model_json_is_refused(mutate: Mutation, match: str) -> None:
    obj = model_to_json(parse_j48(J48_TEXT, NAMES, CLASSES))
    model_from_json(copy.deepcopy(obj), "m.json")  # valid as written
    mutate(obj)
    with pytest.raises(InputError, match=match):
        model_from_json(obj, "m.json")


def test_a_deep_tree_is_refused_not_a_recursion_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"m\.json: tree\.left\.left\.left\.…\(\d+ more\)….*deeper than 500 levels"):
        model_from_json(chain(3000), "m.json")
    path = tmp_path / "deep.json"
    split = '{"class": "forward", "distribution": {}, "feature": "a_m", "threshold": 0, "missing": "left", "left": '
    leaf = '{"class": "back", "distribution": {}}'
    tree = split * 3000 + leaf + f', "right": {leaf}}}' * 3000  # too deep for json.dumps to write it either
    path.write_text(json.dumps(chain(0)).replace(json.dumps(chain(0)["tree"]), tree))
    with pytest.raises(InputError, match=r"deep\.json:1:\d+: JSON nested deeper than 600 levels"):
        load_model(path)


def test_a_tree_at_the_depth_limit_reads_writes_and_prints(tmp_path: Path) -> None:
    model = model_from_json(chain(model_schema.MAX_DEPTH), "m.json")
    assert model.depth == model_schema.MAX_DEPTH and model.predict_one(np.array([0.0, 0.0, 0.0])) == "forward"
    save_model(model, tmp_path / "m.json")
    assert load_model(tmp_path / "m.json").depth == model_schema.MAX_DEPTH
    assert format_rules(model).count("\n") > model_schema.MAX_DEPTH
    with pytest.raises(InputError, match="deeper than 500"):
        model_from_json(chain(model_schema.MAX_DEPTH + 1))


def test_too_many_nodes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(model_schema, "MAX_NODES", 10)
    model_from_json(chain(4))  # 9 nodes
    with pytest.raises(InputError, match=r"<model>: tree\.right: the tree has more than 10 nodes"):
        model_from_json(chain(5))


def test_what_was_valid_still_loads(sk_model: TreeModel) -> None:
    obj = model_to_json(sk_model)
    for key in ("leaves", "depth", "params"):  # informational keys a hand-written model may leave out
        obj.pop(key)
    obj["tree"].pop("samples")
    again = model_from_json(obj)
    rows = np.random.default_rng(1).normal(size=(50, 3))
    np.testing.assert_array_equal(again.predict(rows), sk_model.predict(rows))
    assert again.params is None


def test_require_features_names_the_model_file(sk_model: TreeModel) -> None:
    sk_model.require_features(list(NAMES), "model.json")  # the same: nothing to say
    with pytest.raises(InputError, match=r"^model\.json: the model was trained on 3 features, but the feature "
                       r"configuration extracts 2; not extracted: pitch_rad \("):  # fmt: skip
        sk_model.require_features(NAMES[:2], "model.json")
    with pytest.raises(InputError, match=r"not extracted: b_m; not in the model: c_m, d_m"):
        sk_model.require_features(("a_m", "c_m", "pitch_rad", "d_m"), Path("model.json"))
    with pytest.raises(InputError, match=r"another order \(feature 2: the model's 'b_m', extracted 'pitch_rad'\)"):
        sk_model.require_features(("a_m", "pitch_rad", "b_m"), "model.json")
    many = tuple(f"x{i}" for i in range(20))
    with pytest.raises(InputError, match=r"not in the model: x0, x1, x2, … \(20 in all\)"):
        sk_model.require_features((*NAMES, *many), "model.json")


def test_schemas_are_valid_json_schemas() -> None:
    from jsonschema import Draft202012Validator

    Draft202012Validator.check_schema(model_schema.MODEL_SCHEMA)
    Draft202012Validator.check_schema(model_schema._node_schema(NAMES, CLASSES))
