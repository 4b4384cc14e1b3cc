"""The whole terrain experiment in one resumable run: instruct → train → DAgger → evaluate on held-out fields.

Every stage writes into one work directory and resumes from it (``instruct`` and ``dagger`` append per field;
models are retrained deterministically), so the long benchmark can be interrupted. Seeds never overlap: training
fields from 10000, DAgger fields from 20000, test fields from 0 (the calibration's default random fields).
``run_recipe`` returns Markdown with the commands that reproduce each stage.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from planlearn.io import atomic_write_json
from planlearn.terrain.cloning.collect import log_path
from planlearn.terrain.cloning.dagger import DaggerConfig, DaggerRound, dagger
from planlearn.terrain.cloning.instruct import instruct
from planlearn.terrain.control.evaluate import evaluate, format_table
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.examples import Examples, concat_examples, read_examples
from planlearn.terrain.learning.j48 import weka_available
from planlearn.terrain.learning.learners import LEARNERS, fit_tree
from planlearn.terrain.learning.trees import TreeModel, save_model
from planlearn.terrain.learning.validation import cross_validate
from planlearn.terrain.world.sources import sources_from_seeds


@dataclass(frozen=True)
class Recipe:
    pattern: str = "random"  # of every field: training, DAgger and test
    train_fields: int = 400
    train_seed: int = 10000
    dagger_rounds: int = 3
    dagger_fields: int = 60  # per round
    dagger_seed: int = 20000
    test_fields: int = 50
    test_seed: int = 0
    sklearn: dict[str, Any] = field(default_factory=lambda: {"min_samples_leaf": 5, "ccp_alpha": 0.0})
    j48: dict[str, Any] = field(default_factory=lambda: {"confidence": 0.25, "min_instances": 5})
    instructor: InstructorConfig = field(default_factory=InstructorConfig)
    dagger: DaggerConfig = field(default_factory=lambda: DaggerConfig(query=InstructorConfig(budget=100)))
    cv_folds: int = 5

    @property
    def dagger_config(self) -> DaggerConfig:
        return replace(self.dagger, rounds=self.dagger_rounds)


QUICK = Recipe(train_fields=12, dagger_rounds=1, dagger_fields=6, test_fields=4, cv_folds=3)


def _fit(data: Examples, learner: str, params: dict[str, Any]) -> TreeModel:
    return fit_tree(data.X, data.y, data.feature_names, learner, params)


def _describe(name: str, model: TreeModel, data: Examples, folds: int, learner: str, params: dict[str, Any]) -> str:
    cv = cross_validate(data, lambda: LEARNERS[learner](**params), folds=folds) if folds > 1 else None
    acc = float((model.predict(data.X) == data.y).mean())
    cv_text = f"{cv.accuracy:.1%}" if cv else "—"
    return f"| {name} | {len(data)} | {model.n_leaves} | {model.n_rules()} | {model.depth} | {acc:.1%} | {cv_text} |"


@dataclass(frozen=True, eq=False)
class _Trained:
    """What the training stages produced: the examples, the trees and how each was trained."""

    base: Examples  # the instructor's paths
    data: Examples  # and every DAgger round's rows
    tree: TreeModel  # the DAgger tree (the one evaluated beside the other controllers)
    history: list[DaggerRound]
    models: dict[str, tuple[TreeModel, Examples, str, dict[str, Any]]]  # name → (model, its data, learner, params)
    why_not_j48: str | None


def _train(workdir: Path, recipe: Recipe, workers: int, progress: bool) -> _Trained:
    """instruct → behavioural cloning → DAgger (→ J48 where Weka runs), each model saved in ``workdir``."""
    examples, dagger_csv = workdir / "examples.csv", workdir / "dagger.csv"
    instruct(sources_from_seeds(recipe.train_fields, recipe.train_seed, recipe.pattern), examples, recipe.instructor,
                    workers=workers, progress=progress)  # fmt: skip
    base = read_examples(examples)
    bc = _fit(base, "sklearn", recipe.sklearn)
    save_model(bc, workdir / "model-bc.json")
    rounds = [sources_from_seeds(recipe.dagger_fields, recipe.dagger_seed + r * recipe.dagger_fields, recipe.pattern)
              for r in range(recipe.dagger_rounds)]  # fmt: skip
    tree, history = dagger(examples, dagger_csv, rounds, "sklearn", recipe.sklearn, recipe.dagger_config,
                           workers=workers, progress=progress)  # fmt: skip
    save_model(tree, workdir / "model-dagger.json")
    data = concat_examples(base, read_examples(dagger_csv)) if dagger_csv.exists() else base
    models: dict[str, tuple[TreeModel, Examples, str, dict[str, Any]]] = {
        "sklearn, instructor's paths only": (bc, base, "sklearn", recipe.sklearn),
        "sklearn, + DAgger": (tree, data, "sklearn", recipe.sklearn),
    }
    why_not_j48 = weka_available()
    if why_not_j48 is None:
        j48 = _fit(data, "j48", recipe.j48)
        save_model(j48, workdir / "model-j48.json")
        models["J48, same data"] = (j48, data, "j48", recipe.j48)
    return _Trained(base, data, tree, history, models, why_not_j48)


def _evaluate(workdir: Path, recipe: Recipe, trained: _Trained, n_test: int, workers: int, progress: bool
              ) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, Any]]]:  # fmt: skip
    """Every controller on the test fields (the JSON saved), then each other tree: (tree rows, the others)."""
    tests = sources_from_seeds(n_test, recipe.test_seed, recipe.pattern)
    main = evaluate(tests, trained.tree, workers=workers, instructor=recipe.instructor, progress=progress)
    atomic_write_json(workdir / f"evaluation-{n_test}.json", main)
    summary = dict(main["summary"])
    tree_rows = {"tree": summary.pop("tree")}
    for name, (model, *_rest) in trained.models.items():
        if model is trained.tree:
            continue
        other = evaluate(tests, model, ("tree",), workers=workers, progress=progress)["summary"]["tree"]
        tree_rows[f"tree ({name})"] = other
    tree_rows["tree (sklearn, + DAgger)"] = tree_rows.pop("tree")
    return tree_rows, summary


def _by_hand(recipe: Recipe, n_test: int) -> list[str]:
    """The CLI commands that run the same stages one by one."""
    pat = "" if recipe.pattern == "random" else f" --pattern {recipe.pattern}"
    return [
        f"planlearn terrain instruct --count {recipe.train_fields} --seed {recipe.train_seed}{pat} --out examples.csv",
        f"planlearn terrain dagger --data examples.csv --dagger-out dagger.csv --out model.json --rounds "
        f"{recipe.dagger_rounds} --count {recipe.dagger_fields} --seed {recipe.dagger_seed}{pat} --budget "
        f"{recipe.dagger.query.budget} --min-samples-leaf {recipe.sklearn['min_samples_leaf']}",
        f"planlearn terrain evaluate --model model.json --count {n_test} --seed {recipe.test_seed}{pat} "
        "--json results.json",
    ]


def run_recipe(workdir: Path, recipe: Recipe = Recipe(), workers: int = 2, progress: bool = False,
               test_fields: int | None = None,
               command: str = ".venv/bin/python -m planlearn.bench --only terrain-learning") -> str:  # fmt: skip
    """Run (or resume) every stage; the Markdown report of what was measured."""
    t0 = time.perf_counter()
    workdir.mkdir(parents=True, exist_ok=True)
    n_test = test_fields or recipe.test_fields
    trained = _train(workdir, recipe, workers, progress)
    tree_rows, summary = _evaluate(workdir, recipe, trained, n_test, workers, progress)
    table = format_table({**tree_rows, **summary})
    inst_rate = summary["instructor"]["success_rate"]
    fwd_rate = summary["always-forward"]["success_rate"]
    best = tree_rows["tree (sklearn, + DAgger)"]["success_rate"]
    sizes = "\n".join(_describe(n, m, d, recipe.cv_folds, lr, p) for n, (m, d, lr, p) in trained.models.items())
    rounds_text = "; ".join(f"round {h.round}: a tree of {h.model_leaves} leaves drove {recipe.dagger_fields} fields, "
                            f"+{h.added} rows" for h in trained.history) or "none"  # fmt: skip
    why_not_j48 = trained.why_not_j48
    return (
        f"## Terrain: the learned tree on {n_test} held-out {recipe.pattern} fields\n\n"
        f"Command: `{command}` (work directory `{workdir}`, resumable). The same by hand: "
        + ", ".join(f"`{c}`" for c in _by_hand(recipe, n_test))
        + ".\n\n"
        f"Training: {recipe.train_fields} fields, the instructor found paths on {_found(workdir / 'examples.csv')} "
        f"({len(trained.base)} examples); DAgger {rounds_text}.\n\n"
        f"{table}\n\n"
        f"Tree (DAgger) success {best:.0%} = {best / inst_rate if inst_rate else float('nan'):.0%} of the "
        f"instructor's {inst_rate:.0%} (target ≥ 90 %), {100 * (best - fwd_rate):+.0f} points against always-forward "
        f"{fwd_rate:.0%} (target ≥ +20).\n\n"
        "| tree | examples | leaves | rules (as printed) | depth | training accuracy | field-grouped CV accuracy |\n"
        f"|---|---|---|---|---|---|---|\n{sizes}\n\n"
        + ("" if why_not_j48 is None else f"J48 not run: {why_not_j48}.\n\n")
        + f"Wall time {time.perf_counter() - t0:.0f} s on {workers} processes.\n"
    )


def _found(examples: Path) -> int:
    log = log_path(examples)
    return sum(1 for line in log.read_text().splitlines() if '"status": "found"' in line) if log.exists() else 0
