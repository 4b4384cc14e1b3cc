"""The layout is the architecture: floors import only the floors below them, no import cycles (deferred imports
count), no module over 400 lines, argparse only in ``cli/``, ``__main__`` only where the docs say, one GL choice,
and docs/architecture.md lists every module with its job."""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = SRC / "planlearn"
MAX_LINES = 400


def module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for n in ast.walk(node))
    return skip


def imports_of(name: str) -> set[str]:
    """The planlearn modules ``name`` imports, at any depth of the file (TYPE_CHECKING blocks aside)."""
    path = modules()[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_nodes(tree)
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        for t in targets:
            while t and t not in modules():
                t = t.rpartition(".")[0]
            if t and t != name:
                found.add(t)
    return found


def _is_package(name: str) -> bool:
    return modules()[name].name == "__init__.py"


def graph() -> dict[str, set[str]]:
    """Import edges between modules; edges into package faces (``__init__``) are left out, as the import-graph
    tool does: a face re-exports, so importing it is not a dependency on the importer's own package."""
    return {m: {t for t in imports_of(m) if not _is_package(t)} for m in modules() if not _is_package(m)}


def test_no_import_cycles() -> None:
    g = graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    cycles: list[list[str]] = []

    def strong(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in g[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in g:
        if v not in index:
            strong(v)
    assert not cycles, f"import cycles: {cycles}"


def test_no_module_over_400_lines() -> None:
    big = {n: len(p.read_text().splitlines()) for n, p in modules().items()}
    assert not {n: k for n, k in big.items() if k > MAX_LINES}


def _room(name: str) -> str:
    """The room a module is in: ``gait``, ``terrain.world``, ``errors``, …; ``planlearn`` for the package itself."""
    parts = name.split(".")
    if len(parts) == 1:
        return "planlearn"
    if parts[1] in ("terrain", "gait") and len(parts) > 2:
        return f"{parts[1]}.{parts[2]}"
    return parts[1]


# What each room may import besides itself. The floors: ground ← the two systems ← around them ← the edges.
GROUND = {"errors", "io", "formats", "config", "locks", "records", "search", "parallel", "sim", "toml_table", "_lazy",
          "_version", "interrupts"}  # fmt: skip
TERRAIN_ROOMS = ["terrain.world", "terrain.learning", "terrain.control", "terrain.cloning"]
GAIT_ROOMS = ["gait.language", "gait.planning", "gait.robots", "gait.learning"]
GAIT = {"gait", *GAIT_ROOMS}
ALLOWED: dict[str, set[str]] = {
    "_lazy": set(),
    "_version": set(),
    "errors": set(),
    "io": {"errors"},
    "formats": {"errors", "io"},
    "config": set(),
    "locks": {"errors", "io"},
    "interrupts": {"errors"},
    "records": {"io"},
    "search": set(),
    "parallel": {"errors", "interrupts"},
    "sim": {"errors"},
    "toml_table": {"errors"},
    **{room: GROUND | {"gait"} | set(GAIT_ROOMS[:i]) for i, room in enumerate(GAIT_ROOMS)},
    "gait": GROUND | set(GAIT_ROOMS),
    "hardware": GROUND | GAIT,  # the real robot: the plan controller's interface, above the simulated biped
    **{room: GROUND | {"terrain"} | set(TERRAIN_ROOMS[:i]) for i, room in enumerate(TERRAIN_ROOMS)},
    "terrain": GROUND | set(TERRAIN_ROOMS),
    "envs": GROUND | GAIT | {"terrain"} | set(TERRAIN_ROOMS),
    "interop": GROUND | GAIT | {"terrain"} | set(TERRAIN_ROOMS),
    "viz": GROUND | GAIT | {"terrain"} | set(TERRAIN_ROOMS),
    "bench": GROUND | GAIT | {"hardware", "terrain", "envs", "interop", "viz", "ros"} | set(TERRAIN_ROOMS),
    "ros": GROUND | {"terrain"} | set(TERRAIN_ROOMS),  # ROS 2 for the rover: only the CLI imports it
    "cli": GROUND | GAIT | {"hardware", "terrain", "envs", "interop", "viz", "bench", "ros"} | set(TERRAIN_ROOMS),
    "__main__": {"cli"},
}


def test_each_floor_imports_only_the_floors_below() -> None:
    wrong = []
    for name in modules():
        if name == "planlearn":
            continue
        room = "__main__" if name.endswith("__main__") else _room(name)
        allowed = ALLOWED[room] | {room}
        for target in imports_of(name):
            if _room(target) not in allowed:
                wrong.append(f"{name} imports {target}")
    assert not wrong, "\n".join(wrong)


def test_gait_and_terrain_never_import_each_other() -> None:
    for name in modules():
        room = _room(name)
        if room.startswith("gait"):
            assert not any(_room(t).startswith("terrain") for t in imports_of(name)), name
        if room.startswith("terrain"):
            assert not any(_room(t).startswith("gait") for t in imports_of(name)), name


def _sources() -> Iterator[tuple[str, Path, str]]:
    for name, path in modules().items():
        yield name, path, path.read_text(encoding="utf-8")


def test_argparse_only_in_the_cli() -> None:
    users = [n for n, _, text in _sources() if re.search(r"^\s*(import argparse|from argparse)", text, re.M)]
    assert all(n.startswith("planlearn.cli.") for n in users), users


def test_main_only_in_the_main_modules() -> None:
    guarded = [n for n, _, text in _sources() if '__name__ == "__main__"' in text or "__name__ == '__main__'" in text]
    assert not guarded, f"if __name__ == '__main__' blocks: {guarded}"
    mains = sorted(n for n in modules() if n.endswith("__main__"))
    assert mains == ["planlearn.__main__", "planlearn.bench.__main__"]


def test_one_gl_choice_and_one_renderer() -> None:
    render = "planlearn.sim.render"
    sets_gl = re.compile(r"environ\[[\"']MUJOCO_GL[\"']\]\s*=|setdefault\([\"']MUJOCO_GL|putenv\([\"']MUJOCO_GL")
    for name, _, text in _sources():
        if name == render:
            continue
        assert not sets_gl.search(text), f"{name} chooses a GL back-end: only {render} does"
        for constructor in ("mujoco.Renderer(", "MjrContext(", "GLContext("):
            assert constructor not in text, f"{name} renders by itself ({constructor}): use {render}"


def test_one_controller_registry() -> None:
    """Only the controllers module says which controllers exist; the others take its registry."""
    for name, _, text in _sources():
        if name == "planlearn.terrain.control.controllers":
            continue
        assert not re.search(r"^CONTROLLERS\s*[:=]", text, re.M), name
        assert "default_rng([seed, zlib.crc32" not in text, f"{name} seeds a random controller of its own"


# ---- docs/architecture.md lists every module --------------------------------------------------------------------
def documented() -> dict[str, str]:
    """Path (relative to src/, '/' for packages) → job, from the block after 'Every module and its one job'."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    block = text.split("## Every module and its one job", 1)[1].split("```text", 1)[1].split("```", 1)[0]
    out: dict[str, str] = {}
    stack: list[str] = []
    for line in block.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        assert indent % 2 == 0, f"odd indent in docs/architecture.md: {line!r}"
        name, _, job = line.strip().partition(" ")
        depth = indent // 2
        stack = stack[:depth]
        path = "/".join([*stack, name])
        out[path] = job.strip()
        if name.endswith("/"):
            stack.append(name.rstrip("/"))
    return out


def actual() -> set[str]:
    found = set()
    for p in PACKAGE.rglob("*"):
        if "__pycache__" in p.parts or p.name == "__init__.py":
            continue
        rel = p.relative_to(SRC).as_posix()
        if p.is_dir():
            found.add(rel + "/")
        elif p.suffix == ".py" or p.name == "py.typed":
            found.add(rel)
        # data files (XML models, domains) live in their documented folders
    found.add("planlearn/")
    return found


def test_architecture_lists_every_module_with_its_job() -> None:
    docs = documented()
    listed = set(docs)
    missing, stale = sorted(actual() - listed), sorted(listed - actual())
    assert not missing, f"modules not in docs/architecture.md: {missing}"
    assert not stale, f"docs/architecture.md lists what is not there: {stale}"
    assert all(docs.values()), [p for p, job in docs.items() if not job]


@pytest.mark.parametrize("package", ["gait", "terrain", "sim", "envs", "viz", "interop", "ros"])
def test_each_package_has_a_public_surface(package: str) -> None:
    import importlib

    mod = importlib.import_module(f"planlearn.{package}")
    public = getattr(mod, "__all__", None)
    assert public, f"planlearn.{package} has no __all__"
    assert all(hasattr(mod, n) for n in public), [n for n in public if not hasattr(mod, n)]
