"""Every docstring example in ``src/planlearn`` runs: each module with a ``>>>`` example is imported and its
examples checked with :mod:`doctest`, from the project root (examples name files such as ``docs/…``). An example
marked ``# doctest: +SKIP`` is shown, not run (it trains, drives a robot or takes minutes)."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def _modules() -> list[str]:
    names = []
    for path in sorted((SRC / "planlearn").rglob("*.py")):
        if ">>> " in path.read_text(encoding="utf-8"):
            names.append(".".join(path.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__"))
    return names


MODULES = _modules()


def test_the_examples_are_found() -> None:
    assert "planlearn" in MODULES and "planlearn.hardware.api" in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(module) if t.examples]
    assert tests, f"{name}: a '>>> ' in the file but no docstring example found"
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed (output above)"
