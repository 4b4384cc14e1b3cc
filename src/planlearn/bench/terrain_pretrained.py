"""``--only terrain-pretrained``: the tree that ships with planlearn, made by the pattern-mix recipe.

Runs the recipe in ``runs/terrain-mix`` (resuming it; a directory where it ran to its end is read as it is): 400
training fields of the mix, three DAgger rounds of 60, evaluation on 50 held-out fields of each of its patterns. Then
it writes the DAgger tree, with its provenance (the command, the commit, the library versions, the training rows, the
held-out figures), to the package's ``pretrained/mix-dagger.json``: the default model of every command and of
:func:`planlearn.load_tree`.
"""

from __future__ import annotations

import datetime
import hashlib
import platform
import subprocess
from dataclasses import replace
from importlib.metadata import version
from pathlib import Path

import mujoco

from planlearn.formats import JsonObject
from planlearn.terrain.cloning.experiment import Recipe, check_recipe, recipe_settings, run_recipe
from planlearn.terrain.control.evaluation import Evaluation
from planlearn.terrain.learning.pretrained import PRETRAINED
from planlearn.terrain.learning.trees import load_model, save_model
from planlearn.terrain.world.sources import PatternMix

PY = ".venv/bin/python -m planlearn.bench"
MIX = PatternMix.parse("random=4,rubble=3,diagonal-hill=1,perpendicular-hill=1,pinnacle=1,valley=1")


def _commit(root: Path) -> str:
    """The checkout's commit (``+`` when it has uncommitted changes), or ``unknown`` outside a git checkout."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True,
                              check=True).stdout.strip()  # fmt: skip
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+" if dirty else "")


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _rows(csv: Path) -> int:
    with csv.open(encoding="utf-8") as f:
        return max(0, sum(1 for line in f if line.strip()) - 1)


def provenance(work: Path, mix: PatternMix, main: Evaluation, n_test: int) -> JsonObject:
    """What the shipped tree records of how it was made and what it reaches on the recipe's held-out fields."""
    held_out = {
        group: {name: s.rate() for name, s in part.summary().items() if name in ("tree", "instructor")}
        for group, part in main.by_group().items()
    }
    return {
        "command": f"planlearn terrain experiment --work {work} --pattern-mix {mix}",
        "recipe": recipe_settings(Recipe(mix=mix)),
        "shipped_from_commit": _commit(Path(__file__).resolve().parents[3]),
        "made": datetime.date.today().isoformat(),
        "versions": {
            "python": platform.python_version(),
            "mujoco": mujoco.__version__,
            "numpy": version("numpy"),
            "scikit-learn": version("scikit-learn"),
        },
        "training_rows": {"instructor": _rows(work / "examples.csv"), "dagger": _rows(work / "dagger.csv")},
        "training_data_sha256": {name: _sha256(work / name) for name in ("examples.csv", "dagger.csv")},
        "held_out": {"seeds": f"{0}–{n_test - 1} of each pattern", "fields": held_out},
    }


def bench_pretrained(work: Path, workers: int = 2, mix: PatternMix | None = None, out: Path = PRETRAINED) -> str:
    """Run or resume the mix recipe in ``work`` and ship its DAgger tree (with provenance) to ``out``."""
    mix = mix or MIX
    recipe = Recipe(mix=mix)
    n_test = recipe.test_fields
    done = (work / "report.md").exists() and (work / f"evaluation-{n_test}.json").exists()
    if done:  # the recipe ran to its end here: its tree and figures stand (check_recipe refuses another recipe's)
        check_recipe(work, recipe)
        report = (work / "report.md").read_text(encoding="utf-8")
    else:
        report = run_recipe(work, recipe, workers=workers, command=f"{PY} --only terrain-pretrained").table()
    main = Evaluation.load(work / f"evaluation-{n_test}.json")
    tree = load_model(work / "model-dagger.json")
    shipped = replace(tree, provenance=provenance(work, mix, main, n_test))
    save_model(shipped, out)
    return (
        report.replace("## Terrain: the learned tree", "## Terrain: the shipped tree — the learned tree", 1)
        + f"\nThe DAgger tree ({tree.n_leaves} leaves, depth {tree.depth}) ships as `{out.name}` with this "
        "provenance in the file; `planlearn.load_tree()` and every command's default `--model` load it.\n"
    )
