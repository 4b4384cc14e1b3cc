"""The tree model's JSON form (``planlearn.terrain.tree/1``) as a JSON Schema, and its reader.

``MODEL_SCHEMA`` is the document (what ``model_to_json`` writes); ``NODE_SCHEMA`` is one node of the tree, which the
reader checks node by node from an explicit stack rather than as one recursive schema: a recursive check (the
schema's or the reader's) would overflow Python's stack on a deep enough file, and node by node each error names the
JSON path of its node. Per model the node schema also learns which names ``feature`` and ``class`` may take.

What a schema cannot say is checked in code: numbers finite (a Python NaN passes ``minimum``), the depth (at most
``MAX_DEPTH`` levels below the root) and size (at most ``MAX_NODES`` nodes), and the ``leaves`` and ``depth`` a file
states against the tree it holds. A trained tree is far inside both limits (the benchmark's is 14 deep, 317 nodes).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from copy import deepcopy
from typing import Any, Literal, Required, TypedDict

import numpy as np

from planlearn.errors import InputError
from planlearn.io import JsonObject, JsonValue, describe, json_path, json_validator, schema_error
from planlearn.terrain.world.rover import ACTION_NAMES

FORMAT = "planlearn.terrain.tree/1"  # the model files' format since the first release (the module has moved since)
MAX_DEPTH = 500  # levels below the root; read_json's MAX_JSON_DEPTH (600) leaves room for the levels above the tree
MAX_NODES = 1_000_000  # ~200 MB of JSON: far past any tree trained on planlearn's examples

# A training weight: sample counts (fractional with class weights). The cap keeps a node's sum of its leaves' weights
# finite (1e6 nodes × 1e15) and is far past any data set.
MAX_WEIGHT = 1e15
_COUNT: JsonObject = {
    "type": "number",
    "minimum": 0,
    "maximum": MAX_WEIGHT,
    "description": "a training weight (0 to 1e15)",
}
_SPLIT_KEYS = ("feature", "threshold", "missing", "left", "right")

MODEL_SCHEMA: JsonObject = {
    "type": "object",
    "description": "a tree model (an object)",
    "required": ["format", "learner", "input_dtype", "feature_names", "classes", "tree"],
    "additionalProperties": False,
    "properties": {
        "format": {"const": FORMAT, "description": json.dumps(FORMAT)},
        "learner": {"type": "string", "minLength": 1, "description": "the learner's name (a string)"},
        "params": {"type": "object", "description": "the learner's hyperparameters (an object)"},
        "provenance": {"type": "object", "description": "how the tree was made: command, data, figures (an object)"},
        # sklearn compares float32(x) <= threshold, J48 doubles: nothing else is ever written
        "input_dtype": {"enum": ["float32", "float64"], "description": '"float32" or "float64"'},
        "feature_names": {
            "type": "array",
            "uniqueItems": True,
            "items": {"type": "string", "description": "a feature name (a string)"},
            "description": "distinct feature names (an array of strings)",
        },
        "classes": {
            "type": "array",
            "minItems": 1,
            "uniqueItems": True,
            "items": {
                "enum": list(ACTION_NAMES),
                "description": f"one of the rover's actions ({', '.join(ACTION_NAMES)})",
            },
            "description": "distinct actions of the rover (a non-empty array)",
        },
        "leaves": {"type": "integer", "minimum": 1, "description": "the number of leaves (a positive integer)"},
        "depth": {"type": "integer", "minimum": 0, "description": "the tree's depth (a non-negative integer)"},
        "tree": {"type": "object", "description": "the root node (an object)"},
    },
}

NODE_SCHEMA: JsonObject = {
    "type": "object",
    "description": "a tree node (an object)",
    "required": ["class", "distribution"],
    "additionalProperties": False,
    # a split has all five keys, a leaf none of them
    "dependentRequired": {key: [k for k in _SPLIT_KEYS if k != key] for key in _SPLIT_KEYS},
    "properties": {
        "class": {"type": "string", "description": "one of the model's classes"},  # the enum is per model
        "samples": _COUNT,
        "distribution": {
            "type": "object",
            "propertyNames": {"type": "string", "description": "keys among the model's classes"},
            "additionalProperties": _COUNT,
            "description": "the training weight per class (an object)",
        },
        "feature": {"type": "string", "description": "one of the model's feature_names"},  # the enum is per model
        # sklearn's missing-against-present splits have threshold +inf, written as the string "inf"
        "threshold": {
            "type": ["number", "string"],
            "if": {"type": "string"},
            "then": {"const": "inf", "description": 'a finite number or "inf"'},
            "description": 'a finite number or "inf"',
        },
        "missing": {"enum": ["left", "right"], "description": '"left" or "right"'},
        "left": {"type": "object", "description": "a tree node (an object)"},
        "right": {"type": "object", "description": "a tree node (an object)"},
    },
}


class TreeNode(TypedDict, total=False):
    """One node as ``trees.tree_from_nodes`` takes it, children by their index in pre-order: a split's ``feature``
    index, ``threshold``, ``left``, ``right`` and optionally ``missing_left`` and ``label``; a leaf's ``feature`` −1,
    ``label`` (the class index it decides) and ``dist`` (its training weight per class)."""

    feature: Required[int]
    threshold: float
    left: int
    right: int
    missing_left: bool
    label: int
    dist: np.ndarray


_Side = Literal["tree", "left", "right"]  # where a node hangs: the root, or its parent's side


def _listed(names: Sequence[str], limit: int = 8) -> str:
    shown = ", ".join(names[:limit])
    return shown + (f", … ({len(names)} in all)" if len(names) > limit else "")


def _node_schema(names: Sequence[str], classes: Sequence[str]) -> JsonObject:
    schema: dict[str, Any] = deepcopy(NODE_SCHEMA)  # the keys below are NODE_SCHEMA's own
    props = schema["properties"]
    props["class"] |= {"enum": list(classes), "description": f"one of the model's classes ({_listed(classes)})"}
    props["distribution"]["propertyNames"]["enum"] = list(classes)
    props["feature"] |= {"enum": list(names), "description": f"one of the model's feature_names ({_listed(names)})"}
    return schema


def _finite(value: Any) -> float | None:
    """The value as a float if it is a finite number (an integer too large for a float is not)."""
    try:
        f = float(value)
    except (OverflowError, TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


_LEAF_KEYS = frozenset({"class", "samples", "distribution"})
_SPLIT_NODE_KEYS = _LEAF_KEYS | frozenset(_SPLIT_KEYS)


def _count(value: Any) -> bool:
    return type(value) in (float, int) and 0 <= value <= MAX_WEIGHT  # NaN fails here (left to the schema, _finite)


def _plainly_valid(node: Any, classes: dict[str, int], features: dict[str, int]) -> bool:
    """True only for a node in the form ``model_to_json`` writes that ``NODE_SCHEMA`` accepts: a quick path (the
    schema costs ~0.2 ms a node). Anything else goes to the schema, which alone decides; this may refuse what the
    schema accepts, never the other way round (a test checks)."""
    if type(node) is not dict or not (node.keys() == _LEAF_KEYS or node.keys() == _SPLIT_NODE_KEYS):
        return False
    dist = node["distribution"]
    if not (type(node["class"]) is str and node["class"] in classes and _count(node["samples"]) and type(dist) is dict):
        return False
    if not all(type(c) is str and c in classes and _count(w) for c, w in dist.items()):
        return False
    if len(node) == len(_LEAF_KEYS):
        return True
    threshold = node["threshold"]
    return (
        type(node["feature"]) is str
        and node["feature"] in features
        and (type(threshold) in (float, int) or threshold == "inf")
        and node["missing"] in ("left", "right")
        and type(node["left"]) is dict
        and type(node["right"]) is dict
    )


def check_document(obj: Any, where: str) -> tuple[list[str], list[str]]:
    """The model's feature names and classes once the document's top level is valid (the tree is not read here)."""
    if not isinstance(obj, dict) or obj.get("format") != FORMAT:
        raise InputError(where, f'not a planlearn tree model (expected "format": "{FORMAT}")')
    error = schema_error(json_validator(MODEL_SCHEMA), obj, where)
    if error is not None:
        raise error
    return list(obj["feature_names"]), list(obj["classes"])


def read_nodes(
    tree: Mapping[str, JsonValue], names: Sequence[str], classes: Sequence[str], where: str
) -> list[TreeNode]:
    """The tree's nodes in pre-order, as ``trees.tree_from_nodes`` takes them; each is checked against the node
    schema, and any problem is an ``InputError`` naming ``where`` and the node's JSON path (``tree.left.right``)."""
    validator = json_validator(_node_schema(names, classes))
    feature_index = {n: i for i, n in enumerate(names)}
    class_index = {c: i for i, c in enumerate(classes)}
    nodes: list[TreeNode] = []
    parent: list[int] = []  # per node read: its parent's index (−1 at the root) and the side it hangs on
    side: list[_Side] = []

    def path(up: int, at: _Side, *below: str) -> list[str | int]:
        """The JSON path of the node on side ``at`` of node ``up``; built only for a message (it is O(depth))."""
        steps: list[str] = [at]
        while up >= 0:
            steps.append(side[up])
            up = parent[up]
        return [*reversed(steps), *below]

    def refuse(up: int, at: _Side, below: Sequence[str], problem: str) -> InputError:
        return InputError(where, f"{json_path(path(up, at, *below))}: {problem}")

    # (node, its depth, its parent's index, its side): right pushed before left, so nodes come off in pre-order
    stack: list[tuple[Any, int, int, _Side]] = [(tree, 0, -1, "tree")]
    while stack:
        node, depth, up, at = stack.pop()
        if depth > MAX_DEPTH:
            raise refuse(up, at, (), f"the tree is deeper than {MAX_DEPTH} levels")
        if len(nodes) >= MAX_NODES:
            raise refuse(up, at, (), f"the tree has more than {MAX_NODES} nodes")
        if not _plainly_valid(node, class_index, feature_index) and not validator.is_valid(node):
            raise schema_error(validator, node, where, path(up, at)) or refuse(up, at, (), "not a valid node")
        counts: list[tuple[tuple[str, ...], Any]] = [(("samples",), node.get("samples", 0))]
        counts += [(("distribution", c), w) for c, w in node["distribution"].items()]
        for key, value in counts:
            if _finite(value) is None:  # NaN and Infinity pass the schema's "minimum"
                raise refuse(up, at, key, f"expected a training weight (0 to 1e15), got {describe(value)}")
        me = len(nodes)
        parent.append(up)
        side.append(at)
        label = class_index[node["class"]]
        if "feature" not in node:
            dist = node["distribution"]
            nodes.append({"feature": -1, "label": label, "dist": np.array([float(dist.get(c, 0.0)) for c in classes])})
        else:
            threshold = math.inf if node["threshold"] == "inf" else _finite(node["threshold"])
            if threshold is None:
                got = describe(node["threshold"])
                raise refuse(up, at, ("threshold",), f'expected a finite number or "inf", got {got}')
            split: TreeNode = {"feature": feature_index[node["feature"]], "threshold": threshold}
            nodes.append(split | {"label": label, "missing_left": node["missing"] == "left"})
            stack.append((node["right"], depth + 1, me, "right"))
            stack.append((node["left"], depth + 1, me, "left"))
        if at != "tree":  # a child (the root alone is at "tree", with no parent: up −1)
            nodes[up][at] = me
    return nodes


def check_stated_size(obj: Mapping[str, JsonValue], leaves: int, depth: int, where: str) -> None:
    """The ``leaves`` and ``depth`` a file states (informational, but a mismatch means an edited or cut tree)."""
    for key, actual in (("leaves", leaves), ("depth", depth)):
        if key in obj and obj[key] != actual:
            raise InputError(where, f"{key}: the file says {obj[key]}, but its tree has {actual}")


def feature_mismatch(model: Sequence[str], extracted: Sequence[str]) -> str:
    """Why a model trained on the features ``model`` cannot take the features ``extracted`` (the first differences)."""
    have, want = set(extracted), set(model)
    missing = [n for n in model if n not in have]
    extra = [n for n in extracted if n not in want]
    parts = [f"the model was trained on {len(model)} features, but the feature configuration extracts {len(extracted)}"]
    if missing:
        parts.append(f"not extracted: {_listed(missing, 3)}")
    if extra:
        parts.append(f"not in the model: {_listed(extra, 3)}")
    if not missing and not extra:  # the same names: another order (or a name twice)
        pairs = enumerate(zip(model, extracted, strict=False))
        i = next((i for i, (a, b) in pairs if a != b), min(len(model), len(extracted)))
        ours = repr(model[i]) if i < len(model) else "nothing"
        theirs = repr(extracted[i]) if i < len(extracted) else "nothing"
        parts.append(f"the same names in another order (feature {i + 1}: the model's {ours}, extracted {theirs})")
    return "; ".join(parts) + " (train on this configuration's examples, or use the configuration it was trained with)"
