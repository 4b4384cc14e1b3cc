"""The scene-size benchmark measures real builds: boxes, times and a scaling exponent (on tiny fields here)."""

from __future__ import annotations

import re

from planlearn.bench import registry
from planlearn.bench.scene_size import build, report


def test_a_build_is_measured() -> None:
    small = build(30)
    assert small.posts == 900 and 0 < small.boxes <= 900
    assert min(small.merge_s, small.xml_s, small.compile_s, small.step_ms) > 0


def test_the_section_reports_each_size_and_the_exponents() -> None:
    text = report((20, 30, 40), compiled=(20, 30))
    assert "| 20² |" in text and "| 40² |" in text and "| not run | not run |" in text, "40² is merged, not compiled"
    assert re.search(r"merging and MJCF\) grows as boxes\^-?\d+\.\d\d from [\d,]+ to [\d,]+ boxes", text)
    assert re.search(r"compile of the scene as boxes\^-?\d+\.\d\d, so it is not run past 30²", text)
    assert "terrain-scene-size" in registry.SECTIONS
