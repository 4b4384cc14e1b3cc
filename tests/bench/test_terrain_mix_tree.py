"""The mix-tree section: the larger-leaved tree trained from the recipe's two files, and its table (no physics:
the evaluations are replaced by summaries; the controllers themselves are tested in terrain/control)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import pytest

from planlearn.bench import registry, terrain_mix_tree
from planlearn.terrain.control.evaluation import Evaluation, FieldResult, Run
from planlearn.terrain.learning.trees import TreeModel

HEAD = "field,step,a,b,action\n"


def _faked(monkeypatch: pytest.MonkeyPatch, small_tree: TreeModel, other_rate: float) -> list[tuple[object, ...]]:
    """Replace the section's evaluations (the recipe's tree: ``small_tree``, 0.9; the larger-leaved: ``other_rate``)
    and its recipe tree; the evaluations asked for, as (pattern, first seed, recipe's tree?, controllers, fields)."""
    asked: list[tuple[object, ...]] = []

    def fake_evaluate(sources, controllers, workers):
        model = controllers[0].model
        names = tuple(c.name for c in controllers)
        asked.append((sources[0].pattern, sources[0].seed, model is small_tree, names, len(sources)))
        rates = {"tree": 0.9 if model is small_tree else other_rate, "instructor": 1.0}
        results = []
        for i, s in enumerate(sources):
            runs = {c: Run(i < round(rates[c] * len(sources)), "stuck", "", 1, 0.0) for c in names}
            results.append(FieldResult(s, "", {c: replace(r, reason="success") if r.success else r
                                                for c, r in runs.items()}))  # fmt: skip
        return Evaluation(names, tuple(results))

    monkeypatch.setattr(terrain_mix_tree, "evaluate", fake_evaluate)
    # the larger-leaved tree here learns toy features the rover does not sense: stand-ins hold the models
    monkeypatch.setattr(terrain_mix_tree, "TreeController", lambda model: SimpleNamespace(name="tree", model=model))
    monkeypatch.setattr(
        terrain_mix_tree, "InstructorController", lambda: SimpleNamespace(name="instructor", model=None)
    )
    monkeypatch.setattr(terrain_mix_tree, "mix_tree", lambda model=None: (small_tree, Path("mix-dagger.json")))
    monkeypatch.setattr(terrain_mix_tree, "recipe_data", lambda work, workers: work)  # the recipe's rows are there
    return asked


def _work(tmp_path: Path) -> Path:
    (tmp_path / "examples.csv").write_text(HEAD + "".join(f"f{i % 3},{i},{i},0,forward\n" for i in range(12)))
    (tmp_path / "dagger.csv").write_text(HEAD + "".join(f"d{i % 2},{i},{-i - 1},1,back\n" for i in range(12)))
    return tmp_path


def test_the_larger_leaved_tree_learns_from_both_files_and_is_kept(tmp_path: Path) -> None:
    work = _work(tmp_path)
    tree, path = terrain_mix_tree.leafier_tree(work, leaf=4)
    assert path == work / "model-dagger-leaf4.json" and path.exists()
    assert set(tree.classes) == {"forward", "back"}, "rows of both files were learned"
    (work / "dagger.csv").write_text(HEAD + "x,0,1,1,spin-left\n")  # a kept model is not retrained
    again, _ = terrain_mix_tree.leafier_tree(work, leaf=4)
    assert set(again.classes) == {"forward", "back"}


def test_the_section_compares_both_trees_with_the_instructor(
    monkeypatch: pytest.MonkeyPatch, small_tree: TreeModel, tmp_path: Path
) -> None:
    assert "terrain-mix-tree" in registry.SECTIONS
    work = _work(tmp_path)
    asked = _faked(monkeypatch, small_tree, 0.6)
    text = terrain_mix_tree.bench_mix_tree(work, workers=1, n_fields=10)
    assert [a[0] for a in asked[::2]] == list(terrain_mix_tree.PATTERNS)
    assert asked[:2] == [("random", 30000, False, ("tree", "instructor"), 10), ("random", 30000, True, ("tree",), 10)]
    assert "| random | 9/10 = 90% | 6/10 = 60% | 10/10 = 100% | 0.90 | 0.60 |" in text
    assert "--min-samples-leaf 20" in text and "--only terrain-mix-tree" in text


def test_the_rate_interval_is_wilsons() -> None:
    assert terrain_mix_tree.rate_interval(45, 50) == "45/50 = 90% (79%–96%)"
    assert terrain_mix_tree.rate_interval(450, 500) == "450/500 = 90% (87%–92%)"


def test_the_precision_section_drives_both_trees_and_the_instructor_on_its_own_seeds(
    monkeypatch: pytest.MonkeyPatch, small_tree: TreeModel, tmp_path: Path
) -> None:
    assert "terrain-mix-tree-precision" in registry.SECTIONS
    work = _work(tmp_path)
    asked = _faked(monkeypatch, small_tree, 0.8)
    text = terrain_mix_tree.bench_tree_precision(work, workers=1, n_fields=100, seed=36000)
    assert asked == [("random", 36000, True, ("tree", "instructor"), 100), ("random", 36000, False, ("tree",), 100)]
    assert "| tree, leaves ≥ 5 (the recipe's) | 90/100 = 90% (83%–94%) | 0.90 | stuck 10 |" in text
    assert "| instructor (knows the field) | 100/100 = 100% (96%–100%) | 1.00 | none |" in text
    assert "seeds 36000–36099" in text and "--only terrain-mix-tree-precision" in text
