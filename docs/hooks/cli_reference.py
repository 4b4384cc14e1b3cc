"""A mkdocs hook: the command-line reference, generated from the parsers at build time, so it cannot drift.

``reference/cli.md`` holds the marker ``<!-- cli-reference -->``; at build time it is replaced by every command of
``planlearn.cli.main.build_parser()`` (walked recursively through its sub-parsers) and of ``python -m planlearn.bench``,
each a heading and its ``format_help()`` at a fixed width. Registered in mkdocs.yml under ``hooks:``.
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Iterator
from typing import Any

MARKER = "<!-- cli-reference -->"
PAGE = "reference/cli.md"
WIDTH = 110  # the help's line width: fixed, so the page does not depend on the terminal that built it


def commands(parser: argparse.ArgumentParser, path: tuple[str, ...]) -> Iterator[tuple[tuple[str, ...], Any]]:
    """``(command path, parser)`` for ``parser`` and every sub-parser below it, depth first, each once (aliases
    name the same parser)."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            seen: set[int] = set()
            for name, sub in action.choices.items():
                if id(sub) in seen:
                    continue
                seen.add(id(sub))
                yield from commands(sub, (*path, name))


def help_text(parser: argparse.ArgumentParser) -> str:
    cls = parser.formatter_class
    parser.formatter_class = functools.partial(cls, width=WIDTH)  # type: ignore[assignment]
    try:
        return parser.format_help().rstrip()
    finally:
        parser.formatter_class = cls


def section(path: tuple[str, ...], parser: argparse.ArgumentParser, top: int) -> str:
    level = "#" * min(top + len(path) - 1, 6)
    return f"{level} {' '.join(path)}\n\n```text\n{help_text(parser)}\n```\n"


def reference() -> str:
    from planlearn.cli.bench import build_parser as bench_parser
    from planlearn.cli.main import build_parser

    parts = [section(path, p, 2) for path, p in commands(build_parser(), ("planlearn",))]
    parts.append(section(("python -m planlearn.bench",), bench_parser(), 2))
    return "\n".join(parts)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    if page.file.src_uri != PAGE:
        return markdown
    if MARKER not in markdown:
        raise ValueError(f"{PAGE} has lost its marker {MARKER}")
    return markdown.replace(MARKER, reference())
