"""The report's terrain sections: an evaluation (read as :class:`~planlearn.terrain.control.evaluation.Evaluation`),
a learned tree, and an examples CSV with its search log.

Every value read from a file reaches the page through :func:`planlearn.viz.html.esc` or a helper of that module that
calls it; a file of the right kind but the wrong shape raises one of the report's content errors, which it turns
into a note.
"""

from __future__ import annotations

import csv
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from planlearn.io import JsonObject, read_json_objects
from planlearn.terrain.control.evaluation import ControllerSummary, Evaluation, FieldResult
from planlearn.terrain.learning.examples import ID_COLUMNS, LABEL_COLUMN
from planlearn.terrain.learning.trees import format_rules, model_from_json
from planlearn.terrain.world.stepfield import StepField
from planlearn.viz.html import CONTENT_ERRORS, Raw, ReportRun, clip, esc, num, outcome_cell, table
from planlearn.viz.terrain_plots import (
    evaluation_paths,
    field_of,
    map_png_path,
    plot_evaluation_summary,
    plot_height_map,
)
from planlearn.viz.tree_plots import plot_tree

_SUMMARY_HEADER = [
    "controller", "successes", "fields", "success rate", "failures", "mean actions", "mean actions (successes)",
    "mean distance (m)",
]  # fmt: skip
_MAX_POSTS = 250_000  # far more posts than any field planlearn generates (144 a pallet), far fewer than fill memory


def _summary_rows(summary: Mapping[str, ControllerSummary]) -> list[list[object]]:
    rows: list[list[object]] = []
    for name, s in summary.items():
        fails = ", ".join(f"{k} {v}" for k, v in s.failures.items()) or "—"
        rows.append([name, s.successes, s.fields, s.success_rate, Raw(esc(clip(fails))), s.mean_actions,
                     s.mean_actions_success, s.mean_distance_m])  # fmt: skip
    return rows


def evaluation(run: ReportRun, path: Path, obj: Any) -> str:
    """An evaluation JSON: the summary per controller (and per pattern, when it has several), its figure, the
    outcome per field, height maps with paths."""
    ev = Evaluation.from_json(obj)
    parts = [
        f"<h3>{esc(run.rel(path))}: closed-loop terrain evaluation</h3>",
        f"<p>{num(len(ev.fields))} fields; model {esc(clip(ev.model)) if ev.model else '(none named)'}; "
        f"wall time {num(ev.wall_time_s, 1)} s.</p>",
        table(_SUMMARY_HEADER, _summary_rows(ev.summary())),
    ]
    if not ev.world.nominal:  # a reality gap
        parts.insert(2, f"<p>Driven in a world the planners do not know: {esc(ev.world.describe())}.</p>")
    parts += _per_pattern(ev)
    png = run.beside(path, ".summary.png")
    if png:
        parts.append(run.file_figure(png, "outcome per controller"))
    else:
        parts.append(run.drawn_figure(lambda out: plot_evaluation_summary(ev, out), "outcome per controller"))
    parts += _per_field(ev)
    parts += _height_maps(run, path, ev)
    return "\n".join(parts)


def _per_pattern(ev: Evaluation) -> list[str]:
    """Each controller's success per pattern (a CSV is a group of its own), when the fields are of several, and the
    fields the instructor (who knows the whole field) found no path across: what no controller can be asked to
    cross."""
    groups = ev.by_group()
    if len(groups) < 2:
        return []
    blocked = "instructor" in ev.controllers
    rows: list[list[object]] = []
    for name, part in groups.items():
        summary = part.summary()
        row: list[object] = [name, len(part.fields), *(summary[c].rate() for c in ev.controllers)]
        if blocked:
            row.append(sum(f.runs["instructor"].reason == "no-path" for f in part.fields))
        rows.append(row)
    header = ["pattern", "fields", *ev.controllers, *(["instructor: no path"] if blocked else [])]
    return ["<p>Per pattern (successes / fields = success rate):</p>", table(header, rows)]


def _per_field(ev: Evaluation) -> list[str]:
    rows: list[list[object]] = []
    for result in ev.fields:
        cells: list[object] = [result.field_id]
        for c in ev.controllers:
            r = result.runs[c]
            cells += [outcome_cell(r.success, "success" if r.success else r.reason), r.actions, r.distance_m]
        rows.append(cells)
    header = ["field"] + [f"{c} {what}" for c in ev.controllers for what in ("outcome", "actions", "distance (m)")]
    return ["<details><summary>per field</summary>", table(header, rows), "</details>"]


def _height_maps(run: ReportRun, path: Path, ev: Evaluation) -> list[str]:
    """The maps beside the JSON, else drawn from the paths it records, for the first ``run.max_fields`` fields."""
    parts: list[str] = []
    recorded = evaluation_paths(ev)
    shown = 0
    for result in ev.fields:
        if shown >= run.max_fields:
            break
        fid = result.field_id
        caption = f"{fid}: paths from above"
        png = map_png_path(path, fid)
        if _is_file(png) and run.inside(png):  # written beside the JSON by `terrain evaluate` or `plot evaluation`
            parts.append(run.file_figure(png, caption))
        elif fid in recorded:
            try:
                fld = _field(run, path, result)
            except CONTENT_ERRORS as exc:
                run.note(f"{run.rel(path)}: field {fid!r} not drawn ({type(exc).__name__}: {exc})")
                continue
            if fld is None:
                continue
            paths, outcomes = recorded[fid]

            def draw(out: Path, f: StepField = fld, p: Any = paths, o: Any = outcomes, c: str = caption) -> Path:
                return plot_height_map(f, out, p, outcomes=o, title=c)

            parts.append(run.drawn_figure(draw, caption))
        else:
            continue
        shown += 1
    if not shown:
        parts.append('<p class="muted">No height maps with paths: no field of this evaluation could be rebuilt.</p>')
    return parts


def _field(run: ReportRun, path: Path, result: FieldResult) -> StepField | None:
    """The field a result was driven on, to draw its paths on; None (with a note) when it cannot be rebuilt: its
    CSV is outside the run directory or not there, or its source asks for more posts than a page should draw."""
    source = result.source
    if source.path is not None:
        csv_path = next((p for p in (path.parent / source.path, Path(source.path)) if _is_file(p)), None)
        if csv_path is None or not run.inside(csv_path):
            run.note(f"{run.rel(path)}: field {result.field_id!r} not drawn: its CSV is not in the run directory")
            return None
    else:
        posts = source.config.rows_per_pallet * source.config.pallets * source.config.cols
        if posts > _MAX_POSTS:
            run.note(f"{run.rel(path)}: field {result.field_id!r} not drawn: its record names a field of over "
                     f"{_MAX_POSTS} posts")  # fmt: skip
            return None
    return field_of(result, path.parent, str(path))


def _is_file(p: Path) -> bool:
    try:
        return p.is_file()
    except OSError:  # a name too long for the file system: a field id no file can be named after
        return False


def tree(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> str:
    params = ", ".join(f"{k}={v}" for k, v in (obj.get("params") or {}).items()) or "—"
    parts = [
        f"<h3>{esc(run.rel(path))}: learned tree</h3>",
        table(
            ["learner", "parameters", "leaves", "depth", "features", "classes"],
            [[obj.get("learner"), params, obj.get("leaves"), obj.get("depth"), len(obj.get("feature_names", [])),
              ", ".join(obj.get("classes", []))]],
            left=2,
        ),
    ]  # fmt: skip
    png = run.beside(path, ".tree.png")
    parts.append(run.file_figure(png, "the tree") if png else run.drawn_figure(lambda o: plot_tree(obj, o), "tree"))
    try:
        rules = format_rules(model_from_json(obj, str(path)))
        parts.append(f"<details><summary>rules</summary><pre>{esc(rules)}</pre></details>")
    except Exception as exc:  # a malformed model still gets its table
        parts.append(f'<p class="bad">cannot read the rules: {esc(clip(exc))}</p>')
    return "\n".join(parts)


def examples(run: ReportRun, path: Path) -> str | None:
    """An examples CSV from ``terrain instruct`` (header ``field, step, …, action``); None for other CSVs."""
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
        f"<h3>{esc(run.rel(path))}: training examples</h3>",
        f"<p>{num(total)} examples from {num(len(fields))} fields, {num(len(header) - 3)} features.</p>",
        table(["action", "examples", "share"], [[a, n, n / total] for a, n in actions.most_common()]),
    ]
    log = path.with_name(path.stem + ".fields.jsonl")
    if _is_file(log) and run.inside(log):
        run.used.add(log)
        entries = _read_log(run, log)
        status = Counter(clip(e.get("status"), 200) for e in entries)
        counts = ", ".join(f"{esc(k)} {v}" for k, v in status.items())
        parts.append(f"<p>search log {esc(run.rel(log))}: {counts}</p>")
        rows = [[e.get("field"), e.get("status"), e.get("examples"), e.get("expanded"), e.get("search_s")]
                for e in entries]  # fmt: skip
        header = ["field", "status", "examples", "expanded", "search (s)"]
        parts.append(f"<details><summary>per field</summary>{table(header, rows)}</details>")
    return "\n".join(parts)


def _read_log(run: ReportRun, log: Path) -> list[JsonObject]:
    """A search log's entries. A line that is not a JSON object — a torn last line from an interrupted append,
    which ``planlearn terrain instruct`` tolerates too (``cloning.collect.read_log``) — is skipped with a note."""
    entries, skipped = read_json_objects(log)
    if skipped:
        lines = ", ".join(map(str, skipped[:10])) + (" …" if len(skipped) > 10 else "")
        run.note(f"{run.rel(log)}: skipped {len(skipped)} line(s) that are not a JSON object (line {lines})")
    return entries
