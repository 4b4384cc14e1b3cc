"""The reality-gap section: registered, one column per world, one row per controller it is given."""

from __future__ import annotations

from pathlib import Path

from planlearn.bench import registry, terrain_gap
from planlearn.terrain.world.physics import WorldPhysics


def test_the_section_is_registered() -> None:
    assert "terrain-reality-gap" in registry.SECTIONS


def test_the_columns_are_nominal_each_part_of_the_gap_and_the_whole_gap() -> None:
    assert list(terrain_gap.worlds()) == ["nominal", "friction × 0.8", "mass × 1.15", "noise 5%", "whole gap"]
    assert terrain_gap.worlds()["whole gap"] == terrain_gap.GAP
    assert list(terrain_gap.worlds(WorldPhysics(friction_scale=0.5))) == ["nominal", "whole gap"], "one part: once"


def test_the_section_runs_the_controllers_it_is_given(tmp_path: Path) -> None:
    gap = WorldPhysics(friction_scale=0.5)
    text = terrain_gap.bench_reality_gap(tmp_path, workers=1, controllers=("always-forward",), n_fields=1, gap=gap)
    seed = terrain_gap.HELD_OUT_SEED
    assert text.startswith(f"## Terrain: the reality gap on 1 held-out random fields (seeds {seed}–{seed})")
    assert "`.venv/bin/python -m planlearn.bench --only terrain-reality-gap`" in text
    assert "| controller | nominal | whole gap |" in text
    (row,) = [line for line in text.splitlines() if line.startswith("| always-forward |")]
    assert row.count("/1 = ") == 2
    assert not (tmp_path / "tree.json").exists(), "no tree asked for: none trained"
