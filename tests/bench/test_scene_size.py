"""The scene-size benchmark measures real builds: boxes, times and a scaling exponent (on tiny fields here)."""

from __future__ import annotations

import re

from planlearn.bench import registry
from planlearn.bench.scene_size import build, report


def test_a_build_is_measured() -> None:
    small = build(30)
    assert small.posts == 900 and 0 < small.boxes <= 900
    assert min(small.merge_s, small.xml_s, small.compile_s, small.step_ms) > 0


def test_the_section_reports_each_size_and_the_exponent() -> None:
    text = report((20, 40))
    assert "| 20² |" in text and "| 40² |" in text
    assert re.search(r"posts\^\d+\.\d\d from 400 to 1,600 posts", text)
    assert "terrain-scene-size" in registry.SECTIONS
