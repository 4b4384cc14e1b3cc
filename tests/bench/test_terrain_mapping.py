"""The mapping benchmark maps real runs and reports every map variant (one held-out field here)."""

from __future__ import annotations

from planlearn.bench import registry
from planlearn.bench.terrain_mapping import record_frames, report


def test_frames_are_kept_at_the_start_within_and_after_each_action() -> None:
    frames = record_frames("random", 7000, subframes=2)
    assert frames.actions >= 1 and len(frames.exact) == 1 + 2 * frames.actions
    assert sum(frames.at_action_end) == 1 + frames.actions and frames.at_action_end[0]


def test_the_section_reports_each_variant() -> None:
    text = report(patterns=("random",), seeds=(7000,))
    assert "| random | median, margin 2 cm, ≥ 2 returns (default) |" in text
    assert "| random | default, 4 frames per action |" in text
    assert "| random | default, no ceilings (rays do not cap unseen cells) |" in text
    assert "unseen, filled within ½ unit" in text
    assert "terrain-mapping" in registry.SECTIONS
