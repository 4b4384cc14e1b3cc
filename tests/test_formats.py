"""Every file format planlearn writes has one owner: the module that names its version (``FORMAT``) and reads and
writes it; no other module spells the format out."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

from planlearn.formats import SavedJson

SRC = Path(__file__).resolve().parents[1] / "src"
FORMAT_TEXT = re.compile(r"^planlearn\.[a-z][a-z.\-]*/\d+$")

# The formats and their owners. A format of a new kind of result is added here, with its module.
OWNERS = {
    "planlearn.terrain.evaluation/2": "planlearn.terrain.control.evaluation",
    "planlearn.terrain.tree/1": "planlearn.terrain.learning.model_schema",
    "planlearn.terrain.recipe-report/1": "planlearn.terrain.cloning.report",
    "planlearn.gait.attempt/1": "planlearn.gait.learning.attempt",
    "planlearn.gait.experiment/1": "planlearn.gait.learning.experiment",
    "planlearn.gait.comparison/1": "planlearn.gait.learning.comparison",
    "planlearn.gait.space-report/1": "planlearn.gait.learning.analysis",
    "planlearn.hardware.robot-run/1": "planlearn.hardware.run_state",
}


def _module(path: Path) -> str:
    return ".".join(path.relative_to(SRC).with_suffix("").parts)


def _spelled(path: Path) -> set[str]:
    """The format names a module spells out in code (docstrings, which may name a format, left out)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstrings = {id(n.body[0].value) for n in ast.walk(tree)
                  if isinstance(n, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef) and n.body
                  and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}  # fmt: skip
    return {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
            and id(n) not in docstrings and FORMAT_TEXT.match(n.value)}  # fmt: skip


def test_each_format_is_spelled_out_by_its_owner_alone() -> None:
    spelled: dict[str, set[str]] = {}
    for path in sorted((SRC / "planlearn").rglob("*.py")):
        for name in _spelled(path):
            spelled.setdefault(name, set()).add(_module(path))
    assert set(spelled) == set(OWNERS), "a format not listed here, or one no module writes"
    for name, modules in spelled.items():
        assert modules == {OWNERS[name]}, f"{name} is spelled out by {sorted(modules)}, its owner is {OWNERS[name]}"


def test_each_owner_names_its_format_and_each_saved_result_has_one() -> None:
    for module in set(OWNERS.values()):
        importlib.import_module(module)  # every result class is defined by now
    results = _subclasses(SavedJson)
    for name, module in OWNERS.items():
        named = {getattr(importlib.import_module(module), "FORMAT", None)}
        named |= {cls.FORMAT for cls in results if cls.__module__ == module}
        assert name in named, f"{module} does not name {name}"
    formats = {cls.FORMAT for cls in results}
    assert formats <= set(OWNERS), sorted(formats - set(OWNERS))


def _subclasses(cls: type) -> set[type]:
    out = set()
    for sub in cls.__subclasses__():
        out |= {sub} | _subclasses(sub)
    return {c for c in out if hasattr(c, "FORMAT")}
