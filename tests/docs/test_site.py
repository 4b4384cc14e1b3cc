"""The documentation site's own checks that need no mkdocs build (``make docs`` builds it, strict, in ``make test``):
the user docs read as documentation, not as a lab notebook, and the generated command-line reference covers every
command."""

from __future__ import annotations

import argparse
import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
# what a lab notebook says and a user doc does not: issue numbers, commits, development/validation seed ranges, and
# paths outside the repository (the same patterns as the project's docs-hygiene check)
NOTEBOOK = re.compile(
    r"issue [0-9]+|\(issue|commit [0-9a-f]{7}|development (seeds|fields|sets)|validation (seeds|set)|\.\./shared"
)
# docs/architecture.md is kept verbatim for tests/test_architecture.py, which reads its module list
NOT_CHECKED = {DOCS / "architecture.md"}


def user_docs() -> list[Path]:
    pages = [p for p in sorted(DOCS.rglob("*.md")) if p.relative_to(DOCS).parts[0] != "notes"]
    return [ROOT / "README.md", *(p for p in pages if p not in NOT_CHECKED)]


@pytest.mark.parametrize("page", user_docs(), ids=lambda p: str(p.relative_to(ROOT)))
def test_user_docs_name_no_issue_commit_or_outside_path(page: Path) -> None:
    hits = [
        f"{page.relative_to(ROOT)}:{n}: {line.strip()}"
        for n, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1)
        if NOTEBOOK.search(line)
    ]
    assert not hits, "development history belongs in docs/notes/:\n" + "\n".join(hits)


def _hook() -> ModuleType:
    spec = importlib.util.spec_from_file_location("cli_reference_hook", DOCS / "hooks" / "cli_reference.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses and typing look the module up by name
    spec.loader.exec_module(module)
    return module


def test_the_cli_reference_has_every_command() -> None:
    from planlearn.cli.main import build_parser

    hook = _hook()
    page = hook.reference()
    paths = [" ".join(path) for path, _ in hook.commands(build_parser(), ("planlearn",))]
    assert {"planlearn gait learn", "planlearn terrain evaluate", "planlearn robot check"} <= set(paths)
    for path in paths:
        assert re.search(rf"^#+ {re.escape(path)}$", page, re.M), f"{path} is missing from the CLI reference"
    assert "## python -m planlearn.bench" in page
    assert "usage: planlearn terrain evaluate" in page


def test_the_cli_reference_replaces_its_marker() -> None:
    hook = _hook()

    def page(src_uri: str) -> object:  # what the hook reads of mkdocs' Page: page.file.src_uri
        return type("Page", (), {"file": type("File", (), {"src_uri": src_uri})})()

    out = hook.on_page_markdown(f"# Command line\n\n{hook.MARKER}\n", page(hook.PAGE), None, None)
    assert hook.MARKER not in out and "usage: planlearn" in out
    assert hook.on_page_markdown(hook.MARKER, page("index.md"), None, None) == hook.MARKER


def test_subparser_aliases_are_listed_once() -> None:
    hook = _hook()
    p = argparse.ArgumentParser(prog="x")
    sub = p.add_subparsers()
    sub.add_parser("run", aliases=["r"])
    assert [" ".join(path) for path, _ in hook.commands(p, ("x",))] == ["x", "x run"]
