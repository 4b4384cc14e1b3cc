"""Weka's J48 (C4.5 revision 8) through ``python-weka-wrapper3``, parsed into planlearn's ``TreeModel``.

Optional: ``pip install 'planlearn[weka]'`` (JPype + Weka's jars) and a JDK. Weka runs in a spawned child process
(a JVM's threads do not survive the ``fork`` that the parallel evaluation uses). J48's textual tree is parsed
(``parse_j48``) into the same JSON form as the scikit-learn tree; its thresholds are the printed ones (6 decimals).
J48 splits an instance with a missing value fractionally across both branches; in the JSON form missing values go
to the branch that held more training weight.
"""

from __future__ import annotations

import os
import re
import shutil
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.errors import MissingDependencyError, PlanlearnError
from planlearn.terrain.learning.model_schema import TreeNode
from planlearn.terrain.learning.trees import TreeModel, tree_from_nodes

_J48_LINE = re.compile(r"^(?P<bars>(?:\|\s+)*)(?P<attr>.+?) (?P<op><=|>) (?P<value>\S+)(?:: (?P<leaf>.+))?$")
_J48_LEAF = re.compile(r"^(?P<cls>.+?) \((?P<n>[-\d.Ee]+)(?:/(?P<err>[-\d.Ee]+))?\)$")


def _j48_body(text: str) -> list[str]:
    lines = text.splitlines()
    try:
        start = next(i for i, ln in enumerate(lines) if ln.startswith("-----")) + 1
    except StopIteration:
        raise ValueError("not a J48 tree: no '------' line under the title") from None
    body = []
    for ln in lines[start:]:
        if ln.startswith("Number of Leaves"):
            break
        if ln.strip():
            body.append(ln.rstrip())
    return body


def parse_j48(text: str, feature_names: Sequence[str], classes: Sequence[str]) -> TreeModel:
    """Parse J48's printed tree into a ``TreeModel`` (distributions from the printed leaf weights: the leaf's
    class gets ``n − errors``; the errors are spread evenly over the other classes, since J48 prints no more)."""
    body = _j48_body(text)
    names, cls = list(feature_names), list(classes)
    nodes: list[TreeNode] = []

    def leaf(spec: str) -> int:
        m = _J48_LEAF.match(spec.strip())
        if m is None or m["cls"] not in cls:
            raise ValueError(f"bad J48 leaf {spec!r}")
        n, err = float(m["n"]), float(m["err"] or 0.0)
        dist = np.full(len(cls), err / max(len(cls) - 1, 1))
        dist[cls.index(m["cls"])] = n - err
        nodes.append({"feature": -1, "label": cls.index(m["cls"]), "dist": dist})
        return len(nodes) - 1

    if len(body) == 1 and body[0].startswith(":"):  # a single leaf: ": forward (12.0/3.0)"
        leaf(body[0][1:])
    else:
        pos = 0

        def parse(depth: int) -> int:
            nonlocal pos
            first = _J48_LINE.match(body[pos])
            if first is None or first["bars"].count("|") != depth or first["op"] != "<=":
                raise ValueError(f"unexpected J48 line {body[pos]!r}")
            me = len(nodes)
            nodes.append({"feature": names.index(first["attr"]), "threshold": float(first["value"])})
            pos += 1
            nodes[me]["left"] = leaf(first["leaf"]) if first["leaf"] else parse(depth + 1)
            second = _J48_LINE.match(body[pos]) if pos < len(body) else None
            if second is None or second["attr"] != first["attr"] or second["op"] != ">":
                raise ValueError(f"expected '{first['attr']} > …' at J48 line {pos + 1}")
            pos += 1
            nodes[me]["right"] = leaf(second["leaf"]) if second["leaf"] else parse(depth + 1)
            return me

        parse(0)
    return tree_from_nodes(nodes, names, cls, learner="j48", input_dtype="float64")


def weka_available() -> str | None:
    """``None`` when J48 can run here, else why not."""
    try:
        import weka.core.jvm  # noqa: F401
    except ImportError:
        return "python-weka-wrapper3 is not installed (pip install 'planlearn[weka]'; it needs a JDK)"
    if shutil.which("java") is None and "JAVA_HOME" not in os.environ:
        return "no Java runtime found (python-weka-wrapper3 needs a JDK)"
    return None


def _start_jvm() -> None:
    import logging

    import weka.core.jvm as jvm

    if not jvm.started:
        jvm.start(packages=False, logging_level=logging.WARNING)  # once per process: JPype cannot restart a JVM


def _weka_job(
    X: np.ndarray,
    y: list[float],
    names: tuple[str, ...],
    classes: list[str],
    options: list[str],
    test: np.ndarray | None,
) -> tuple[str, list[int]]:
    """In a child process: build J48, return its printed tree and (optionally) its predictions on ``test``."""
    # This process only runs Weka; its JVM logs harmless native-library warnings (netlib's ARPACK) to stderr.
    # Errors still come back as exceptions through the future.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    _start_jvm()
    from weka.classifiers import Classifier

    try:
        clf = Classifier(classname="weka.classifiers.trees.J48", options=options)
        clf.build_classifier(_instances(X, y, names, classes))
        predicted = []
        if test is not None:
            test_set = _instances(test, [0.0] * len(test), names, classes)
            predicted = [int(clf.classify_instance(inst)) for inst in test_set]
    except Exception as e:  # a Java exception cannot cross back to the parent by pickle: its message can
        raise RuntimeError(f"Weka's J48 failed: {e}") from None
    return str(clf), predicted


def j48_refuses(y: np.ndarray) -> str | None:
    """Why J48 cannot learn from these labels (Weka refuses a single class), or None."""
    classes = sorted(set(map(str, y)))
    if len(classes) < 2:
        return f"the examples name one action only ({', '.join(classes) or 'none'}); Weka's J48 needs two at least"
    return None


def _in_fresh_process(*args: Any) -> tuple[str, list[int]]:
    """Weka runs in a spawned process: a JVM's threads do not survive ``fork``, and the evaluation forks its
    workers after training (a JVM in this process hung every forked worker)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        return pool.submit(_weka_job, *args).result()


@dataclass
class J48Learner:
    """Weka's J48: ``confidence`` is ``-C`` (pruning confidence), ``min_instances`` is ``-M``."""

    confidence: float = knob(0.25, above=0.0, below=1.0)
    """J48's pruning confidence (``-C``): the smaller, the more it prunes."""
    min_instances: int = knob(3, low=1, high=1_000_000)
    """Examples a leaf holds at least (``-M``)."""

    def __post_init__(self) -> None:
        check_knobs(self)

    def _run(
        self, X: np.ndarray, y: np.ndarray, names: Sequence[str], test: np.ndarray | None
    ) -> tuple[list[str], str, list[int]]:
        why = weka_available()
        if why is not None:
            raise MissingDependencyError(f"the J48 learner: {why}")
        refused = j48_refuses(y)
        if refused is not None:
            raise PlanlearnError(f"the J48 learner: {refused}")
        classes = sorted(set(map(str, y)))
        labels = [float(classes.index(str(c))) for c in y]
        options = ["-C", str(self.confidence), "-M", str(self.min_instances)]
        text, predicted = _in_fresh_process(np.asarray(X, dtype=np.float64), labels, tuple(names), classes, options,
                                            None if test is None else np.asarray(test, dtype=np.float64))  # fmt: skip
        return classes, text, predicted

    def fit(self, X: np.ndarray, y: np.ndarray, feature_names: Sequence[str]) -> J48Learner:
        classes, self.text_, _ = self._run(X, y, feature_names, None)
        self.classes_, self.feature_names_ = classes, tuple(feature_names)
        self._train = (np.asarray(X, dtype=np.float64), np.asarray(y))
        model = parse_j48(self.text_, feature_names, classes)
        self.model_ = replace(model, params={"confidence": self.confidence, "min_instances": self.min_instances})
        return self

    def weka_predict(self, X: np.ndarray) -> np.ndarray:
        """Weka's own predictions (NaN is Weka's missing value), to check the parsed tree against. J48 is
        deterministic, so it is rebuilt from the same training data in the child process."""
        train_X, train_y = self._train
        classes, _, predicted = self._run(train_X, train_y, self.feature_names_, X)
        return np.array([classes[i] for i in predicted])


def _instances(X: np.ndarray, y: Sequence[float], names: Sequence[str], classes: Sequence[str]) -> Any:
    """A Weka data set: numeric attributes named after the features, the action as the nominal class (last)."""
    from weka.core.dataset import Attribute, Instance, Instances

    atts = [Attribute.create_numeric(n) for n in names]
    atts.append(Attribute.create_nominal("action", list(classes)))
    data = Instances.create_instances("terrain", atts, len(y))
    for row, label in zip(X, y, strict=True):
        data.add_instance(Instance.create_instance([*row.tolist(), label]))  # NaN is Weka's missing value
    data.class_is_last()
    return data
