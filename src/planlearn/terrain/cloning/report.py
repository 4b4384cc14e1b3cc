"""The terrain experiment's report, typed: what the recipe trained and how each controller did on the held-out
fields; the owner of its file format (``planlearn.terrain.recipe-report/1``, ``report.json`` in the work directory).

:class:`RecipeReport` holds the training (fields searched, paths found, each DAgger round), every tree (its size, its
accuracies, its success on the test fields), the other controllers' summaries and, for a pattern mix, the success
per pattern. :meth:`RecipeReport.table` is the Markdown report (``report.md``) with the commands that reproduce each
stage.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from planlearn.formats import FormatError, JsonObject, SavedJson, expect_format
from planlearn.terrain.control.evaluation import ControllerSummary, Evaluation, FieldResult, format_table
from planlearn.terrain.world.sources import FieldSource

FORMAT = "planlearn.terrain.recipe-report/1"
DAGGER_TREE = "sklearn, + DAgger"  # the tree evaluated beside the other controllers, and shipped
TREE_HEADER = (
    "| tree | examples | leaves | rules (as printed) | depth | training accuracy | field-grouped CV accuracy |\n"
    "|---|---|---|---|---|---|---|\n"
)


@dataclass(frozen=True)
class TreeRow:
    """One trained tree: its data, its size, its accuracies and how it drove on the test fields.

    Attributes:
        name: which tree (``sklearn, instructor's paths only``, ``sklearn, + DAgger``, ``J48, same data``).
        examples: the rows it learned from.
        leaves: its leaves.
        rules: its rules as printed (a subtree deciding one action is one rule).
        depth: its depth.
        training_accuracy: the share of its own rows it labels as the instructor did.
        cv_accuracy: the same on fields held out by field-grouped cross-validation (None: not run).
        summary: its runs on the test fields.
    """

    name: str
    examples: int
    leaves: int
    rules: int
    depth: int
    training_accuracy: float
    cv_accuracy: float | None
    summary: ControllerSummary

    def row(self) -> str:
        cv = "—" if self.cv_accuracy is None else f"{self.cv_accuracy:.1%}"
        return (f"| {self.name} | {self.examples} | {self.leaves} | {self.rules} | {self.depth} | "
                f"{self.training_accuracy:.1%} | {cv} |")  # fmt: skip


@dataclass(frozen=True)
class PatternRow:
    """One test pattern's fields: each controller's rate, the fields no path crosses, the tree on the others.

    Attributes:
        pattern: the pattern (a group of test fields).
        rates: each controller's ``k/n = p%``.
        fields: the pattern's test fields.
        no_path: the fields the instructor (it knows the whole field) found no path across.
        tree_on_crossable: the DAgger tree's rate on the other fields (``—`` when none is left).
    """

    pattern: str
    rates: Mapping[str, str]
    fields: int
    no_path: tuple[str, ...]
    tree_on_crossable: str

    @classmethod
    def of(cls, pattern: str, group: Evaluation) -> PatternRow:
        blocked = tuple(f.field_id for f in group.fields if _no_path(f))
        crossable = group.subset([f.field_id for f in group.fields if not _no_path(f)])
        tree = crossable.summary()["tree"].rate() if "tree" in group.controllers and crossable.fields else "—"
        rates = {c: s.rate() for c, s in group.summary().items()}
        return cls(pattern, rates, len(group.fields), blocked, tree)

    def row(self, controllers: Sequence[str]) -> str:
        blocked = f"{len(self.no_path)}/{self.fields} ({', '.join(self.no_path)})" if self.no_path else "0"
        rates = " | ".join(self.rates[c] for c in controllers)
        return f"| {self.pattern} | {rates} | {blocked} | {self.tree_on_crossable} |"


def _no_path(result: FieldResult) -> bool:
    run = result.runs.get("instructor")
    return run is not None and run.reason == "no-path"


def per_pattern(main: Evaluation, groups: Mapping[str, Sequence[FieldSource]]) -> tuple[PatternRow, ...]:
    """Each test group's row, from the main evaluation (every controller on every test field)."""
    return tuple(PatternRow.of(name, main.subset([s.field_id for s in sources])) for name, sources in groups.items())


@dataclass(frozen=True)
class RecipeReport(SavedJson):
    """What ``planlearn terrain experiment`` (``run_recipe``) measured.

    Attributes:
        title: what was trained and tested on.
        command: the command that reproduces the run.
        workdir: its work directory.
        by_hand: the commands that run the same stages one by one.
        train_fields: the training fields the instructor searched.
        paths_found: the fields it found a path across.
        base_examples: the rows its paths gave.
        rounds: each DAgger round, as the report says it.
        trees: every tree trained, the DAgger tree among them.
        controllers: the other controllers' runs on the test fields (instructor, always-forward, random).
        patterns: with a pattern mix, each test pattern's row (in the main evaluation's controller order).
        controller_order: the main evaluation's controllers, in order.
        instructor_budget: the instructor's expansions per field.
        why_not_j48: why Weka's J48 was not trained (None: it was).
        wall_time_s: how long the run took.
        workers: its processes.
    """

    FORMAT: ClassVar[str] = FORMAT
    KIND: ClassVar[str] = "a terrain experiment report (report.json)"

    title: str
    command: str
    workdir: str
    by_hand: tuple[str, ...]
    train_fields: int
    paths_found: int
    base_examples: int
    rounds: tuple[str, ...]
    trees: tuple[TreeRow, ...]
    controllers: Mapping[str, ControllerSummary]
    patterns: tuple[PatternRow, ...] = ()
    controller_order: tuple[str, ...] = ()
    instructor_budget: int = 400
    why_not_j48: str | None = None
    wall_time_s: float = 0.0
    workers: int = 2

    def tree(self, name: str = DAGGER_TREE) -> TreeRow:
        """The tree ``name`` (by default the DAgger tree, the one the recipe keeps)."""
        return next(t for t in self.trees if t.name == name)

    def table(self) -> str:
        """The Markdown report (``report.md``)."""
        summaries = {f"tree ({t.name})": t.summary for t in self.trees} | dict(self.controllers)
        best, inst = self.tree().summary.success_rate, self.controllers["instructor"].success_rate
        fwd = self.controllers["always-forward"].success_rate
        ratio = best / inst if inst else math.nan
        parts = [
            f"## Terrain: the learned tree {self.title}\n",
            f"Command: `{self.command}` (work directory `{self.workdir}`, resumable). The same by hand: "
            + ", ".join(f"`{c}`" for c in self.by_hand) + ".\n",
            f"Training: {self.train_fields} fields, the instructor found paths on {self.paths_found} "
            f"({self.base_examples} examples); DAgger {'; '.join(self.rounds) or 'none'}.\n",
            format_table(summaries) + "\n",
            *self._pattern_part(),
            f"Tree (DAgger) success {best:.0%} = {ratio:.0%} of the instructor's {inst:.0%} (target ≥ 90 %), "
            f"{100 * (best - fwd):+.0f} points against always-forward {fwd:.0%} (target ≥ +20).\n",
            TREE_HEADER + "\n".join(t.row() for t in self.trees) + "\n",
            *([] if self.why_not_j48 is None else [f"J48 not run: {self.why_not_j48}.\n"]),
            f"Wall time {self.wall_time_s:.0f} s on {self.workers} processes.\n",
        ]  # fmt: skip
        return "\n".join(parts)

    def _pattern_part(self) -> list[str]:
        if not self.patterns:
            return []
        order = self.controller_order
        head = "| pattern | " + " | ".join(order) + " | instructor: no path | tree on crossable fields |"
        rows = [head, "|---|" + "---|" * (len(order) + 2), *(p.row(order) for p in self.patterns)]
        return [
            "Per pattern (the tree is the DAgger tree):\n",
            "\n".join(rows) + "\n",
            f"No path: the instructor's search (it knows the whole field) found none within {self.instructor_budget} "
            "expansions; such fields stay in every rate above, and the last column leaves them out.\n",
        ]  # fmt: skip

    def to_json(self) -> JsonObject:
        return {
            "format": FORMAT,
            "title": self.title, "command": self.command, "workdir": self.workdir, "by_hand": list(self.by_hand),
            "train_fields": self.train_fields, "paths_found": self.paths_found, "base_examples": self.base_examples,
            "rounds": list(self.rounds),
            "trees": [{**{k: v for k, v in t.__dict__.items() if k != "summary"}, "summary": t.summary.to_json()}
                      for t in self.trees],
            "controllers": {n: s.to_json() for n, s in self.controllers.items()},
            "patterns": [{"pattern": p.pattern, "rates": dict(p.rates), "fields": p.fields, "no_path": list(p.no_path),
                          "tree_on_crossable": p.tree_on_crossable} for p in self.patterns],
            "controller_order": list(self.controller_order), "instructor_budget": self.instructor_budget,
            "why_not_j48": self.why_not_j48, "wall_time_s": self.wall_time_s, "workers": self.workers,
        }  # fmt: skip

    @classmethod
    def from_json(cls, obj: Any) -> RecipeReport:
        o = expect_format(obj, (FORMAT,))
        trees = tuple(TreeRow(**{**t, "summary": _summary(t["summary"])}) for t in o["trees"])
        patterns = tuple(PatternRow(p["pattern"], dict(p["rates"]), int(p["fields"]), tuple(p["no_path"]),
                                    str(p["tree_on_crossable"])) for p in o.get("patterns", []))  # fmt: skip
        return cls(
            title=str(o["title"]), command=str(o["command"]), workdir=str(o["workdir"]),
            by_hand=tuple(map(str, o["by_hand"])), train_fields=int(o["train_fields"]),
            paths_found=int(o["paths_found"]), base_examples=int(o["base_examples"]),
            rounds=tuple(map(str, o["rounds"])), trees=trees,
            controllers={str(n): _summary(s) for n, s in o["controllers"].items()}, patterns=patterns,
            controller_order=tuple(o.get("controller_order", ())), instructor_budget=int(o["instructor_budget"]),
            why_not_j48=o.get("why_not_j48"), wall_time_s=float(o["wall_time_s"]), workers=int(o["workers"]),
        )  # fmt: skip


def _summary(obj: Any) -> ControllerSummary:
    if not isinstance(obj, Mapping):
        raise FormatError(f"a controller's summary is an object, got {type(obj).__name__}")
    return ControllerSummary(
        fields=int(obj["fields"]), successes=int(obj["successes"]), failures=dict(obj["failures"]),
        mean_actions=float(obj["mean_actions"]), mean_actions_success=obj.get("mean_actions_success"),
        mean_distance_m=float(obj["mean_distance_m"]),
    )  # fmt: skip
