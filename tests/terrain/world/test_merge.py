"""merge_posts gives exactly the boxes of its first implementation (kept here as the reference) on every grid.

The MuJoCo scene, and so every simulation result, is built from this list: the same boxes in the same order. The
reference builds a mask of the whole grid for each box (quadratic in the posts); the library checks cells as the
rectangles grow. Timings are in the report of the change, not here: no wall-clock assertions in tests.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fuzzing import fuzz
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.scene import PostBox, merge_posts
from planlearn.terrain.world.stepfield import FieldConfig, generate


def reference_merge_posts(heights_m: np.ndarray) -> list[PostBox]:
    """The first implementation of ``planlearn.terrain.world.scene.merge_posts``, verbatim."""
    n_rows, n_cols = heights_m.shape
    covered = heights_m <= 0  # floor-level posts need no box
    boxes = []
    for r in range(n_rows):
        for c in range(n_cols):
            if covered[r, c]:
                continue
            same = (heights_m == heights_m[r, c]) & ~covered
            rows, cols = max(_grow(same, r, c), _grow(same.T, c, r)[::-1], key=lambda rc: rc[0] * rc[1])
            covered[r : r + rows, c : c + cols] = True
            boxes.append(PostBox(r, c, rows, cols, float(heights_m[r, c])))
    return boxes


def _grow(same: np.ndarray, r: int, c: int) -> tuple[int, int]:
    cols = 1
    while c + cols < same.shape[1] and same[r, c + cols]:
        cols += 1
    rows = 1
    while r + rows < same.shape[0] and same[r + rows, c : c + cols].all():
        rows += 1
    return rows, cols


def _key(boxes: list[PostBox]) -> list[tuple[int, int, int, int, str]]:
    """The boxes comparable with NaN heights (NaN != NaN would make equal lists differ); repr is exact."""
    return [(b.row, b.col, b.rows, b.cols, repr(b.height_m)) for b in boxes]


def _assert_same(heights: np.ndarray) -> None:
    assert _key(merge_posts(heights)) == _key(reference_merge_posts(heights))


def test_same_boxes_as_the_reference_on_generated_fields() -> None:
    for pattern in PATTERNS:
        for seed in range(4):
            for config in (FieldConfig(pallets=2), FieldConfig(rows_per_pallet=30, cols=17, cubic="full")):
                _assert_same(generate(pattern, seed, config).heights_m)


def test_same_boxes_as_the_reference_on_seeded_random_grids() -> None:
    """Few height levels (so that rectangles merge and compete), floor and below-floor posts, NaN, float32."""
    rng = np.random.default_rng(20240609)
    for trial in range(400):
        shape = (int(rng.integers(0, 16)), int(rng.integers(0, 16)))
        levels = int(rng.integers(1, 5))
        heights = rng.integers(-1, levels, size=shape) * 0.05
        if trial % 5 == 0:
            heights[rng.random(shape) < 0.1] = np.nan
        if trial % 7 == 0:
            heights = heights.astype(np.float32)
        if trial % 11 == 0:  # long runs both ways: ties between across-first and along-first
            heights = np.kron(heights[:4, :4], np.ones((3, 3)))
        _assert_same(heights)


_levels = st.sampled_from([0.0, -0.05, 0.05, 0.1, 0.15, float("nan")])


@fuzz(300)
@given(arrays(np.float64, st.tuples(st.integers(0, 12), st.integers(0, 12)), elements=_levels))
def test_same_boxes_as_the_reference_fuzzed(heights: np.ndarray) -> None:
    _assert_same(heights)


def test_a_single_level_field_is_one_box_and_the_floor_none() -> None:
    assert merge_posts(np.full((40, 30), 0.05)) == [PostBox(0, 0, 40, 30, 0.05)]
    assert merge_posts(np.zeros((5, 5))) == [] and merge_posts(np.zeros((0, 4))) == []
