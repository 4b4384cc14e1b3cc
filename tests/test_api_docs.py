"""The API reference documents every public name it renders: each function and method says what its arguments are
(``Args:``) and what it returns (``Returns:``), in the Google style the site renders.

The pages under docs/reference/api/ name the modules they render (``::: planlearn.gait``); each module's ``__all__``
is what its page shows. For every public function there, and every public method a public class defines itself
(inherited ones are documented where they are defined; dunder methods are not rendered), the docstring needs an
``Args:`` section naming every parameter besides self/cls when there are any, and a ``Returns:`` section (``Yields:``
for a generator) when its annotated result is not None. A class documents its constructor's parameters (the site
merges ``__init__`` into the class) and properties need a one-line summary. Only a name's own docstring counts: the
site does not show one inherited from a base class.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Protocol

import pytest

PAGES = Path(__file__).resolve().parents[1] / "docs" / "reference" / "api"

# Public names whose docstrings are still to be written. Each is checked as soon as it leaves this set, and the test
# fails while a name here already passes, so the set cannot go stale.
PENDING: frozenset[str] = frozenset()

# Names in modules already at the 400-line limit, where docstrings alone cannot hold every section: each has a
# one-line summary, or none, until its module is split (the same rule as PENDING: out of the set once it passes).
# The Dynamixel robot's readings beyond the robot interface mirror the simulated robot's.
AT_LINE_LIMIT: frozenset[str] = frozenset({
    "planlearn.hardware.dynamixel.DynamixelRobot.foot_force",
    "planlearn.hardware.dynamixel.DynamixelRobot.joint_angle",
    "planlearn.hardware.dynamixel.DynamixelRobot.quantity",
    "planlearn.hardware.dynamixel.DynamixelRobot.setpoints_reached",
    "planlearn.hardware.dynamixel.DynamixelRobot.targets",
})  # fmt: skip

# A class that implements a protocol the pages render too: the protocol's docstrings give each member's sections,
# and the implementation's own needs its one-line summary (the site shows both, each under its class).
IMPLEMENTS: dict[str, str] = {
    "planlearn.hardware.dynamixel.DynamixelRobot": "planlearn.gait.robots.interface.RobotInterface",
}

_NO_RESULT = {"None", "NoReturn", "Never"}
_SECTION = re.compile(r"^(\w[\w ]*):\s*$")
_ARG = re.compile(r"^(\*{0,2}\w+)\s*(\([^)]*\))?:")


def rendered_modules() -> list[str]:
    """The modules the API pages render, in page order."""
    names = []
    for page in sorted(PAGES.glob("*.md")):
        names += re.findall(r"^:::\s+(\S+)", page.read_text(encoding="utf-8"), flags=re.MULTILINE)
    return list(dict.fromkeys(names))


def sections(doc: str) -> dict[str, list[str]]:
    """A Google-style docstring's sections: each title (``Args``) and the lines indented under it."""
    found: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in doc.splitlines():
        title = _SECTION.match(line)
        if title:
            current = found.setdefault(title.group(1), [])
        elif current is not None and (line.startswith(" ") or not line.strip()):
            current.append(line)
        else:
            current = None
    return found


def documented_args(doc: str) -> set[str]:
    """The parameter names an ``Args:`` section documents (``name:``, ``name (type):``, ``*args:``, ``**kw:``)."""
    lines = sections(doc).get("Args", [])
    indent = min((len(x) - len(x.lstrip()) for x in lines if x.strip()), default=0)
    names = set()
    for line in lines:
        if line.strip() and len(line) - len(line.lstrip()) == indent:
            match = _ARG.match(line.strip())
            if match:
                names.add(match.group(1).lstrip("*"))
    return names


def problems(fn: Callable[..., Any], *, drop_first: bool) -> list[str]:
    """What ``fn``'s docstring lacks: a summary, its ``Args:`` (by name) or its ``Returns:``."""
    doc = inspect.cleandoc(fn.__doc__ or "")  # its own: the site does not show a docstring inherited from a base
    if not doc.strip():
        return ["no docstring"]
    signature = inspect.signature(fn)
    params = list(signature.parameters.values())
    if drop_first and params and params[0].name in ("self", "cls"):
        params = params[1:]
    missing = []
    names = {p.name for p in params}
    if names:
        undocumented = sorted(names - documented_args(doc))
        if undocumented:
            missing.append(f"Args ({', '.join(undocumented)})")
    result = signature.return_annotation
    if result is inspect.Signature.empty:
        missing.append("a return annotation")
    elif str(result) not in _NO_RESULT:
        found = sections(doc)
        generator = inspect.isgeneratorfunction(fn) or str(result).startswith(("Iterator[", "Generator["))
        if "Returns" not in found and not (generator and "Yields" in found):
            missing.append("Returns")
    return missing


def _own_members(cls: type) -> Iterator[tuple[str, Any]]:
    """The public members ``cls`` defines itself, unwrapped (static and class methods to their functions)."""
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(member, staticmethod | classmethod):
            yield name, member.__func__
        else:
            yield name, member


def _class_problems(cls: type) -> list[str]:
    """A class's own summary (a dataclass's generated ``Name(field: type, …)`` is none)."""
    doc = (cls.__doc__ or "").strip()
    generated = dataclasses.is_dataclass(cls) and doc.startswith(f"{cls.__name__}(")
    return [] if doc and not generated else ["no docstring"]


def _constructor_problems(cls: type) -> list[str]:
    """A hand-written ``__init__``'s parameters, which the site shows under the class, documented there or in it."""
    init = vars(cls).get("__init__")
    if init is None or dataclasses.is_dataclass(cls) or Protocol in cls.__mro__[1:] or not inspect.isfunction(init):
        return []
    params = list(inspect.signature(init).parameters)[1:]
    documented = documented_args(inspect.cleandoc(cls.__doc__ or "")) | documented_args(
        inspect.cleandoc(init.__doc__ or "")
    )
    undocumented = sorted(set(params) - documented)
    return [f"Args ({', '.join(undocumented)})"] if undocumented else []


def _protocol_members(qualified: str) -> set[str]:
    """The members of the protocol ``qualified`` implements (IMPLEMENTS), which need only a summary."""
    if qualified not in IMPLEMENTS:
        return set()
    module, _, name = IMPLEMENTS[qualified].rpartition(".")
    return {m for m in vars(getattr(importlib.import_module(module), name)) if not m.startswith("_")}


def _summary_only(fn: Callable[..., Any]) -> list[str]:
    return [] if (fn.__doc__ or "").strip() else ["no docstring"]


def _rendered_objects() -> Iterator[Any]:
    """Every object the pages' ``__all__`` lists name, once each."""
    seen: set[int] = set()
    for module_name in rendered_modules():
        module = importlib.import_module(module_name)
        for name in module.__all__:
            obj = getattr(module, name)
            if id(obj) not in seen:
                seen.add(id(obj))
                yield obj


def public_callables() -> Iterator[tuple[str, list[str]]]:
    """Every rendered public function, method, property and class, each with what its docstring lacks (constants,
    whose docstrings Python does not keep, are left to the site's build)."""
    for obj in _rendered_objects():
        qualified = f"{obj.__module__}.{getattr(obj, '__qualname__', '')}" if hasattr(obj, "__module__") else ""
        if inspect.isfunction(obj):
            yield qualified, problems(obj, drop_first=False)
        elif inspect.isclass(obj):
            yield qualified, _class_problems(obj) + _constructor_problems(obj)
            protocol = _protocol_members(qualified)
            for member_name, member in _own_members(obj):
                label = f"{qualified}.{member_name}"
                if isinstance(member, property | functools.cached_property):
                    getter = member.fget if isinstance(member, property) else member.func
                    yield label, [] if (getter.__doc__ or "").strip() else ["no summary"]
                elif member_name in protocol and inspect.isfunction(member):
                    yield label, _summary_only(member)
                elif inspect.isfunction(member):
                    yield label, problems(member, drop_first=True)


def test_the_pages_render_the_packages_faces() -> None:
    modules = rendered_modules()
    for face in ("planlearn", "planlearn.gait", "planlearn.terrain", "planlearn.envs", "planlearn.hardware"):
        assert face in modules, face


def test_every_rendered_function_and_method_documents_its_arguments_and_result() -> None:
    lacking = {name: missing for name, missing in public_callables() if missing}
    excused = PENDING | AT_LINE_LIMIT
    unexpected = {name: missing for name, missing in lacking.items() if name not in excused}
    assert not unexpected, "\n".join(f"{name}: {', '.join(missing)}" for name, missing in sorted(unexpected.items()))
    done = sorted(excused - set(lacking))
    assert not done, f"documented now (or gone): take them out of PENDING or AT_LINE_LIMIT: {done}"


def test_an_implemented_protocol_is_rendered_and_documented() -> None:
    rendered = {f"{getattr(m, '__module__', '')}.{getattr(m, '__qualname__', '')}" for m in _rendered_objects()}
    for implementation, protocol in IMPLEMENTS.items():
        assert implementation in rendered and protocol in rendered, (implementation, protocol)


def _example(a: int, *, b: str = "") -> int:
    """Add.

    Args:
        a: a number.

    Returns:
        The number.
    """
    return a


def _generator(n: int) -> Iterator[int]:
    """Count.

    Args:
        n: how far, in steps.

    Yields:
        Each step.
    """
    yield from range(n)


@pytest.mark.parametrize(
    ("doc", "expected"),
    [
        (
            '"""Add.\n\n    Args:\n        a: a number.\n        b: a name.\n\n    Returns:\n        The sum.\n    """',
            [],
        ),
        ('"""Add.\n\n    Args:\n        a: a number.\n\n    Returns:\n        The sum.\n    """', ["Args (b)"]),
        ('"""Add.\n\n    Args:\n        a (int): a number.\n        b: a name.\n    """', ["Returns"]),
        ('"""Add."""', ["Args (a, b)", "Returns"]),
        ('""""""', ["no docstring"]),
    ],
)
def test_a_missing_section_is_found(doc: str, expected: list[str]) -> None:
    namespace: dict[str, Any] = {}
    exec(f"def f(a: int, *, b: str = '') -> int:\n    {doc}\n    return a\n", namespace)
    assert problems(namespace["f"], drop_first=False) == expected


def test_generators_yield_and_procedures_need_no_returns() -> None:
    assert problems(_generator, drop_first=False) == []

    def procedure(x: int) -> None:
        """Do.

        Args:
            x: a thing.
        """

    assert problems(procedure, drop_first=False) == []
    assert problems(_example, drop_first=False) == ["Args (b)"]
