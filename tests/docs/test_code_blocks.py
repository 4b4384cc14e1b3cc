"""Every code block of the user docs (README.md and docs/**/*.md; docs/notes/ left out) is checked here: each
``python`` block runs in a fresh interpreter (a test per block, its id the file and line), and every ``planlearn …``
line of a shell block is parsed by the command's own parser without being run, so a documented option that no
longer exists fails.

A block declares what it needs with an HTML comment on the line before its fence, which the site does not show::

    <!-- requires: torch, stable_baselines3 -->
    ```python
    ...

Shell blocks (``sh``, ``bash``, ``shell``, ``console``) give their ``planlearn …`` command lines: continuations
(a trailing backslash) joined, ``console`` prompts (``$ ``) stripped, comments, environment assignments and what
follows a pipe, a redirection or ``&&`` left out.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import importlib.util
import io
import itertools
import os
import re
import shlex
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHELL = ("sh", "bash", "shell", "console")
_FENCE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})\s*(?P<lang>[\w+-]*)")
_REQUIRES = re.compile(r"<!--\s*requires:\s*(?P<mods>[\w.,\s]+?)\s*-->")
_OPERATORS = {"|", "||", "&&", ";", "&", ">", ">>", "<", "<<", "2>", "2>>", "&>", "|&"}
# how a documented command starts: the program, and which parser checks the rest
_PROGRAMS = {
    ("planlearn",): "planlearn",
    (".venv/bin/planlearn",): "planlearn",
    ("python", "-m", "planlearn"): "planlearn",
    ("python3", "-m", "planlearn"): "planlearn",
    (".venv/bin/python", "-m", "planlearn"): "planlearn",
    ("python", "-m", "planlearn.bench"): "bench",
    ("python3", "-m", "planlearn.bench"): "bench",
    (".venv/bin/python", "-m", "planlearn.bench"): "bench",
}


@dataclass(frozen=True)
class Block:
    path: Path
    line: int  # of the opening fence, 1-based
    lang: str
    text: str
    requires: tuple[str, ...]

    @property
    def id(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


@dataclass(frozen=True)
class Command:
    program: str  # "planlearn" or "bench"
    argv: tuple[str, ...]
    line: str  # as written (joined)


def user_docs() -> list[Path]:
    docs = ROOT / "docs"
    pages = [p for p in sorted(docs.rglob("*.md")) if p.relative_to(docs).parts[0] != "notes"]
    return [ROOT / "README.md", *pages]


def blocks(path: Path) -> Iterator[Block]:
    lines = path.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        start, indent, fence = i, len(m["indent"]), m["fence"]
        before = next((lines[j] for j in range(start - 1, -1, -1) if lines[j].strip()), "")
        req = _REQUIRES.search(before)
        requires = tuple(s.strip() for s in req["mods"].split(",") if s.strip()) if req else ()
        body: list[str] = []
        i += 1
        while i < len(lines) and not lines[i].strip().startswith(fence):
            line = lines[i]
            body.append(line[indent:] if line[:indent].strip() == "" else line.lstrip())  # a fence in a list
            i += 1
        yield Block(path, start + 1, m["lang"].lower(), "\n".join(body) + "\n", requires)
        i += 1


def all_blocks() -> list[Block]:
    return [b for path in user_docs() for b in blocks(path)]


def _logical_lines(block: Block) -> Iterator[str]:
    pending = ""
    for raw in block.text.splitlines():
        line = raw.rstrip()
        if block.lang == "console" and not pending:
            if not line.startswith("$ "):
                continue  # output
            line = line[2:]
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        yield pending + line
        pending = ""
    if pending:
        yield pending


def _words(line: str) -> list[str]:
    lex = shlex.shlex(line, posix=True, punctuation_chars="|&;<>")
    lex.whitespace_split = True
    lex.commenters = "#"
    words = list(lex)
    for k, w in enumerate(words):
        if w in _OPERATORS or w.startswith((">", "<", "|", "&", ";")):
            if k and words[k - 1].isdigit():  # the 2 of 2>/dev/null
                k -= 1
            return words[:k]
    return words


def commands(block: Block) -> list[Command]:
    """The planlearn command lines of a shell block."""
    out = []
    for line in _logical_lines(block):
        words = _words(line)
        while words and (re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*=\S*", words[0]) or words[0] in ("time", "exec")):
            words = words[1:]  # MUJOCO_GL=egl planlearn …
        for prefix, program in _PROGRAMS.items():
            if tuple(words[: len(prefix)]) == prefix:
                out.append(Command(program, tuple(words[len(prefix) :]), line.strip()))
                break
    return out


# ---- the tests ---------------------------------------------------------------------------------------------------
BLOCKS = all_blocks()
PYTHON_BLOCKS = [b for b in BLOCKS if b.lang in ("python", "py")]
SHELL_BLOCKS = [b for b in BLOCKS if b.lang in SHELL and commands(b)]
TIMEOUT_S = 300  # generous: a block is meant to take seconds, but the machine may be busy


def _missing(block: Block) -> list[str]:
    return [m for m in block.requires if importlib.util.find_spec(m) is None]


@pytest.mark.parametrize("block", PYTHON_BLOCKS, ids=[b.id for b in PYTHON_BLOCKS])
def test_python_block_runs(block: Block, tmp_path: Path) -> None:
    """Each ``python`` block runs, alone, in a fresh interpreter in a directory holding only the example files the
    docs ship (``docs/*.toml``), as a checkout of the project has them."""
    missing = _missing(block)
    if missing:
        pytest.skip(f"{block.id} requires {', '.join(missing)}, not installed")
    (tmp_path / "docs").mkdir()
    for example in (ROOT / "docs").glob("*.toml"):
        (tmp_path / "docs" / example.name).write_bytes(example.read_bytes())
    script = tmp_path / "block.py"
    script.write_text(block.text, encoding="utf-8")
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONUNBUFFERED": "1"}
    done = subprocess.run(
        [sys.executable, script.name], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT_S
    )
    output = done.stdout[-3000:] + done.stderr[-5000:]
    assert done.returncode == 0, f"{block.id} failed (exit {done.returncode}):\n{output}"


@functools.cache
def _parser(program: str) -> argparse.ArgumentParser:
    if program == "bench":
        from planlearn.cli.bench import build_parser as bench_parser

        return bench_parser()
    from planlearn.cli.main import build_parser

    return build_parser()


def _placeholders(argv: tuple[str, ...], where: Path) -> None:
    """``--robot FILE`` must name an existing file when parsed: stand one in for a documented name."""
    from planlearn.gait.robots.registry import ROBOTS

    for flag, value in itertools.pairwise(argv):
        if flag == "--robot" and value not in ROBOTS and not (where / value).exists():
            (where / value).parent.mkdir(parents=True, exist_ok=True)
            (where / value).write_text("", encoding="utf-8")


@pytest.mark.parametrize("block", SHELL_BLOCKS, ids=[b.id for b in SHELL_BLOCKS])
def test_documented_commands_parse(block: Block, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every ``planlearn …`` line of a shell block is a command the parser accepts (nothing is run)."""
    monkeypatch.chdir(tmp_path)  # output paths are checked writable, relative to here
    for cmd in commands(block):
        assert not any("$(" in w or "`" in w for w in cmd.argv), f"{block.id}: shell substitution in {cmd.line!r}"
        _placeholders(cmd.argv, tmp_path)
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                _parser(cmd.program).parse_args(list(cmd.argv))
        except SystemExit as exc:
            assert exc.code == 0, f"{block.id}: {cmd.line!r} is refused:\n{err.getvalue()}"


def test_the_collector_sees_blocks() -> None:
    """The parametrised tests above have something to run (a broken collector would pass them vacuously)."""
    assert PYTHON_BLOCKS and SHELL_BLOCKS
    langs = {b.lang for b in BLOCKS}
    assert "python" in langs and "sh" in langs
