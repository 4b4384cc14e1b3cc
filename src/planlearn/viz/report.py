"""``planlearn report RUN_DIR``: one self-contained HTML page of a run's tables and figures.

Everything in RUN_DIR (recursively, hidden files skipped) that planlearn writes is recognised by its content:

* gait experiment JSON (``gait experiment --json``): the paper's table and one row per attempt, the learning
  curves and trials histogram (the PNGs beside the JSON, or drawn afresh);
* gait attempt JSON (``gait learn --json``): the attempt's figures and its learned parameters;
* terrain evaluation JSON (``terrain evaluate --json``): the summary per controller, the outcome per field and
  controller, and height maps with the controllers' paths where the JSON records them;
* tree model JSON (``terrain train --out``): size and learner, the tree as a figure, its rules as text;
* examples CSVs and their ``.fields.jsonl`` logs (``terrain instruct``): counts per action and per field;
* any other PNG, GIF or MP4 (figures, ``--video`` files) is embedded; any other JSON is shown folded.

Images are base64 ``data:`` URIs, so the page is one file that opens anywhere (a phone's screen too: it sets the
viewport). Videos larger than ``embed_video_mb`` are linked (relative path) instead of embedded. A table of contents
at the top links to each section and to each result in it; the run's files are listed, and linked, at the end.

The page is safe to open whatever the directory holds. Every value from a file (names, numbers, keys, captions)
is escaped by :func:`planlearn.viz.html.esc`, the single choke point (see :mod:`planlearn.viz.html`); only files
of the run are read (a link to outside it is listed, not followed); links are percent-quoted relative paths to
files inside the run, or to the page's own anchors (slugs of its own headings); and a file of the wrong shape, or
a torn log line, becomes a note instead of a traceback.
"""

from __future__ import annotations

import datetime as dt
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from planlearn.errors import InputError
from planlearn.io import atomic_write_text
from planlearn.viz.html import (
    CONTENT_ERRORS,
    MIME,
    REPORT_NAME,
    ReportRun,
    attr,
    contents,
    esc,
    link,
    relative_href,
    within,
)
from planlearn.viz.report_sections import gait_attempt, gait_experiment, kind_of
from planlearn.viz.report_terrain import evaluation, examples, tree

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 2px solid #ddd; padding-bottom: .2em; margin-top: 2em; }
h3 { margin-top: 1.4em; } code, pre { font-family: ui-monospace, monospace; font-size: .85em; }
pre { background: #f6f6f6; padding: .8em; overflow-x: auto; max-height: 40em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .9em; display: block; overflow-x: auto;
        max-width: 100%; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
figure { margin: 1em 0; } figure img, figure video { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .85em; color: #555; } .ok { color: #17702f; } .bad { color: #a11; }
.muted { color: #777; font-size: .85em; }
nav { background: #f8f8f8; border: 1px solid #e4e4e4; padding: .2em 1em .6em; margin: 1em 0; }
nav h2 { border: none; margin: .4em 0; font-size: 1.1em; } nav ul { margin: .2em 0; padding-left: 1.2em; }
h2, h3 { scroll-margin-top: .5em; } :target { background: #fff8d8; }
"""


def _files(root: Path, out: Path) -> tuple[list[Path], list[Path]]:
    """The run's files (hidden ones, the locks of outputs an earlier version left and the page itself skipped), and
    those of them that are links to outside the run directory: listed in the page, never read into it."""
    files = sorted(
        p
        for p in root.rglob("*")  # `**` does not descend into linked directories
        if p.is_file()
        and p != out
        and not any(part.startswith(".") for part in p.relative_to(root).parts)
        and not (p.suffix == ".lock" and p.stat().st_size == 0)
    )
    return files, [p for p in files if not within(p, root)]


_BUILDERS: tuple[tuple[str, str, Callable[[ReportRun, Path, Any], str]], ...] = (
    ("gait-experiment", "Gait: learning experiments", gait_experiment),
    ("gait-attempt", "Gait: single attempts", gait_attempt),
    ("evaluation", "Terrain: closed-loop evaluation", evaluation),
    ("tree", "Terrain: learned trees", tree),
)


def write_report(
    run_dir: str | Path,
    out: str | Path | None = None,
    *,
    title: str | None = None,
    max_fields: int = 4,
    embed_video_mb: float = 25.0,
) -> Path:
    """Write ``RUN_DIR/report.html`` (or ``out``): every result in the run, tables and embedded figures."""
    if not str(run_dir).strip():
        raise InputError("report", "the run directory is empty text (give the directory a run wrote its results to)")
    root = Path(run_dir)
    if not root.is_dir():
        raise InputError(str(root), "not a directory (give the directory a run wrote its results to)")
    out_path = Path(out) if out else root / REPORT_NAME
    run = ReportRun(root.resolve(), out_path.resolve(), int(embed_video_mb * 1e6), max_fields)
    files, outside = _files(run.root, run.out)
    for p in outside:
        run.note(f"{run.rel(p)}: links to a file outside the run directory; not read")
    readable = [p for p in files if p not in outside]
    by_kind = _results_by_kind(run, readable)
    for kind, heading, build in _BUILDERS:
        _add_section(run, heading, build, by_kind.get(kind, []))
    csvs = [p for p in readable if p.suffix.lower() == ".csv"]
    tables = [s for p in csvs if (s := _guarded(run, p, examples))]
    if tables:
        run.add_section("Terrain: training examples", "\n".join(tables))
    media = [p for p in readable if p.suffix.lower() in MIME and p not in run.used]
    shown = [s for p in media if (s := _guarded(run, p, ReportRun.file_figure))]
    if shown:
        run.add_section("Figures and videos", "\n".join(shown))
    others = by_kind.get("other", [])
    if others:
        run.add_section("Other results", "\n".join(_folded(run, p, obj) for p, obj in others))
    heading = title or f"planlearn run: {root.name or root.resolve().name}"
    atomic_write_text(out_path, _page(run, files, heading))
    return out_path


def _guarded(run: ReportRun, p: Path, show: Callable[[ReportRun, Path], str | None]) -> str | None:
    """``show(run, p)``, or None and a note if the file's content makes it fail."""
    try:
        return show(run, p)
    except CONTENT_ERRORS as exc:
        run.note(f"{run.rel(p)}: skipped ({type(exc).__name__}: {exc})")
        return None


_FOLDED_CHARS = 4000  # of a leftover JSON shown folded: enough to see what it is


def _folded(run: ReportRun, p: Path, obj: Any) -> str:
    try:
        text = json.dumps(obj, indent=2)
    except (RecursionError, ValueError):  # nested deeper than the encoder recurses (the parser allows more)
        text = "(nested too deeply to show)"
    cut = text[:_FOLDED_CHARS] + ("\n…" if len(text) > _FOLDED_CHARS else "")
    return f"<details><summary>{esc(run.rel(p))}</summary><pre>{esc(cut)}</pre></details>"


def _results_by_kind(run: ReportRun, files: list[Path]) -> dict[str, list[tuple[Path, Any]]]:
    """The run's JSON files by what they hold (``kind_of``); unreadable ones become notes."""
    by_kind: dict[str, list[tuple[Path, Any]]] = {}
    for p in files:
        if p.suffix.lower() == ".json":
            try:
                obj = json.loads(p.read_text(encoding="utf-8"))
            # ValueError: also undecodable bytes and ints over Python's digit limit; RecursionError: deep nesting
            except (ValueError, RecursionError, OSError) as exc:
                run.note(f"{run.rel(p)}: not readable JSON ({exc})")
                continue
            by_kind.setdefault(kind_of(obj), []).append((p, obj))
    return by_kind


def _add_section(
    run: ReportRun, heading: str, build: Callable[[ReportRun, Path, Any], str], items: list[tuple[Path, Any]]
) -> None:
    if not items:
        return
    body = []
    for p, obj in items:
        run.used.add(p)
        try:
            body.append(build(run, p, obj))
        except CONTENT_ERRORS as exc:  # a file of the right kind but unexpected shape
            run.note(f"{run.rel(p)}: skipped ({type(exc).__name__}: {exc})")
    run.add_section(heading, "\n".join(body))


def _page(run: ReportRun, files: list[Path], heading: str) -> str:
    """The page: its heading, the table of contents, the sections, the notes and the run's files (linked)."""
    found = bool(run.sections)
    if run.notes:
        run.add_section("Notes", "<ul>" + "".join(f"<li>{esc(n)}</li>" for n in run.notes) + "</ul>")
    run.add_section("Files in the run", _file_list(run, files))
    now = dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    nothing = "" if found else '<p class="muted">Nothing planlearn wrote was found in this directory.</p>\n'
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">\n<meta name="viewport" '
        f'content="width=device-width, initial-scale=1">\n<title>{esc(heading)}</title>'
        f"<style>{_CSS}</style></head><body>\n<h1>{esc(heading)}</h1>\n"
        f'<p class="muted">{esc(run.root)} — report written {now} by <code>planlearn report</code>.</p>\n'
        + contents(run.sections)
        + "\n"
        + nothing
        + "\n".join(s.html() for s in run.sections)
        + "\n</body></html>\n"
    )


def _file_list(run: ReportRun, files: list[Path]) -> str:
    """Every file of the run, each a link relative to the page; one that is not a file of the run once links are
    resolved (a link out of it) is named, not linked."""
    items = []
    for p in files:
        href = relative_href(p, run.out.parent, run.root)
        name = run.rel(p)
        if href is None:
            items.append(f"<li><code>{esc(name)}</code> <span{attr('class', 'muted')}>(not linked)</span></li>")
        else:
            items.append(f"<li><code>{link(href, name)}</code></li>")
    return f"<ul>{''.join(items)}</ul>"
