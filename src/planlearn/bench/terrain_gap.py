"""The reality gap: each controller's success on held-out fields in the nominal world and in worlds
whose physics the planners' model does not know (``planlearn.terrain.world.physics.WorldPhysics``).

``python -m planlearn.bench --only terrain-reality-gap``. The controllers are a parameter (any names of the
controller registry), so a new controller joins the table by name. The tree is ``model`` if given, else a small
one this section trains in its work directory (the instructor's paths on ``TREE_FIELDS`` random fields, seeds
``TREE_SEED`` onwards; resumable, reused once written). The test fields are random fields from seed
``HELD_OUT_SEED``, which neither training nor any other benchmark uses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from planlearn.terrain.cloning.instruct import instruct
from planlearn.terrain.control.controllers import ControllerSettings, EnvisageController, make_controllers
from planlearn.terrain.control.envisage import EnvisageConfig
from planlearn.terrain.control.evaluate import evaluate
from planlearn.terrain.control.evaluation import ControllerSummary
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.examples import read_examples
from planlearn.terrain.learning.learners import fit_tree
from planlearn.terrain.learning.trees import TreeModel, load_model, save_model
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.sources import sources_from_seeds

PY = ".venv/bin/python -m planlearn.bench"
# envisage: the tree its prior, and its online identification on (a row without it follows)
COMPARED: tuple[str, ...] = ("envisage", "tree", "always-forward", "instructor")
GAP = WorldPhysics(friction_scale=0.8, mass_scale=1.15, actuation_noise=0.05)  # the figures
# 30 fields from 5600, never used in development (5000–5009, the first table's, were used to develop envisage's
# online identification of friction and mass, and 5200–5219 to check it)
HELD_OUT_SEED = 5600
N_FIELDS = 30
TREE_FIELDS, TREE_SEED = 40, 10000
TREE_PARAMS: Mapping[str, Any] = {"min_samples_leaf": 5, "ccp_alpha": 0.0}  # the recipe's scikit-learn settings


def worlds(gap: WorldPhysics = GAP) -> dict[str, WorldPhysics]:
    """The columns: nominal, each part of the gap alone (which one costs what), and the whole gap."""
    parts = {
        f"friction × {gap.friction_scale:g}": WorldPhysics(friction_scale=gap.friction_scale),
        f"mass × {gap.mass_scale:g}": WorldPhysics(mass_scale=gap.mass_scale),
        f"noise {gap.actuation_noise:.0%}": WorldPhysics(actuation_noise=gap.actuation_noise, seed=gap.seed),
    }
    singles = {name: w for name, w in parts.items() if not w.nominal}
    return {"nominal": NOMINAL_WORLD, **(singles if len(singles) > 1 else {}), "whole gap": gap}


def small_tree(work: Path, fields: int = TREE_FIELDS, seed: int = TREE_SEED, workers: int = 2) -> Path:
    """A small tree trained on the instructor's paths (no DAgger), written once into ``work``."""
    path = work / "tree.json"
    if not path.exists():
        examples = work / "examples.csv"
        instruct(sources_from_seeds(fields, seed), examples, InstructorConfig(), workers=workers, progress=False)
        data = read_examples(examples)
        save_model(fit_tree(data.X, data.y, data.feature_names, "sklearn", TREE_PARAMS), path)
    return path


def _cell(summary: ControllerSummary) -> str:
    fails = ", ".join(f"{k} {v}" for k, v in summary.failures.items())
    return summary.rate() + (f" ({fails})" if fails else "")


def bench_reality_gap(
    work: Path,
    workers: int = 2,
    controllers: Sequence[str] = COMPARED,  # names of the controller registry
    n_fields: int = N_FIELDS,
    seed: int = HELD_OUT_SEED,
    gap: WorldPhysics = GAP,
    model: Path | None = None,
) -> str:
    """Success of each controller on ``n_fields`` held-out random fields, nominal beside the gap's worlds."""
    tree: TreeModel | None = None
    if "tree" in controllers:
        model = model or small_tree(work, workers=workers)
        tree = load_model(model)
    sources = sources_from_seeds(n_fields, seed)
    columns = worlds(gap)
    driven = make_controllers(controllers, ControllerSettings(tree))
    results = {name: evaluate(sources, driven, workers=workers, world=w).summary() for name, w in columns.items()}
    rows = [f"| {c} | " + " | ".join(_cell(r[c]) for r in results.values()) + " |" for c in controllers]
    if "envisage" in controllers:  # what its online identification of friction and mass is worth
        blind = [EnvisageController(replace(EnvisageConfig(), identify=None), tree)]
        cells = [evaluate(sources, blind, workers=workers, world=w).summary()["envisage"]
                 for w in columns.values()]  # fmt: skip
        rows.insert(controllers.index("envisage") + 1, "| envisage, no identification | " +
                    " | ".join(_cell(c) for c in cells) + " |")  # fmt: skip
    where = f"The tree: `{model}` ({tree.n_leaves} leaves, depth {tree.depth}). " if tree is not None else ""
    return (
        f"## Terrain: the reality gap on {n_fields} held-out random fields (seeds {seed}–{seed + n_fields - 1})\n\n"
        f"Command: `{PY} --only terrain-reality-gap` (one column: `.venv/bin/planlearn terrain evaluate --count "
        f"{n_fields} --seed {seed} --world-friction-scale {gap.friction_scale:g} --world-mass-scale "
        f"{gap.mass_scale:g} --actuation-noise {gap.actuation_noise:g} …`)\n\n"
        f"The world drives with {gap.describe()}; every planner keeps the nominal model, so the instructor drives "
        f"its nominal path open loop (`path-ended`: the path was used up before the run ended). {where}"
        "Failures by reason in brackets.\n\n"
        f"| controller | {' | '.join(columns)} |\n|---|{'---|' * len(columns)}\n" + "\n".join(rows) + "\n"
    )
