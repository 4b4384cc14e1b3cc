"""The step-field scene: every model steps cleanly, merging keeps the surface and cuts the geoms."""

import mujoco
import numpy as np
import pytest

from planlearn.sim import Sim, load_model, step_clean
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.scene import (
    ROVER_XML_PATH,
    TERRAIN_GROUP,
    SceneConfig,
    SceneTooLargeError,
    build_model,
    export_scene,
    merge_posts,
    post_boxes,
)
from planlearn.terrain.world.stepfield import FieldConfig, StepField, generate


def test_rover_file_compiles_and_steps_clean() -> None:
    model = load_model(ROVER_XML_PATH)
    assert model.nu == 4 and model.nbody == 6
    assert 10.0 <= float(model.body_subtreemass[1]) <= 20.0  # the rover's total mass, kg
    step_clean(model)


@pytest.mark.parametrize("pattern", sorted(PATTERNS))
def test_scene_of_every_pattern_steps_clean(pattern: str) -> None:
    rover = Rover(generate(pattern, 1))  # its start pose becomes the model's default configuration
    step_clean(rover.sim.model, seconds=1.0)
    step_clean(build_model(generate(pattern, 1), SceneConfig(merge_posts=False)), seconds=0.2)


def _covers_exactly_once(heights: np.ndarray) -> None:
    count = np.zeros(heights.shape, dtype=int)
    for box in merge_posts(heights):
        block = heights[box.row : box.row + box.rows, box.col : box.col + box.cols]
        assert np.all(block == box.height_m), "a box only merges posts of one height"
        count[box.row : box.row + box.rows, box.col : box.col + box.cols] += 1
    assert np.array_equal(count, (heights > 0).astype(int)), "every post above the floor in exactly one box"


def test_merging_covers_every_post_exactly_once() -> None:
    for seed in range(10):
        _covers_exactly_once(generate("random", seed, FieldConfig(pallets=2)).heights_m)
    _covers_exactly_once(np.random.default_rng(0).integers(0, 3, size=(9, 7)) * 0.05)
    assert merge_posts(np.full((12, 12), 0.05)) == merge_posts(np.full((12, 12), 0.05))[:1]  # flat: one box


# Largest merged/per-post box ratio per pattern. Diagonal ridges merge worst: equal heights run along a
# diagonal, which axis-aligned rectangles cannot follow.
MERGE_RATIO = {"flat": 0.01, "perpendicular-hill": 0.1, "pinnacle": 0.2, "valley": 0.2, "random": 0.35}


def test_merged_scene_has_far_fewer_geoms() -> None:
    for pattern in PATTERNS:
        for seed in range(3):
            field = generate(pattern, seed, FieldConfig(pallets=2))
            merged, per_post = len(post_boxes(field)), len(post_boxes(field, merge=False))
            assert merged <= MERGE_RATIO.get(pattern, 0.8) * per_post, f"{pattern}: {merged} from {per_post} posts"
    field = generate("random", 0)
    diff = build_model(field, SceneConfig(merge_posts=False)).ngeom - build_model(field).ngeom
    assert diff == len(post_boxes(field, merge=False)) - len(post_boxes(field))


def _surface_heights(model: mujoco.MjModel, points: np.ndarray) -> np.ndarray:
    """Cast straight down from 1 m onto the terrain geoms only."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    groups = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
    groups[TERRAIN_GROUP] = 1
    geomid = np.zeros(1, dtype=np.int32)
    down = np.array([0.0, 0.0, -1.0])
    return np.array([1.0 - mujoco.mj_ray(model, data, np.array([x, y, 1.0]), down, groups, 1, -1, geomid)
                     for x, y in points])  # fmt: skip


def test_merged_scene_has_the_grids_surface() -> None:
    field = generate("random", 4, FieldConfig(pallets=2))
    w = field.post_width_m
    points, expected = [], []
    for r in range(field.rows):
        for c in range(field.cols):
            x, y = field.post_center(r, c)
            for dx, dy in ((0, 0), (0.4 * w, -0.4 * w), (-0.4 * w, 0.4 * w)):
                points.append((x + dx, y + dy))
                expected.append(field.heights_m[r, c])
    points.extend([(-0.3, 0.0), (field.length_m + 0.3, 0.0), (1.0, field.width_m / 2 + 0.2)])
    expected.extend([0.0, 0.0, 0.0])  # the floor before, after and beside the field
    for merge in (True, False):
        heights = _surface_heights(build_model(field, SceneConfig(merge_posts=merge)), np.array(points))
        np.testing.assert_allclose(heights, expected, atol=1e-9)


def test_exported_scene_opens_standalone(tmp_path) -> None:
    field = StepField(np.full((4, 6), 0.05))
    scene = export_scene(field, tmp_path)
    assert (tmp_path / "rover.xml").is_file()
    model = load_model(scene)
    assert model.ngeom == build_model(field).ngeom
    Sim(model).step(10)


def test_a_scene_past_the_box_limit_is_refused_before_compiling() -> None:
    checker = np.indices((40, 40)).sum(axis=0) % 2 * 0.05  # nothing merges: 800 single-post boxes
    field = StepField(checker)
    with pytest.raises(SceneTooLargeError, match=r"800 boxes \(40 × 40 posts\), over the limit of 799"):
        build_model(field, SceneConfig(max_boxes=799))
    assert build_model(field, SceneConfig(max_boxes=800)).ngeom > 800
