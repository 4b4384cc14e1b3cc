"""The report's sections, one per kind of result file planlearn writes (recognised by its format, or by what its
reader reads, never by its name): gait experiments and attempts, terrain evaluations, learned trees, and examples
CSVs with their search logs.

Every value read from a file reaches the page through :func:`planlearn.viz.html.esc` or a helper of that module
that calls it; a file of the right kind but the wrong shape raises one of :data:`CONTENT_ERRORS`, which the
report turns into a note; a torn or malformed line of a search log is skipped with a note.
"""

from __future__ import annotations

import csv
import re
from collections import Counter
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from planlearn.errors import PlanlearnError
from planlearn.formats import FormatError
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.experiment import PAPER, PAPER_NAME, Experiment
from planlearn.io import read_json_objects
from planlearn.terrain.control.evaluation import FORMAT as EVAL_FORMAT
from planlearn.terrain.learning.examples import ID_COLUMNS, LABEL_COLUMN
from planlearn.terrain.learning.trees import FORMAT as TREE_FORMAT
from planlearn.terrain.learning.trees import format_rules, model_from_json
from planlearn.terrain.world.stepfield import FieldConfig
from planlearn.viz.gait_plots import plot_learning_curves, plot_trials_histogram
from planlearn.viz.html import Raw, ReportRun, clip, esc, num, outcome_cell, table
from planlearn.viz.html import text_of as _text
from planlearn.viz.terrain_plots import (
    field_of_entry,
    map_png_path,
    paths_from_evaluation,
    plot_evaluation_summary,
    plot_height_map,
)
from planlearn.viz.tree_plots import plot_tree

# What hostile or damaged content can raise in a section: wrong types and shapes (a list where a mapping was
# expected, text where a number was), nesting too deep for Python, a file that cannot be read, and planlearn's own
# InputError from the readers the sections reuse. Each becomes a note in the page, never a traceback.
CONTENT_ERRORS: tuple[type[BaseException], ...] = (
    LookupError, TypeError, ValueError, AttributeError, ArithmeticError, RecursionError, OSError, PlanlearnError,
)  # fmt: skip


def kind_of(obj: Any) -> str:
    if not isinstance(obj, dict):
        return "other"
    if obj.get("format") == EVAL_FORMAT:
        return "evaluation"
    if obj.get("format") == TREE_FORMAT:
        return "tree"
    return _gait_kind(obj) or "other"


def _gait_kind(obj: dict[str, Any]) -> str | None:
    """A gait experiment or attempt by its format; a file without one (written before formats were named) by what
    the experiment's or the attempt's loader reads; another gait format that holds an attempt's record (a robot
    run's state file) as an attempt."""
    fmt = obj.get("format")
    if fmt == Experiment.FORMAT:
        return "gait-experiment"
    if fmt == Attempt.FORMAT:
        return "gait-attempt"
    readers: dict[str, Callable[[Any], object]] = {"gait-experiment": Experiment.from_json} if fmt is None else {}
    if fmt is None or (isinstance(fmt, str) and fmt.startswith("planlearn.gait.")):
        readers["gait-attempt"] = Attempt.from_record
    for kind, read in readers.items():
        try:
            read(obj)
        except (FormatError, TypeError, ValueError, RecursionError):
            continue
        return kind
    return None


def gait_experiment(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> str:
    """An experiment file: its row beside the paper's, its settings, each attempt, the figures."""
    experiment = Experiment.from_json(obj)
    cfg, attempts = experiment.config, experiment.attempts
    kind = "plan-constrained" if cfg.constrained else "unconstrained ablation"
    keys = ("attempts", "successes", "min", "max", "mean", "median")
    parts = [
        f"<h3>{esc(run.rel(path))}: gait experiment ({kind})</h3>",
        table(
            ["", *keys],
            [
                [f"planlearn ({kind})", *(getattr(experiment.summary(), k) for k in keys)],
                [PAPER_NAME, *(getattr(PAPER, k) for k in keys)],
            ],
            digits=1,
        ),
        '<p class="muted">Trials statistics are over the successful attempts, as the paper reports them. '
        f"Target {esc(f'{cfg.target_m:g}')} m; trial budget {num(cfg.hill.max_trials)}; "
        f"time limit {num(cfg.time_limit_s, 0)} s per trial.</p>",
    ]
    rows = [
        [
            a.seed,
            outcome_cell(a.success, "success" if a.success else "failure"),
            a.trials,
            a.best_distance_m,
            a.mass_scale,
            a.friction_scale,
            a.restarts,
            a.wall_time_s,
        ]
        for a in attempts
    ]
    parts.append(
        table(
            ["seed", "outcome", "trials", "best distance (m)", "mass scale", "friction scale", "restarts", "wall (s)"],
            rows,
        )
    )
    for suffix, draw, caption in (
        (".curves.png", lambda out: plot_learning_curves(attempts, out, cfg.target_m), "distance per trial"),
        (".trials.png", lambda out: plot_trials_histogram(attempts, out), "trials needed"),
    ):
        png = run.beside(path, suffix)
        parts.append(run.file_figure(png, caption) if png else run.drawn_figure(draw, caption))
    return "\n".join(parts)


def gait_attempt(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> str:
    """An attempt's record (``gait learn --json``, or a robot run's state file): its outcome, curve, parameters."""
    attempt = Attempt.from_record(obj)
    verdict = "reached the target" if attempt.success else "did not reach the target"
    parts = [
        f"<h3>{esc(run.rel(path))}: gait learning attempt, seed {esc(clip(attempt.seed))}</h3>",
        f"<p>{verdict} after {num(attempt.trials)} trials; best distance {num(attempt.best_distance_m)} m.</p>",
        run.drawn_figure(lambda out: plot_learning_curves([attempt], out), "distance per trial"),
        "<details><summary>learned parameters</summary>",
        table(["parameter", "value"], [[k, v] for k, v in attempt.best_params.items()], digits=4),
        "</details>",
    ]
    return "\n".join(parts)


_SUMMARY_HEADER = [
    "controller", "successes", "fields", "success rate", "failures", "mean actions", "mean actions (successes)",
    "mean distance (m)",
]  # fmt: skip


def evaluation(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> str:
    """An evaluation JSON: the summary per controller, its figure, the outcome per field, height maps with paths."""
    summary: Mapping[str, Mapping[str, Any]] = obj.get("summary", {})
    rows = []
    for name, s in summary.items():
        fails = ", ".join(f"{k} {v}" for k, v in s.get("failures", {}).items()) or "—"
        rows.append([name, s["successes"], s["fields"], s["success_rate"], Raw(esc(clip(fails))), s["mean_actions"],
                     s.get("mean_actions_success"), s.get("mean_distance_m")])  # fmt: skip
    model = obj.get("model")
    parts = [
        f"<h3>{esc(run.rel(path))}: closed-loop terrain evaluation</h3>",
        f"<p>{num(len(obj.get('fields', [])))} fields; model {esc(clip(model)) if model else '(none: tree left out)'}; "
        f"wall time {num(obj.get('wall_time_s'), 1)} s.</p>",
        table(_SUMMARY_HEADER, rows),
    ]
    world = obj.get("world")
    nominal = {"friction_scale": 1, "mass_scale": 1, "actuation_noise": 0}
    if isinstance(world, Mapping) and any(world.get(k, v) != v for k, v in nominal.items()):  # a reality gap
        shown = ", ".join(f"{esc(clip(k))} {num(v) if isinstance(v, int | float) else esc(clip(v))}"
                          for k, v in world.items())  # fmt: skip
        parts.insert(2, f"<p>Driven in a world the planners do not know: {shown}.</p>")
    png = run.beside(path, ".summary.png")
    if png:
        parts.append(run.file_figure(png, "outcome per controller"))
    else:
        parts.append(run.drawn_figure(lambda out: plot_evaluation_summary(obj, out), "outcome per controller"))
    parts += _per_field(obj, list(obj.get("controllers", summary)))
    parts += _height_maps(run, path, obj)
    return "\n".join(parts)


def _per_field(obj: Mapping[str, Any], controllers: list[str]) -> list[str]:
    field_rows = []
    for entry in obj.get("fields", []):
        cells: list[object] = [entry["field"]]
        for c in controllers:
            r = entry["controllers"].get(c)
            if r is None:
                cells += ["–", None, None]
                continue
            ok = r["outcome"] == "success"
            cells += [outcome_cell(ok, "success" if ok else r["reason"]), r["actions"], r["distance_m"]]
        field_rows.append(cells)
    header = ["field"] + [f"{c} {what}" for c in controllers for what in ("outcome", "actions", "distance (m)")]
    return ["<details><summary>per field</summary>", table(header, field_rows), "</details>"]


def _height_maps(run: ReportRun, path: Path, obj: Mapping[str, Any]) -> list[str]:
    """The maps beside the JSON, else drawn from the paths it records, for the first ``run.max_fields`` fields."""
    parts: list[str] = []
    try:
        recorded = paths_from_evaluation(obj)
    except CONTENT_ERRORS as exc:  # the tables are still worth showing without the paths
        run.note(f"{run.rel(path)}: recorded paths not readable ({type(exc).__name__}: {exc})")
        recorded = {}
    shown = 0
    for entry in obj.get("fields", []):
        if shown >= run.max_fields:
            break
        fid = _text(entry["field"])
        caption = f"{fid}: paths from above"
        png = map_png_path(path, fid)
        if _is_file(png):  # written beside the JSON (by `plot evaluation`, possibly re-traced)
            parts.append(run.file_figure(png, caption))
        elif fid in recorded and (fld := _field(run, path, entry)) is not None:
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
    return parts


_MAX_POSTS = 250_000  # far more posts than any field planlearn generates (144 a pallet), far fewer than fill memory


def _field(run: ReportRun, path: Path, entry: Mapping[str, Any]) -> Any:
    """The field an entry names, to draw its paths on; None (with a note) if it cannot be rebuilt, or if its
    record asks for a field so large that generating it would exhaust the machine."""
    fid = _text(entry["field"])
    if _posts_claimed(entry) > _MAX_POSTS:
        run.note(f"{run.rel(path)}: field {fid!r} not drawn: its record names a field of over {_MAX_POSTS} posts")
        return None
    try:
        return field_of_entry(entry, path.parent, str(path))
    except CONTENT_ERRORS as exc:
        run.note(f"{run.rel(path)}: field {fid!r} not drawn ({type(exc).__name__}: {exc})")
        return None


def _posts_claimed(entry: Mapping[str, Any]) -> float:
    """How many posts a generated field would have, by its source's options (format /2) or the pallets of its id
    (``randomx3-s1``); 0 for a CSV, which is read as it is."""
    default = FieldConfig()
    source = entry.get("source")
    if isinstance(source, Mapping) and "csv" not in source:
        config = source["config"] if isinstance(source.get("config"), Mapping) else {}
        posts = 1.0
        for key in ("rows_per_pallet", "cols", "pallets"):  # clamped first: a 400-digit int is not a float
            d = config.get(key, getattr(default, key))
            posts *= min(abs(d), _MAX_POSTS + 1) if isinstance(d, int | float) else 1
        return posts
    pallets = re.search(r"x(\d+)-s\d+$", _text(entry.get("field")))
    if pallets is None:
        return 0.0
    count = int(pallets[1]) if len(pallets[1]) <= 9 else _MAX_POSTS + 1
    return float(count * default.rows_per_pallet * default.cols)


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


def _read_log(run: ReportRun, log: Path) -> list[dict[str, Any]]:
    """A search log's entries. A line that is not a JSON object — a torn last line from an interrupted append,
    which ``planlearn terrain instruct`` tolerates too (``cloning.collect.read_log``) — is skipped with a note."""
    entries, skipped = read_json_objects(log)
    if skipped:
        lines = ", ".join(map(str, skipped[:10])) + (" …" if len(skipped) > 10 else "")
        run.note(f"{run.rel(log)}: skipped {len(skipped)} line(s) that are not a JSON object (line {lines})")
    return entries
