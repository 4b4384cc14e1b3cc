"""The envisage benchmark drives real runs and summarises them (one tiny field here; figures from make bench)."""

from __future__ import annotations

from pathlib import Path

from planlearn.bench import registry
from planlearn.bench.terrain_envisage import EnvisageRun, decision_cells, drive_all, map_cells
from planlearn.terrain.control.envisage import EnvisageConfig
from planlearn.terrain.learning.trees import TreeModel
from planlearn.terrain.world.sources import sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig


def test_a_run_reports_its_decisions_and_its_map(small_tree: TreeModel, tmp_path: Path) -> None:
    sources = sources_from_seeds(1, 31000, "random", FieldConfig(rows_per_pallet=3))
    (run,) = drive_all(sources, EnvisageConfig(lazy_budget=8), small_tree, workers=1)
    assert isinstance(run, EnvisageRun) and run.actions == len(run.decision_ms) > 0
    assert len(run.expanded) == len(run.simulated) <= run.actions
    assert 0 < run.seen_share <= 1 and 0 <= run.within_share <= 1
    assert decision_cells([run]).count("|") == 3 and map_cells([run]).endswith("%")
    assert {"terrain-envisage", "terrain-envisage-settings"} <= set(registry.SECTIONS)
