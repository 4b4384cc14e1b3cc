"""``--only terrain-mix-tree``: the mix-trained tree with larger leaves, beside the recipe's.

The pattern-mix recipe (``runs/terrain-mix``) trains its DAgger tree with at least 5 examples per leaf, as the
random-field recipe does: the tree that ships with planlearn. Here the same data (the recipe's ``examples.csv`` and
``dagger.csv``, nothing re-instructed) trains a tree with at least ``LEAF`` examples per leaf, and both trees drive
the held-out fields of ``terrain-envisage`` (seeds 30000–) beside the full-knowledge instructor. The envisaging
rover's prior stays the shipped tree.

``--only terrain-mix-tree-precision``: 50 fields give a rate to about ±8 points (95 %), too loose to tell 0.9 × the
instructor from 0.8 ×, so both trees and the instructor also drive ``PRECISE_FIELDS`` more held-out random fields
(seeds ``PRECISE_SEED``–, used for nothing else), each rate with its 95 % Wilson interval.
"""

from __future__ import annotations

from pathlib import Path

from scipy.stats import binomtest

from planlearn.bench.terrain_envisage import (
    HELD_OUT_SEED,
    MIX,
    PY,
    mix_tree,
    model_option,
    rate,
    recipe_data,
    tree_label,
)
from planlearn.terrain.cloning.experiment import labelled_files
from planlearn.terrain.control.controllers import InstructorController, TreeController
from planlearn.terrain.control.evaluate import evaluate
from planlearn.terrain.learning.examples import read_example_sets
from planlearn.terrain.learning.learners import fit_tree
from planlearn.terrain.learning.trees import TreeModel, load_model, save_model
from planlearn.terrain.world.sources import sources_from_seeds

LEAF = 20
RECIPE_LEAF = 5
PATTERNS = ("random", "diagonal-hill", "diagonal-hill-varied", "rubble")
PRECISE_FIELDS = 500
PRECISE_SEED = 36000


def leafier_tree(work: Path, leaf: int = LEAF) -> tuple[TreeModel, Path]:
    """The recipe's DAgger data in ``work`` trained with at least ``leaf`` examples per leaf (kept in ``work``)."""
    out = work / f"model-dagger-leaf{leaf}.json"
    if not out.exists():
        data = read_example_sets(labelled_files(work))
        params = {"min_samples_leaf": leaf, "ccp_alpha": 0.0}  # the recipe's, but the leaf size
        save_model(fit_tree(data.X, data.y, data.feature_names, "sklearn", params), out)
    return load_model(out), out


def bench_mix_tree(work: Path, workers: int = 2, n_fields: int = 50) -> str:
    recipe, recipe_path = mix_tree()
    leafy, leafy_path = leafier_tree(recipe_data(work, workers))
    rows = []
    for pattern in PATTERNS:
        sources = sources_from_seeds(n_fields, HELD_OUT_SEED, pattern)
        both = evaluate(sources, [TreeController(leafy), InstructorController()], workers=workers).summary()
        old = evaluate(sources, [TreeController(recipe)], workers=workers).summary()["tree"]
        inst = both["instructor"].success_rate
        ratios = " | ".join(f"{s.success_rate / inst:.2f}" if inst else "—" for s in (old, both["tree"]))
        cells = " | ".join(rate(s.successes, n_fields) for s in (old, both["tree"], both["instructor"]))
        rows.append(f"| {pattern} | {cells} | {ratios} |")
    last = HELD_OUT_SEED + n_fields - 1
    data = " ".join(str(p) for p in labelled_files(work))
    return (
        f"## Terrain: the mix-trained tree with larger leaves (held-out seeds {HELD_OUT_SEED}–{last})\n\n"
        f"Command: `{PY} --only terrain-mix-tree`; the tree by hand: `.venv/bin/planlearn terrain train --data"
        f" {data} --min-samples-leaf {LEAF} --out {leafy_path}` (the recipe's data: the mix {MIX}, 400 fields"
        " and its DAgger and failure rounds); each pattern's fields: `.venv/bin/planlearn terrain evaluate --model"
        f" {leafy_path} --controllers tree instructor --pattern P --count {n_fields} --seed {HELD_OUT_SEED}`.\n\n"
        f"| fields | tree, leaves ≥ {RECIPE_LEAF} (the recipe's, {recipe.n_leaves} leaves) | tree, leaves ≥ {LEAF}"
        f" ({leafy.n_leaves} leaves) | instructor (knows the field) | ÷ instructor, ≥ {RECIPE_LEAF} | ÷ instructor,"
        f" ≥ {LEAF} |\n|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n\n"
        f"The recipe's tree is {tree_label(recipe_path)}. Target: the mix-trained tree ≥ 0.9 × the instructor on"
        " random and diagonal-hill held-out fields.\n"
    )


def rate_interval(successes: int, n: int) -> str:
    """`k/n = p% (lo–hi %)`: the rate with its 95 % Wilson interval."""
    ci = binomtest(successes, n).proportion_ci(confidence_level=0.95, method="wilson")
    return f"{rate(successes, n)} ({ci.low:.0%}–{ci.high:.0%})"


def bench_tree_precision(work: Path, workers: int = 2, n_fields: int = PRECISE_FIELDS, seed: int = PRECISE_SEED) -> str:
    recipe, recipe_path = mix_tree()
    leafy, leafy_path = leafier_tree(recipe_data(work, workers))
    sources = sources_from_seeds(n_fields, seed, "random")
    both = evaluate(sources, [TreeController(recipe), InstructorController()], workers=workers).summary()
    leafy_tree = evaluate(sources, [TreeController(leafy)], workers=workers).summary()["tree"]
    inst = both["instructor"]
    rows = []
    for name, s in ((f"tree, leaves ≥ {RECIPE_LEAF} (the recipe's)", both["tree"]),
                    (f"tree, leaves ≥ {LEAF}", leafy_tree), ("instructor (knows the field)", inst)):  # fmt: skip
        ratio = f"{s.success_rate / inst.success_rate:.2f}" if inst.success_rate else "—"
        failures = ", ".join(f"{k} {v}" for k, v in sorted(s.failures.items())) or "none"
        rows.append(f"| {name} | {rate_interval(s.successes, n_fields)} | {ratio} | {failures} |")
    last = seed + n_fields - 1
    return (
        f"## Terrain: the mix-trained tree on {n_fields} more held-out random fields (seeds {seed}–{last})\n\n"
        f"Command: `{PY} --only terrain-mix-tree-precision`; by hand: `.venv/bin/planlearn terrain evaluate"
        f"{model_option(recipe_path)} --controllers tree instructor --pattern random --count {n_fields}"
        f" --seed {seed}` (and `--model {leafy_path} --controllers tree`).\n\n"
        "| controller | crossed (95 % interval) | ÷ instructor | failures |\n|---|---|---|---|\n"
        + "\n".join(rows)
        + "\n\nTarget: the mix-trained tree ≥ 0.9 × the instructor on random"
        " held-out fields; the 50 fields of the table above are the issue's benchmark, these the precise rate.\n"
    )
