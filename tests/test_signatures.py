"""No ``dict[str, Any]`` in a public signature: a public function's or method's parameters and return, a public
class's fields (a dataclass's fields are its constructor's parameters) and a public module-level alias say what
their dicts hold — JSON (``JsonObject``), a ``TypedDict``, ``dict[str, float]``. The one exception is Gymnasium's
``reset(options=...)``, whose signature the environments override and must keep (Liskov)."""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
LOOSE = re.compile(r"\b(?:typing\.)?(?:dict|Dict)\[\s*str\s*,\s*(?:typing\.)?Any\s*\]")

# (module, qualified name, parameter): Gymnasium's Env.reset declares ``options: dict[str, Any] | None``.
ALLOWED = {
    ("planlearn.envs.biped", "BipedWalkEnv.reset", "options"),
    ("planlearn.envs.stepfield", "StepFieldEnv.reset", "options"),
}


def _public(name: str) -> bool:
    return not name.startswith("_") or (name.startswith("__") and name.endswith("__"))


def _module(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _statements(body: list[ast.stmt]) -> Iterator[ast.stmt]:
    """The statements of a module or class body, those inside ``if``/``try``/``with`` blocks included."""
    for node in body:
        yield node
        if isinstance(node, ast.If | ast.With):
            yield from _statements(node.body)
            yield from _statements(getattr(node, "orelse", []))
        elif isinstance(node, ast.Try):
            for block in (node.body, node.orelse, node.finalbody, *(h.body for h in node.handlers)):
                yield from _statements(block)


def _function(node: ast.FunctionDef | ast.AsyncFunctionDef, qual: str) -> Iterator[tuple[str, str, ast.expr | None]]:
    a = node.args
    for arg in (*a.posonlyargs, *a.args, *a.kwonlyargs, *([a.vararg] if a.vararg else []),
                *([a.kwarg] if a.kwarg else [])):  # fmt: skip
        yield qual, arg.arg, arg.annotation
    yield qual, "return", node.returns


def _annotations(body: list[ast.stmt], prefix: str, in_class: bool) -> Iterator[tuple[str, str, ast.expr | None]]:
    """(qualified name, parameter or field, annotation) for every public signature in ``body``."""
    for node in _statements(body):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and _public(node.name):
            yield from _function(node, prefix + node.name)
        elif isinstance(node, ast.ClassDef) and _public(node.name):
            yield from _annotations(node.body, f"{prefix}{node.name}.", in_class=True)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and _public(node.target.id):
            alias = ast.unparse(node.annotation).endswith("TypeAlias")
            if alias:
                yield prefix + node.target.id, "alias", node.value
            elif in_class:
                yield prefix + node.target.id, "field", node.annotation
        elif not in_class and isinstance(node, ast.Assign) and node.value is not None:
            for target in node.targets:  # ``Settings = dict[str, Any]``: an alias without its annotation
                if isinstance(target, ast.Name) and _public(target.id):
                    yield prefix + target.id, "alias", node.value


def _loose() -> dict[tuple[str, str, str], str]:
    """(module, qualified name, part) → annotation, for every public signature with a loose dict."""
    found = {}
    for path in sorted((SRC / "planlearn").rglob("*.py")):
        module = _module(path)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for qual, part, annotation in _annotations(tree.body, "", in_class=False):
            text = "" if annotation is None else ast.unparse(annotation)
            if LOOSE.search(text):
                found[(module, qual, part)] = text
    return found


def loose_signatures() -> list[str]:
    return [f"{m}.{q} ({p}): {text}" for (m, q, p), text in _loose().items() if (m, q, p) not in ALLOWED]


def test_no_dict_of_any_in_a_public_signature() -> None:
    found = loose_signatures()
    assert not found, "say what the dict holds (JsonObject, a TypedDict, dict[str, float]):\n" + "\n".join(found)


def test_the_exception_is_still_gymnasiums() -> None:
    """Each allowed signature still overrides Gymnasium's with its loose dict (else it leaves ``ALLOWED``)."""
    assert not ALLOWED - set(_loose()), ALLOWED - set(_loose())


def test_the_check_sees_what_it_is_for() -> None:
    """The walk finds a loose dict in each place a public signature can hold one, and only there."""
    source = (
        "from typing import Any, TypeAlias\n"
        "Settings: TypeAlias = 'dict[str, Any]'\n"
        "Loose = dict[str, Any]\n"
        "def public(a: dict[str, Any], *, b: int) -> Dict[str, Any]: ...\n"
        "def _private(a: dict[str, Any]) -> dict[str, Any]: ...\n"
        "class Result:\n"
        "    params: dict[str, Any]\n"
        "    def __init__(self, env: dict[str, typing.Any] | None) -> None: ...\n"
        "    def _helper(self) -> dict[str, Any]: ...\n"
        "class _Hidden:\n"
        "    def run(self) -> dict[str, Any]: ...\n"
        "DEFAULTS = {'a': 1}\n"
        "TABLE: dict[str, Any] = {}\n"  # a constant, not a signature
    )
    hits = [(q, p) for q, p, ann in _annotations(ast.parse(source).body, "", False)
            if ann is not None and LOOSE.search(ast.unparse(ann))]  # fmt: skip
    assert hits == [("Settings", "alias"), ("Loose", "alias"), ("public", "a"), ("public", "return"),
                    ("Result.params", "field"), ("Result.__init__", "env")]  # fmt: skip
