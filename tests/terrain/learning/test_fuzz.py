"""Property-based hunting (hypothesis) for inputs the terrain readers fail on: the model JSON (random JSON values,
documents shaped like a model, valid models mutated) and examples CSVs (random text and rows). Each input is read
correctly or refused with one InputError — never another exception.

A few hundred examples each by default (a few seconds); ``PLANLEARN_FUZZ_EXAMPLES=20000`` hunts longer.
"""

from __future__ import annotations

import copy
import json
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.errors import InputError
from planlearn.terrain.learning import model_schema
from planlearn.terrain.learning.examples import MISSING, read_examples
from planlearn.terrain.learning.j48 import parse_j48
from planlearn.terrain.learning.learners import SklearnTreeLearner
from planlearn.terrain.learning.trees import TreeModel, model_from_json, model_to_json
from planlearn.terrain.world.rover import ACTION_NAMES

NAMES = ("a_m", "b_m", "pitch_rad")
JSON_SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.floats()
    | st.text(max_size=8)
    | st.sampled_from(["inf", "-inf", "nan", "left", "right", "forward", "back", "a_m", "float32", "float64"])
)
JSON_VALUES = st.recursive(
    JSON_SCALARS,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=20,
)
NODE_KEYS = ("class", "samples", "distribution", "feature", "threshold", "missing", "left", "right")
MODEL_KEYS = ("format", "learner", "params", "input_dtype", "feature_names", "classes", "leaves", "depth", "tree")


@cache
def valid_models() -> tuple[dict[str, Any], ...]:
    """Model documents as model_to_json writes them: a J48 tree and an sklearn tree with missing-value splits."""
    j48 = parse_j48(
        "J48 pruned tree\n------------------\n\na_m <= 0.07\n|   pitch_rad <= -0.3: back (40.0/2.0)\n"
        "|   pitch_rad > -0.3: forward (300.5/10.25)\na_m > 0.07: forward-left (160.0/4.0)\n\nNumber of Leaves  : 3\n",
        NAMES,
        ("back", "forward", "forward-left"),
    )
    rng = np.random.default_rng(0)
    X = rng.normal(size=(120, 3))
    X[rng.random(X.shape) < 0.15] = np.nan
    y = np.where(X[:, 0] > 0.3, "spin-left", np.where(np.isnan(X[:, 1]), "back", "forward"))
    sk = SklearnTreeLearner(min_samples_leaf=3).fit(X, y, NAMES).model_
    return tuple(model_to_json(m) for m in (j48, sk))


def check_accepted(model: TreeModel) -> None:
    """What an accepted model must be: the schema's promises hold, and it predicts and writes without failing."""
    assert set(model.classes) <= set(ACTION_NAMES) and len(set(model.classes)) == len(model.classes)
    assert len(set(model.feature_names)) == len(model.feature_names)
    split = model.feature >= 0
    assert np.all(np.isfinite(model.threshold[split]) | (model.threshold[split] == np.inf))
    assert np.all(np.isfinite(model.distribution)) and np.all(model.distribution >= 0)
    assert model.depth <= model_schema.MAX_DEPTH
    rows = np.random.default_rng(0).normal(size=(5, max(1, len(model.feature_names))))[:, : len(model.feature_names)]
    assert set(model.predict(rows)) <= set(model.classes)
    tree = json.dumps(model_to_json(model)["tree"], allow_nan=False)  # the tree as strict JSON (params are the user's)
    again = model_from_json(model_to_json(model) | {"tree": json.loads(tree)})
    np.testing.assert_array_equal(again.predict(rows), model.predict(rows))


def read_or_refuse(obj: Any) -> TreeModel | None:
    try:
        model = model_from_json(obj, "fuzz.json")
    except InputError as exc:
        assert str(exc).startswith("fuzz.json: ")
        return None
    check_accepted(model)
    return model


@fuzz(300)
@given(JSON_VALUES)
def test_random_json_is_never_a_model_by_accident(obj: Any) -> None:
    assert read_or_refuse(obj) is None


@fuzz(300)
@given(
    st.fixed_dictionaries(
        {"format": st.just(model_schema.FORMAT)},
        optional={key: JSON_VALUES for key in MODEL_KEYS[1:]}
        | {
            "feature_names": st.lists(st.sampled_from(NAMES), max_size=3),
            "classes": st.lists(st.sampled_from(["back", "forward", "jump"]), max_size=3),
            "input_dtype": st.sampled_from(["float32", "float64", "float16"]),
            "tree": st.dictionaries(st.sampled_from(NODE_KEYS), JSON_VALUES, max_size=8),
        },
    )
)
def test_documents_shaped_like_a_model(obj: dict[str, Any]) -> None:
    read_or_refuse(obj)


def _nodes(tree: Any) -> list[dict[str, Any]]:
    out, stack = [], [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            out.append(node)
            stack += [node[k] for k in ("left", "right") if k in node]
    return out


@fuzz(400)
@given(st.data())
def test_mutated_valid_models(data: st.DataObject) -> None:
    obj = copy.deepcopy(data.draw(st.sampled_from(valid_models())))
    for _ in range(data.draw(st.integers(1, 3))):
        nodes = _nodes(obj.get("tree"))
        dists = [n["distribution"] for n in nodes if isinstance(n.get("distribution"), dict)]
        target = data.draw(st.sampled_from([obj, *nodes, *dists]))
        keys = MODEL_KEYS if target is obj else NODE_KEYS if any(t is target for t in nodes) else ACTION_NAMES
        key = data.draw(st.sampled_from([*target, *keys]))
        action = data.draw(st.sampled_from(["set", "delete", "number", "name"]))
        if action == "delete":
            target.pop(key, None)
        elif action == "number":
            target[key] = data.draw(st.floats() | st.integers(-(10**400), 10**400) | st.sampled_from([-1, 0, "inf"]))
        elif action == "name":
            target[key] = data.draw(st.sampled_from([*ACTION_NAMES, *NAMES, "left", "right", "jump", ""]))
        else:
            target[key] = data.draw(JSON_VALUES)
    read_or_refuse(obj)


@fuzz(300)
@given(st.data())
def test_the_quick_node_check_never_passes_what_the_schema_refuses(data: st.DataObject) -> None:
    # model_schema._plainly_valid may skip the (slow) schema only for nodes the schema would accept
    classes, names = ["back", "forward"], list(NAMES)
    node = data.draw(st.sampled_from([n for m in valid_models() for n in _nodes(copy.deepcopy(m)["tree"])]))
    node = copy.deepcopy(node)
    for _ in range(data.draw(st.integers(0, 3))):
        key = data.draw(st.sampled_from(NODE_KEYS))
        if data.draw(st.booleans()):
            node.pop(key, None)
        else:
            node[key] = data.draw(JSON_VALUES | st.sampled_from(["back", "forward", "spin-left", *NAMES, "inf"]))
    quick = model_schema._plainly_valid(
        node, {c: i for i, c in enumerate(classes)}, {n: i for i, n in enumerate(names)}
    )
    validator = model_schema.json_validator(model_schema._node_schema(names, classes))
    assert not quick or validator.is_valid(node)


# ---- examples CSVs -------------------------------------------------------------------------------------------
TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=200)  # anything UTF-8 can hold
CELLS = st.one_of(
    st.floats().map(repr),
    st.integers(-5, 5).map(str),
    st.sampled_from([*MISSING, "inf", "-inf", "Infinity", "1e999", "-nan", "nan(1)", "1_0", " 2 ", '"3"', "x", "\x00"]),
    st.sampled_from(ACTION_NAMES),
    st.text(max_size=5),
)


def check_examples(path: Path) -> None:
    try:
        data = read_examples(path)
    except InputError as exc:
        assert str(exc).startswith(str(path))
        return
    assert len(data) == len(data.X) == len(data.fields) == len(data.steps) > 0
    assert data.X.shape[1] == len(data.feature_names) == len(set(data.feature_names))
    assert not np.isinf(data.X).any(), "missing is NaN; nothing infinite gets through"
    assert set(data.y) <= set(ACTION_NAMES)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@fuzz(300)
@given(TEXT)
def test_random_text_as_examples(scratch: Path, text: str) -> None:
    path = scratch / "random.csv"
    path.write_text(text, encoding="utf-8")
    check_examples(path)


@fuzz(300)
@given(
    st.lists(st.sampled_from(["field", "step", "a", "b", "action", "", "a "]), min_size=1, max_size=6),
    st.lists(st.lists(CELLS, max_size=6), max_size=6),
)
def test_random_rows_as_examples(scratch: Path, header: list[str], rows: list[list[str]]) -> None:
    path = scratch / "rows.csv"
    path.write_text("\n".join(",".join(r) for r in [header, *rows]) + "\n", encoding="utf-8")
    check_examples(path)
