"""The varied-hills section: its distinct-field counts, and its comparison rows made as terrain-envisage makes them."""

from __future__ import annotations

import pytest

from planlearn.bench import registry, terrain_hills
from planlearn.terrain.learning.trees import TreeModel


def test_the_held_out_nist_hills_are_five_fields_the_varied_ones_all_new() -> None:
    assert terrain_hills.distinct_fields("diagonal-hill", 50) == 2
    assert terrain_hills.distinct_fields("perpendicular-hill", 50) == 3
    assert terrain_hills.distinct_fields("diagonal-hill-varied", 50) == 50
    assert terrain_hills.distinct_fields("perpendicular-hill-varied", 50) == 50
    assert terrain_hills.distinct_fields("random", 10) == 10


def test_the_section_counts_and_compares(monkeypatch: pytest.MonkeyPatch, small_tree: TreeModel, tmp_path) -> None:
    assert "terrain-varied-hills" in registry.SECTIONS
    groups_asked = []

    def rows(groups, tree, workers):  # the runs themselves are terrain-envisage's (tested there)
        groups_asked.append({name: len(sources) for name, sources in groups.items()})
        return ["| diagonal-hill-varied | 1/3 = 33% | … |"], ["| diagonal-hill-varied | … |"], []

    monkeypatch.setattr(terrain_hills, "compared_rows", rows)
    monkeypatch.setattr(terrain_hills, "mix_tree", lambda model: (small_tree, tmp_path / "m.json"))
    text = terrain_hills.bench_varied_hills(tmp_path, workers=1, n_fields=3)
    assert groups_asked == [{"diagonal-hill-varied": 3, "perpendicular-hill-varied": 3}]
    assert text.startswith("## Terrain: varied diagonal and perpendicular hills (seeds 30000–30002)")
    counted = terrain_hills.distinct_fields("diagonal-hill", 3)
    assert f"| diagonal-hill | {counted} |" in text and "| diagonal-hill-varied | 3 |" in text
    assert "| perpendicular-hill-varied | 3 |" in text
    assert "--only terrain-varied-hills" in text and "| diagonal-hill-varied | 1/3 = 33% |" in text
