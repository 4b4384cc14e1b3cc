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

Images are base64 ``data:`` URIs, so the page is one file that opens anywhere. Videos larger than
``embed_video_mb`` are linked (relative path) instead of embedded.
"""

from __future__ import annotations

import argparse
import base64
import csv
import datetime as dt
import html
import json
import os
import tempfile
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planlearn.errors import InputError
from planlearn.io import atomic_write_text

REPORT_NAME = "report.html"
_MIME = {".png": "image/png", ".gif": "image/gif", ".mp4": "video/mp4"}
_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { border-bottom: 2px solid #ddd; padding-bottom: .2em; margin-top: 2em; }
h3 { margin-top: 1.4em; } code, pre { font-family: ui-monospace, monospace; font-size: .85em; }
pre { background: #f6f6f6; padding: .8em; overflow-x: auto; max-height: 40em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
figure { margin: 1em 0; } figure img, figure video { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .85em; color: #555; } .ok { color: #17702f; } .bad { color: #a11; }
.muted { color: #777; font-size: .85em; }
"""


# ---- HTML pieces -------------------------------------------------------------------------------------------
def _esc(v: object) -> str:
    return html.escape(str(v))


def _num(v: object, digits: int = 3) -> str:
    """Numbers as a table shows them: ints plain, floats to ``digits`` decimals, None as a dash."""
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return _esc(v)


def table(header: Sequence[str], rows: Iterable[Sequence[object]], left: int = 1, digits: int = 3) -> str:
    """An HTML table; the first ``left`` columns are left-aligned labels, the rest numbers."""

    def cell(tag: str, i: int, v: object) -> str:
        cls = ' class="l"' if i < left else ""
        text = v if isinstance(v, _Raw) else _num(v, digits)
        return f"<{tag}{cls}>{text}</{tag}>"

    head = "".join(cell("th", i, _Raw(_esc(h))) for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


class _Raw(str):
    """Already HTML: a table cell that is not escaped or formatted."""


def _outcome(ok: bool, text: str) -> _Raw:
    return _Raw(f'<span class="{"ok" if ok else "bad"}">{_esc(text)}</span>')


def data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def figure(data: bytes, mime: str, caption: str) -> str:
    uri = data_uri(data, mime)
    if mime.startswith("video/"):
        media = f'<video controls loop muted src="{uri}"></video>'
    else:
        media = f'<img alt="{_esc(caption)}" src="{uri}">'
    return f"<figure>{media}<figcaption>{_esc(caption)}</figcaption></figure>"


def _drawn(draw: Callable[[Path], object]) -> bytes | None:
    """PNG bytes of a figure that ``draw(path)`` writes; None (and a note in the page) if drawing fails."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "figure.png"
        try:
            draw(out)
        except Exception:  # a figure that cannot be drawn must not cost the rest of the report
            return None
        return out.read_bytes()


# ---- what is in the run ------------------------------------------------------------------------------------
@dataclass
class _Run:
    root: Path
    out: Path
    embed_video_bytes: int
    max_fields: int
    used: set[Path] = field(default_factory=set)  # files already shown, so the leftovers section skips them
    sections: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def rel(self, p: Path) -> str:
        try:
            return str(p.relative_to(self.root))
        except ValueError:
            return str(p)

    def file_figure(self, p: Path, caption: str | None = None) -> str:
        self.used.add(p)
        mime = _MIME[p.suffix.lower()]
        size = p.stat().st_size
        caption = caption or self.rel(p)
        if mime.startswith("video/") and size > self.embed_video_bytes:
            href = Path(os.path.relpath(p, self.out.parent)).as_posix()
            return f'<p>Video <a href="{_esc(href)}">{_esc(self.rel(p))}</a> ({size / 1e6:.1f} MB, linked)</p>'
        return figure(p.read_bytes(), mime, caption)

    def drawn_figure(self, draw: Callable[[Path], object], caption: str) -> str:
        data = _drawn(draw)
        if data is None:
            self.notes.append(f"could not draw: {caption}")
            return f'<p class="muted">(figure could not be drawn: {_esc(caption)})</p>'
        return figure(data, "image/png", caption + " (drawn for this report)")

    def beside(self, json_path: Path, suffix: str) -> Path | None:
        """A figure the command wrote next to its JSON (``x.json`` → ``x<suffix>``), if there."""
        p = json_path.with_suffix("").with_name(json_path.stem + suffix)
        return p if p.is_file() else None


def _kind(obj: Any) -> str:
    from planlearn.terrain.evaluate import FORMATS as EVAL_FORMATS
    from planlearn.terrain.tree import FORMAT as TREE_FORMAT

    if not isinstance(obj, dict):
        return "other"
    if obj.get("format") in EVAL_FORMATS:  # /1 files (no recorded paths) are still read
        return "evaluation"
    if obj.get("format") == TREE_FORMAT:
        return "tree"
    if isinstance(obj.get("attempts"), list) and "summary" in obj and "config" in obj:
        return "gait-experiment"
    if {"seed", "success", "trials", "distances_m", "best_params"} <= obj.keys():
        return "gait-attempt"
    return "other"


# ---- sections ----------------------------------------------------------------------------------------------
def _gait_experiment(run: _Run, path: Path, obj: Mapping[str, Any]) -> str:
    from planlearn.gait.experiment import PAPER_ROW
    from planlearn.viz.gait_plots import plot_learning_curves, plot_trials_histogram

    s = obj["summary"]
    cfg = obj.get("config", {})
    target = float(cfg.get("target_m", 0.5))
    kind = "unconstrained ablation" if cfg.get("constrained") is False else "plan-constrained"
    keys = ("attempts", "successes", "min", "max", "mean", "median")
    parts = [
        f"<h3>{_esc(run.rel(path))}: gait experiment ({kind})</h3>",
        table(
            ["", *keys],
            [
                [f"planlearn ({kind})", *(s.get(k) for k in keys)],
                ["paper (Cycloid II, §6)", *(PAPER_ROW.get(k) for k in keys)],
            ],
            digits=1,
        ),
        '<p class="muted">Trials statistics are over the successful attempts, as the paper reports them. '
        f"Target {target:g} m; trial budget {_num(cfg.get('hill', {}).get('max_trials'))}; "
        f"time limit {_num(cfg.get('time_limit_s'), 0)} s per trial.</p>",
    ]
    attempts = obj["attempts"]
    rows = [
        [
            r["seed"],
            _outcome(r["success"], "success" if r["success"] else "failure"),
            r["trials"],
            r["best_distance_m"],
            r.get("mass_scale"),
            r.get("friction_scale"),
            r.get("restarts", 0),
            r.get("wall_time_s"),
        ]
        for r in attempts
    ]
    parts.append(
        table(
            ["seed", "outcome", "trials", "best distance (m)", "mass scale", "friction scale", "restarts", "wall (s)"],
            rows,
        )
    )
    for suffix, draw, caption in (
        (".curves.png", lambda out: plot_learning_curves(attempts, out, target), "distance per trial"),
        (".trials.png", lambda out: plot_trials_histogram(attempts, out), "trials needed"),
    ):
        png = run.beside(path, suffix)
        parts.append(run.file_figure(png, caption) if png else run.drawn_figure(draw, caption))
    return "\n".join(parts)


def _gait_attempt(run: _Run, path: Path, obj: Mapping[str, Any]) -> str:
    from planlearn.viz.gait_plots import plot_learning_curves

    verdict = "reached the target" if obj["success"] else "did not reach the target"
    parts = [
        f"<h3>{_esc(run.rel(path))}: gait learning attempt, seed {_esc(obj['seed'])}</h3>",
        f"<p>{verdict} after {_num(obj['trials'])} trials; best distance {_num(obj['best_distance_m'])} m.</p>",
        run.drawn_figure(lambda out: plot_learning_curves([obj], out), "distance per trial"),
        "<details><summary>learned parameters</summary>",
        table(["parameter", "value"], [[k, float(v)] for k, v in obj["best_params"].items()], digits=4),
        "</details>",
    ]
    return "\n".join(parts)


def _evaluation(run: _Run, path: Path, obj: Mapping[str, Any]) -> str:
    from planlearn.viz.terrain_plots import (
        field_of_entry,
        map_png_path,
        paths_from_evaluation,
        plot_evaluation_summary,
        plot_height_map,
    )

    summary: Mapping[str, Mapping[str, Any]] = obj.get("summary", {})
    rows = []
    for name, s in summary.items():
        fails = ", ".join(f"{k} {v}" for k, v in s.get("failures", {}).items()) or "—"
        rows.append(
            [
                name,
                s["successes"],
                s["fields"],
                s["success_rate"],
                _Raw(_esc(fails)),
                s["mean_actions"],
                s.get("mean_actions_success"),
                s.get("mean_distance_m"),
            ]
        )
    model = obj.get("model")
    parts = [
        f"<h3>{_esc(run.rel(path))}: closed-loop terrain evaluation</h3>",
        f"<p>{len(obj.get('fields', []))} fields; model {_esc(model) if model else '(none: tree left out)'}; "
        f"wall time {_num(obj.get('wall_time_s'), 1)} s.</p>",
        table(
            [
                "controller",
                "successes",
                "fields",
                "success rate",
                "failures",
                "mean actions",
                "mean actions (successes)",
                "mean distance (m)",
            ],
            rows,
        ),
    ]
    png = run.beside(path, ".summary.png")
    if png:
        parts.append(run.file_figure(png, "outcome per controller"))
    else:
        parts.append(run.drawn_figure(lambda out: plot_evaluation_summary(obj, out), "outcome per controller"))
    controllers = list(obj.get("controllers", summary))
    field_rows = []
    for entry in obj.get("fields", []):
        cells: list[object] = [entry["field"]]
        for c in controllers:
            r = entry["controllers"].get(c)
            if r is None:
                cells += ["–", None, None]
                continue
            ok = r["outcome"] == "success"
            cells += [_outcome(ok, "success" if ok else r["reason"]), r["actions"], r["distance_m"]]
        field_rows.append(cells)
    header = ["field"] + [f"{c} {what}" for c in controllers for what in ("outcome", "actions", "distance (m)")]
    parts += ["<details><summary>per field</summary>", table(header, field_rows), "</details>"]
    recorded = paths_from_evaluation(obj)
    shown = 0
    for entry in obj.get("fields", []):
        fid = str(entry["field"])
        caption = f"{fid}: paths from above"
        png = map_png_path(path, fid)
        if shown >= run.max_fields:
            break
        if png.is_file():  # written beside the JSON (by `plot evaluation`, possibly re-traced)
            parts.append(run.file_figure(png, caption))
        elif fid in recorded and (fld := field_of_entry(entry, path.parent, str(path))) is not None:
            paths, outcomes = recorded[fid]

            def draw(out: Path, f: Any = fld, p: Any = paths, o: Any = outcomes, c: str = caption) -> Path:
                return plot_height_map(f, out, p, outcomes=o, title=c)

            parts.append(run.drawn_figure(draw, caption))
        else:
            continue
        shown += 1
    if not shown:
        parts.append(
            '<p class="muted">No height maps with paths: this evaluation JSON records no paths and none were drawn '
            "beside it (`planlearn plot evaluation EVAL.json --trace` re-runs the controllers to draw them).</p>"
        )
    return "\n".join(parts)


def _tree(run: _Run, path: Path, obj: Mapping[str, Any]) -> str:
    from planlearn.terrain.tree import format_rules, model_from_json
    from planlearn.viz.tree_plots import plot_tree

    params = ", ".join(f"{k}={v}" for k, v in (obj.get("params") or {}).items()) or "—"
    parts = [
        f"<h3>{_esc(run.rel(path))}: learned tree</h3>",
        table(
            ["learner", "parameters", "leaves", "depth", "features", "classes"],
            [
                [
                    obj.get("learner"),
                    params,
                    obj.get("leaves"),
                    obj.get("depth"),
                    len(obj.get("feature_names", [])),
                    ", ".join(obj.get("classes", [])),
                ]
            ],
            left=2,
        ),
    ]
    png = run.beside(path, ".tree.png")
    parts.append(run.file_figure(png, "the tree") if png else run.drawn_figure(lambda o: plot_tree(obj, o), "tree"))
    try:
        rules = format_rules(model_from_json(obj, str(path)))
        parts.append(f"<details><summary>rules</summary><pre>{_esc(rules)}</pre></details>")
    except Exception as exc:  # a malformed model still gets its table
        parts.append(f'<p class="bad">cannot read the rules: {_esc(exc)}</p>')
    return "\n".join(parts)


def _examples(run: _Run, path: Path) -> str | None:
    """An examples CSV from ``terrain instruct`` (header ``field, step, …, action``); None for other CSVs."""
    from planlearn.terrain.examples import ID_COLUMNS, LABEL_COLUMN

    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, [])
            if tuple(header[:2]) != ID_COLUMNS or header[-1:] != [LABEL_COLUMN]:
                return None
            actions: Counter[str] = Counter()
            fields: set[str] = set()
            for row in reader:
                if row:
                    actions[row[-1]] += 1
                    fields.add(row[0])
    except (UnicodeDecodeError, csv.Error):  # not a CSV planlearn wrote
        return None
    run.used.add(path)
    total = sum(actions.values())
    parts = [
        f"<h3>{_esc(run.rel(path))}: training examples</h3>",
        f"<p>{total} examples from {len(fields)} fields, {len(header) - 3} features.</p>",
        table(["action", "examples", "share"], [[a, n, n / total] for a, n in actions.most_common()]),
    ]
    log = path.with_name(path.stem + ".fields.jsonl")
    if log.is_file():
        run.used.add(log)
        entries = [json.loads(line) for line in log.read_text(encoding="utf-8").splitlines() if line.strip()]
        status = Counter(str(e.get("status")) for e in entries)
        parts.append(
            f"<p>search log {_esc(run.rel(log))}: " + ", ".join(f"{k} {v}" for k, v in status.items()) + "</p>"
        )
        parts.append(
            "<details><summary>per field</summary>"
            + table(
                ["field", "status", "examples", "expanded", "search (s)"],
                [
                    [e.get("field"), e.get("status"), e.get("examples"), e.get("expanded"), e.get("search_s")]
                    for e in entries
                ],
            )
            + "</details>"
        )
    return "\n".join(parts)


# ---- the page ----------------------------------------------------------------------------------------------
def _files(root: Path, out: Path) -> list[Path]:
    return sorted(
        p
        for p in root.rglob("*")
        if p.is_file() and p != out and not any(part.startswith(".") for part in p.relative_to(root).parts)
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
    root = Path(run_dir)
    if not root.is_dir():
        raise InputError(str(root), "not a directory (give the directory a run wrote its results to)")
    out_path = Path(out) if out else root / REPORT_NAME
    run = _Run(root.resolve(), out_path.resolve(), int(embed_video_mb * 1e6), max_fields)
    files = _files(run.root, run.out)
    by_kind: dict[str, list[tuple[Path, Any]]] = {}
    for p in files:
        if p.suffix.lower() == ".json":
            try:
                obj = json.loads(p.read_text(encoding="utf-8"))
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                run.notes.append(f"{run.rel(p)}: not readable JSON ({exc})")
                continue
            by_kind.setdefault(_kind(obj), []).append((p, obj))
    builders: list[tuple[str, str, Callable[[_Run, Path, Any], str]]] = [
        ("gait-experiment", "Gait: learning experiments", _gait_experiment),
        ("gait-attempt", "Gait: single attempts", _gait_attempt),
        ("evaluation", "Terrain: closed-loop evaluation", _evaluation),
        ("tree", "Terrain: learned trees", _tree),
    ]
    for kind, heading, build in builders:
        items = by_kind.get(kind, [])
        if items:
            body = []
            for p, obj in items:
                run.used.add(p)
                try:
                    body.append(build(run, p, obj))
                except (KeyError, TypeError, ValueError) as exc:  # a file of the right kind but unexpected shape
                    run.notes.append(f"{run.rel(p)}: skipped ({type(exc).__name__}: {exc})")
            run.sections.append(f"<h2>{heading}</h2>\n" + "\n".join(body))
    examples = [s for p in files if p.suffix.lower() == ".csv" and (s := _examples(run, p))]
    if examples:
        run.sections.append("<h2>Terrain: training examples</h2>\n" + "\n".join(examples))
    media = [p for p in files if p.suffix.lower() in _MIME and p not in run.used]
    if media:
        run.sections.append("<h2>Figures and videos</h2>\n" + "\n".join(run.file_figure(p) for p in media))
    others = by_kind.get("other", [])
    if others:
        blocks = []
        for p, obj in others:
            text = json.dumps(obj, indent=2)
            cut = text[:4000] + ("\n…" if len(text) > 4000 else "")
            blocks.append(f"<details><summary>{_esc(run.rel(p))}</summary><pre>{_esc(cut)}</pre></details>")
        run.sections.append("<h2>Other results</h2>\n" + "\n".join(blocks))
    if not run.sections:
        run.sections.append('<p class="muted">Nothing planlearn wrote was found in this directory.</p>')
    listing = "".join(f"<li><code>{_esc(run.rel(p))}</code></li>" for p in files)
    notes = "".join(f"<li>{_esc(n)}</li>" for n in run.notes)
    heading = title or f"planlearn run: {root.name or root.resolve().name}"
    now = dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    page = (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{_esc(heading)}</title>'
        f"<style>{_CSS}</style></head><body>\n<h1>{_esc(heading)}</h1>\n"
        f'<p class="muted">{_esc(run.root)} — report written {now} by <code>planlearn report</code>.</p>\n'
        + "\n".join(run.sections)
        + (f"\n<h2>Notes</h2><ul>{notes}</ul>" if notes else "")
        + f"\n<h2>Files in the run</h2><ul>{listing}</ul>\n</body></html>\n"
    )
    atomic_write_text(out_path, page)
    return out_path


# ---- command line ------------------------------------------------------------------------------------------
def add_report_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", metavar="RUN_DIR", help="directory a run wrote its results to")
    p.add_argument("--out", default=None, help=f"HTML file to write (default RUN_DIR/{REPORT_NAME})")
    p.add_argument("--title", default=None, help="page title")
    p.add_argument("--max-fields", type=int, default=4, help="height maps with paths per evaluation")


def cmd_report(args: argparse.Namespace) -> int:
    path = write_report(args.run_dir, args.out, title=args.title, max_fields=args.max_fields)
    print(f"report: {path} ({path.stat().st_size / 1e3:.0f} kB, self-contained)")
    return 0
