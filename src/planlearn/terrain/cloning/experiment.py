"""The whole terrain experiment in one resumable run: instruct → train → DAgger → evaluate on held-out fields.

Every stage writes into one work directory and resumes from it (``instruct`` and ``dagger`` append per field;
models are retrained deterministically), so the long benchmark can be interrupted; the recipe is recorded in
``recipe.json`` and a resume under another one is refused. Seeds never overlap: training fields from 10000, DAgger
fields from 20000, test fields from 0 (the calibration's default random fields). With a pattern mix the training and
DAgger fields are drawn from it (``PatternMix``) and the test fields are ``test_fields`` of each of its patterns,
reported per pattern, with the fields where the instructor finds no path counted as such. ``run_recipe`` returns
Markdown with the commands that reproduce each stage and writes it to ``report.md``."""

from __future__ import annotations

import dataclasses
import itertools
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from planlearn.config import check_knobs, knob
from planlearn.errors import InputError
from planlearn.io import JsonObject, JsonValue, atomic_write_json, atomic_write_text, read_json
from planlearn.locks import exclusive
from planlearn.records import differences, listed, plain
from planlearn.terrain.cloning.collect import log_path
from planlearn.terrain.cloning.dagger import DaggerConfig, DaggerRound, dagger
from planlearn.terrain.cloning.instruct import instruct
from planlearn.terrain.cloning.report import RecipeReport, TreeRow, per_pattern
from planlearn.terrain.control.controllers import (
    DEFAULT_CONTROLLERS,
    ControllerSettings,
    TreeController,
    make_controller,
)
from planlearn.terrain.control.evaluate import evaluate
from planlearn.terrain.control.evaluation import ControllerSummary, Evaluation
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.examples import Examples, read_example_sets, read_examples
from planlearn.terrain.learning.j48 import j48_refuses, weka_available
from planlearn.terrain.learning.learners import LEARNERS, fit_tree
from planlearn.terrain.learning.trees import TreeModel, save_model
from planlearn.terrain.learning.validation import cross_validate
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.sources import FieldSource, PatternMix, PatternSpec, sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig


@dataclass(frozen=True)
class Recipe:
    """Every setting of the terrain experiment (``run_recipe``): each stage's fields, the learners, the searches."""

    pattern: str = knob("random", choices=tuple(sorted(PATTERNS)))
    """The topography of every field, training, DAgger and test, unless there is a mix."""
    mix: PatternMix | None = None
    """Draw the training and DAgger fields from this mix of patterns and weights (``random=4,rubble=3``), and test on
    ``test_fields`` of each of its patterns, reported per pattern."""
    fields: FieldConfig = field(default_factory=FieldConfig)
    """The fields' shape (more than one pallet with a mix: mixed courses, as in Figure 1)."""
    train_fields: int = knob(400, low=1, high=100_000)  # each field minutes of search: days of work
    """Fields the instructor's paths are recorded on."""
    train_seed: int = knob(10000, low=0, high=2**32 - 1)
    """The first training field's seed."""
    dagger_rounds: int = knob(3, low=0, high=1000)
    """DAgger rounds after the instructor's examples."""
    dagger_fields: int = knob(60, low=1, high=100_000)
    """Fields per DAgger round."""
    dagger_seed: int = knob(20000, low=0, high=2**32 - 1)
    """The first DAgger field's seed."""
    test_fields: int = knob(50, low=1, high=100_000)
    """Held-out fields the controllers are evaluated on (of each pattern, with a mix)."""
    test_seed: int = knob(0, low=0, high=2**32 - 1)
    """The first test field's seed."""
    sklearn: JsonObject = field(default_factory=lambda: {"min_samples_leaf": 5, "ccp_alpha": 0.0})
    """The scikit-learn tree's settings."""
    j48: JsonObject = field(default_factory=lambda: {"confidence": 0.25, "min_instances": 5})
    """Weka J48's settings (trained when Weka is available)."""
    instructor: InstructorConfig = field(default_factory=InstructorConfig)
    """The instructor's search on the training fields."""
    dagger: DaggerConfig = field(default_factory=lambda: DaggerConfig(query=InstructorConfig(budget=100)))
    """The DAgger rounds' settings (their number is ``dagger_rounds``)."""
    failure_rounds: int = knob(0, low=0, high=1000)
    """Rounds after DAgger's that label only where the tree failed (no state of a run it crossed; the window up to 4
    states past a failure's onset), from the DAgger tree, into ``dagger-failures.csv``; 0: none."""
    failure_fields: int = knob(80, low=1, high=100_000)
    """Fields per failure round."""
    failure_seed: int = knob(44000, low=0, high=2**32 - 1)
    """The first failure round's field seed."""
    failure_dagger: DaggerConfig = field(
        default_factory=lambda: DaggerConfig(query=InstructorConfig(budget=100), success_states=0, after_onset=4)
    )
    """The failure rounds' settings (their number is ``failure_rounds``)."""
    cv_folds: int = knob(5, low=0, high=1000)  # each fold fits another tree: past a thousand is a typo
    """Folds of the field-grouped cross-validation reported for each tree (0 or 1: none)."""

    def __post_init__(self) -> None:
        check_knobs(self)

    @property
    def dagger_config(self) -> DaggerConfig:
        """The DAgger settings with ``dagger_rounds`` rounds."""
        return replace(self.dagger, rounds=self.dagger_rounds)

    @property
    def failure_config(self) -> DaggerConfig:
        """The failure rounds' settings with ``failure_rounds`` rounds."""
        return replace(self.failure_dagger, rounds=self.failure_rounds)

    @property
    def training(self) -> PatternSpec:
        """What the training and DAgger fields are drawn from."""
        return self.mix if self.mix is not None else self.pattern

    @property
    def test_patterns(self) -> tuple[str, ...]:
        """The patterns the test fields are drawn from: the mix's, or ``pattern``."""
        return self.mix.names if self.mix is not None else (self.pattern,)

    def test_groups(self, n_test: int) -> dict[str, list[FieldSource]]:
        """The held-out fields, by group.

        Args:
            n_test: fields per test pattern (the same seeds for each: other patterns, other fields); with a mix of
                courses of several pallets, as many mixed courses too.

        Returns:
            Each group's fields, by its name (the pattern, ``randomx2``, ``mixed courses of 2``)."""
        groups = {f"{p}x{self.fields.pallets}" if self.fields.pallets > 1 else p:
                  sources_from_seeds(n_test, self.test_seed, p, self.fields) for p in self.test_patterns}  # fmt: skip
        if self.mix is not None and self.fields.pallets > 1:
            groups[f"mixed courses of {self.fields.pallets}"] = sources_from_seeds(
                n_test, self.test_seed, self.mix, self.fields
            )
        return groups

    def test_sources(self, n_test: int) -> list[FieldSource]:
        """Every held-out field once (a mixed course of one pattern throughout is in two groups).

        Args:
            n_test: fields per test pattern.

        Returns:
            The fields, in group order."""
        return list(dict.fromkeys(s for group in self.test_groups(n_test).values() for s in group))


QUICK = Recipe(train_fields=12, dagger_rounds=1, dagger_fields=6, test_fields=4, cv_folds=3, failure_fields=6)
"""A small recipe, every stage on a few fields (``terrain experiment --quick``, ``planlearn demo``)."""
# --quick with a mix: hills and valleys make longer searches than random fields (a field with no path spends the
# whole budget): fewer fields (11, one interleaving cycle of an 11-weight mix) and smaller budgets keep it quick.
QUICK_MIX = replace(QUICK, train_fields=11, dagger_fields=4, test_fields=2, instructor=InstructorConfig(budget=150),
                    dagger=DaggerConfig(query=InstructorConfig(budget=60), states_per_run=3), failure_fields=4,
                    failure_dagger=DaggerConfig(query=InstructorConfig(budget=60), success_states=0,
                                                after_onset=4))  # fmt: skip


def _fit(data: Examples, learner: str, params: Mapping[str, JsonValue]) -> TreeModel:
    return fit_tree(data.X, data.y, data.feature_names, learner, params)


def _tree_row(name: str, model: TreeModel, data: Examples, folds: int, learner: str, params: Mapping[str, JsonValue],
              summary: ControllerSummary) -> TreeRow:  # fmt: skip
    cv = cross_validate(data, lambda: LEARNERS[learner](**params), folds=folds) if folds > 1 else None
    acc = float((model.predict(data.X) == data.y).mean())
    return TreeRow(name, len(data), model.n_leaves, model.n_rules(), model.depth, round(acc, 6),
                   None if cv is None else round(float(cv.accuracy), 6), summary)  # fmt: skip


@dataclass(frozen=True, eq=False)
class _Trained:
    """What the training stages produced: the examples, the trees and how each was trained."""

    base: Examples  # the instructor's paths
    data: Examples  # and every DAgger round's rows
    tree: TreeModel  # the DAgger tree (the one evaluated beside the other controllers)
    history: list[DaggerRound]
    models: dict[str, tuple[TreeModel, Examples, str, JsonObject]]  # name → (model, its data, learner, params)
    why_not_j48: str | None


FAILURES_CSV = "dagger-failures.csv"


def labelled_files(workdir: Path, failures: bool = True) -> list[Path]:
    """The examples CSVs with rows a recipe wrote in ``workdir``, in the order its DAgger tree is trained on them:
    the instructor's paths, the DAgger rounds', the failure rounds' (a round may label nothing: a header only)."""
    names = ("examples.csv", "dagger.csv", *([FAILURES_CSV] if failures else []))
    return [workdir / n for n in names if (workdir / n).exists() and _has_rows(workdir / n)]


def _has_rows(path: Path) -> bool:
    with path.open(encoding="utf-8") as f:
        return sum(1 for _ in itertools.islice(f, 2)) == 2


def _round_sources(recipe: Recipe, rounds: int, fields: int, seed: int) -> list[list[FieldSource]]:
    """Each round's fresh fields, drawn as the training fields are: round r from seed ``seed + r·fields``."""
    return [sources_from_seeds(fields, seed + r * fields, recipe.training, recipe.fields) for r in range(rounds)]


def _failure_rounds(
    workdir: Path, recipe: Recipe, labelled: list[Path], workers: int, progress: bool
) -> tuple[TreeModel, list[DaggerRound]]:
    """The failure rounds on top of the DAgger rounds' rows; their rounds numbered after those."""
    rounds = _round_sources(recipe, recipe.failure_rounds, recipe.failure_fields, recipe.failure_seed)
    tree, history = dagger(labelled, workdir / FAILURES_CSV, rounds, "sklearn", recipe.sklearn,
                           recipe.failure_config, workers=workers, progress=progress)  # fmt: skip
    return tree, [replace(h, round=h.round + recipe.dagger_rounds) for h in history]


def _train(workdir: Path, recipe: Recipe, workers: int, progress: bool) -> _Trained:
    """instruct → behavioural cloning → DAgger (→ J48 where Weka runs), each model saved in ``workdir``."""
    examples, dagger_csv = workdir / "examples.csv", workdir / "dagger.csv"
    train = sources_from_seeds(recipe.train_fields, recipe.train_seed, recipe.training, recipe.fields)
    instruct(train, examples, recipe.instructor, workers=workers, progress=progress)
    base = read_examples(examples)
    bc = _fit(base, "sklearn", recipe.sklearn)
    save_model(bc, workdir / "model-bc.json")
    rounds = _round_sources(recipe, recipe.dagger_rounds, recipe.dagger_fields, recipe.dagger_seed)
    tree, history = dagger(examples, dagger_csv, rounds, "sklearn", recipe.sklearn, recipe.dagger_config,
                           workers=workers, progress=progress)  # fmt: skip
    if recipe.failure_rounds:
        tree, later = _failure_rounds(workdir, recipe, labelled_files(workdir, failures=False), workers, progress)
        history += later
    save_model(tree, workdir / "model-dagger.json")
    data = read_example_sets(labelled_files(workdir))
    models: dict[str, tuple[TreeModel, Examples, str, JsonObject]] = {
        "sklearn, instructor's paths only": (bc, base, "sklearn", recipe.sklearn),
        "sklearn, + DAgger": (tree, data, "sklearn", recipe.sklearn),
    }
    why_not_j48 = weka_available() or j48_refuses(data.y)
    if why_not_j48 is None:
        j48 = _fit(data, "j48", recipe.j48)
        save_model(j48, workdir / "model-j48.json")
        models["J48, same data"] = (j48, data, "j48", recipe.j48)
    return _Trained(base, data, tree, history, models, why_not_j48)


def _evaluate(workdir: Path, recipe: Recipe, trained: _Trained, n_test: int, workers: int, progress: bool
              ) -> tuple[dict[str, ControllerSummary], dict[str, ControllerSummary], Evaluation]:  # fmt: skip
    """Every controller on the test fields (the JSONs saved), then each other tree: (tree rows, the others, the
    main evaluation)."""
    tests = recipe.test_sources(n_test)
    settings = ControllerSettings(model=trained.tree, instructor=recipe.instructor)
    main = evaluate(tests, [make_controller(n, settings) for n in DEFAULT_CONTROLLERS], workers=workers,
                    progress=progress)  # fmt: skip
    main.save(workdir / f"evaluation-{n_test}.json")
    if recipe.mix is not None:  # one record per pattern as well, for `planlearn plot evaluation` per pattern
        for pattern, sources in recipe.test_groups(n_test).items():
            main.subset([s.field_id for s in sources]).save(workdir / f"evaluation-{pattern.replace(' ', '-')}"
                                                                      f"-{n_test}.json")  # fmt: skip
    summary = main.summary()
    tree_rows = {"tree": summary.pop("tree")}
    for name, (model, *_rest) in trained.models.items():
        if model is trained.tree:
            continue
        other = evaluate(tests, [TreeController(model)], workers=workers, progress=progress).summary()["tree"]
        tree_rows[f"tree ({name})"] = other
    tree_rows["tree (sklearn, + DAgger)"] = tree_rows.pop("tree")
    return tree_rows, summary, main


def _round_text(recipe: Recipe, h: DaggerRound) -> str:
    drove = f"{recipe.dagger_fields} fields" if h.round <= recipe.dagger_rounds else (
        f"{recipe.failure_fields} fields, labelled where it failed")  # fmt: skip
    return f"round {h.round}: a tree of {h.model_leaves} leaves drove {drove}, +{h.added} rows"


_SHAPE = FieldConfig()  # the by-hand commands give a field option where the recipe's fields differ from these
_SHAPE_FIELDS = tuple(f.name for f in dataclasses.fields(FieldConfig))


def _by_hand(recipe: Recipe, n_test: int) -> list[str]:
    """The CLI commands that run the same stages one by one."""
    shape = "".join(f" --{name.replace('_', '-')} {getattr(recipe.fields, name)}" for name in _SHAPE_FIELDS
                    if getattr(recipe.fields, name) != getattr(_SHAPE, name))  # fmt: skip
    pat = (f" --pattern-mix {recipe.mix}" if recipe.mix is not None else (
        "" if recipe.pattern == "random" else f" --pattern {recipe.pattern}")) + shape  # fmt: skip
    evaluations = [f" --pattern {p}{shape}" for p in recipe.test_patterns] if recipe.mix is not None else [pat]
    if recipe.mix is not None and recipe.fields.pallets > 1:
        evaluations.append(pat)
    default = InstructorConfig().budget
    budget = f" --budget {recipe.instructor.budget}" if recipe.instructor.budget != default else ""
    return [
        f"planlearn terrain instruct --count {recipe.train_fields} --seed {recipe.train_seed}{pat}{budget} --out "
        "examples.csv",
        f"planlearn terrain dagger --data examples.csv --dagger-out dagger.csv --out model.json --rounds "
        f"{recipe.dagger_rounds} --count {recipe.dagger_fields} --seed {recipe.dagger_seed}{pat} --budget "
        f"{recipe.dagger.query.budget} --min-samples-leaf {recipe.sklearn['min_samples_leaf']}",
        *_failures_by_hand(recipe, pat),
        *(f"planlearn terrain evaluate --model model.json --count {n_test} --seed {recipe.test_seed}{e} "
          "--json results.json" for e in evaluations),
    ]  # fmt: skip


def _failures_by_hand(recipe: Recipe, pat: str) -> list[str]:
    if not recipe.failure_rounds:
        return []
    failing = recipe.failure_dagger
    return [
        f"planlearn terrain dagger --data examples.csv dagger.csv --dagger-out {FAILURES_CSV} --out model.json "
        f"--rounds {recipe.failure_rounds} --count {recipe.failure_fields} --seed {recipe.failure_seed}{pat} "
        f"--budget {failing.query.budget} --success-states {failing.success_states} --after-onset "
        f"{failing.after_onset} --min-samples-leaf {recipe.sklearn['min_samples_leaf']}"
    ]


_NOT_RECORDED = ("test_fields", "test_seed", "cv_folds", "j48")  # re-run on every run: free to change on a resume


def recipe_settings(recipe: Recipe) -> JsonObject:
    """What a work directory records of the recipe: every setting that changes the training data."""
    return plain({k: v for k, v in asdict(recipe).items() if k not in _NOT_RECORDED})


def check_recipe(workdir: Path, recipe: Recipe) -> None:
    """Record the training recipe in ``workdir/recipe.json``, or refuse to resume a directory made with another.

    Only what changes the training data counts (the test fields are evaluated afresh on every run). A directory
    without a record (the benchmark's, before records) is taken as made with this recipe."""
    settings, defaults = recipe_settings(recipe), recipe_settings(Recipe())
    record = workdir / "recipe.json"
    if record.exists():
        recorded = read_json(record)
        diffs = (
            differences(recorded, settings, defaults) if isinstance(recorded, dict) else ["the record is not an object"]
        )
        if diffs:
            raise InputError(record, f"the work directory was made with another recipe ({listed(diffs)}); "
                                     "give another work directory or delete this one")  # fmt: skip
        return
    atomic_write_json(record, settings)


BENCH_COMMAND = ".venv/bin/python -m planlearn.bench --only terrain-learning"


def run_recipe(workdir: Path, recipe: Recipe = Recipe(), workers: int = 2, progress: bool = False,
               test_fields: int | None = None, command: str = BENCH_COMMAND) -> RecipeReport:  # fmt: skip
    """Run (or resume) every stage in ``workdir``: instruct, train, DAgger, evaluate on held-out fields.

    Args:
        workdir: the work directory (made if missing); a rerun resumes it, and one made with another recipe is
            refused (an ``InputError``).
        recipe: the settings.
        workers: parallel processes.
        progress: show progress bars.
        test_fields: held-out fields per pattern; None: the recipe's.
        command: the command the report says reproduces the run.

    Returns:
        The report of what was measured (also written to ``workdir/report.json``, and as Markdown to
        ``workdir/report.md``)."""
    workdir.mkdir(parents=True, exist_ok=True)
    with exclusive(workdir):  # one run per work directory: a second is refused, not interleaved with the first
        return _run_recipe(workdir, recipe, workers, progress, test_fields or recipe.test_fields, command)


def _run_recipe(workdir: Path, recipe: Recipe, workers: int, progress: bool, n_test: int, command: str
                ) -> RecipeReport:  # fmt: skip
    t0 = time.perf_counter()
    check_recipe(workdir, recipe)
    trained = _train(workdir, recipe, workers, progress)
    tree_rows, summary, main = _evaluate(workdir, recipe, trained, n_test, workers, progress)
    trees = tuple(_tree_row(n, m, d, recipe.cv_folds, lr, p, tree_rows[f"tree ({n})"])
                  for n, (m, d, lr, p) in trained.models.items())  # fmt: skip
    title = (f"on {n_test} held-out {recipe.pattern} fields" if recipe.mix is None else
             f"trained on the mix {recipe.mix}, on {n_test} held-out fields of each of its patterns")  # fmt: skip
    report = RecipeReport(
        title=title, command=command, workdir=str(workdir), by_hand=tuple(_by_hand(recipe, n_test)),
        train_fields=recipe.train_fields, paths_found=_found(workdir / "examples.csv"),
        base_examples=len(trained.base), rounds=tuple(_round_text(recipe, h) for h in trained.history),
        trees=trees, controllers=summary,
        patterns=() if recipe.mix is None else per_pattern(main, recipe.test_groups(n_test)),
        controller_order=main.controllers, instructor_budget=recipe.instructor.budget,
        why_not_j48=trained.why_not_j48, wall_time_s=round(time.perf_counter() - t0, 1), workers=workers,
    )  # fmt: skip
    report.save(workdir / "report.json")
    atomic_write_text(workdir / "report.md", report.table())
    return report


def _found(examples: Path) -> int:
    log = log_path(examples)
    return sum(1 for line in log.read_text().splitlines() if '"status": "found"' in line) if log.exists() else 0
