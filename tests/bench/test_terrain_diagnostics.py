"""The diagnostics' building blocks: privileged features read the true field, perturbed starts, a local-goal search."""

import math
from pathlib import Path

import numpy as np
import pytest

from planlearn.bench.terrain_diagnostics import (
    GRID_AHEAD_M,
    GRID_LEFT_M,
    clone_and_drive,
    corridor_clearances,
    drive_receding,
    height_grid,
    heights_at,
    logged_paths,
    perturb_start,
)
from planlearn.terrain.cloning.experiment import Recipe
from planlearn.terrain.control.instructor import Instructor, InstructorConfig
from planlearn.terrain.world.rover import Pose, Rover
from planlearn.terrain.world.sources import sources_from_files
from planlearn.terrain.world.stepfield import StepField, write_csv


def _wall_field() -> StepField:
    heights = np.full((12, 12), 0.05)
    heights[6:, :6] = 0.15  # a 10 cm step up at x = 0.6 m on the right half (columns 0-5: y < 0)
    return StepField(heights)


def test_heights_at_matches_the_scalar_lookup() -> None:
    field = _wall_field()
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-0.2, 1.4, 200), rng.uniform(-0.8, 0.8, 200)
    expected = [field.height_at(a, b) for a, b in zip(x, y, strict=True)]
    np.testing.assert_array_equal(heights_at(field, x, y), expected)


def test_height_grid_is_in_the_robot_frame() -> None:
    field = _wall_field()
    facing = height_grid(field, Pose(0.05, 0.0, 0.0)).reshape(len(GRID_AHEAD_M), len(GRID_LEFT_M))
    i = int(np.argmin(np.abs(GRID_AHEAD_M - 0.85)))  # 0.9 m ahead: on the step
    assert facing[i, GRID_LEFT_M < -0.05].min() == pytest.approx(0.10), "the step is 10 cm up on the right"
    assert facing[i, GRID_LEFT_M > 0.05].max() == pytest.approx(0.0), "the left half stays level"
    turned = height_grid(field, Pose(0.05, 0.0, math.pi)).reshape(facing.shape)
    assert turned[i].max() == pytest.approx(-0.05), "facing back, 0.9 m ahead is the floor before the field"


def test_corridor_clearance_finds_the_step_under_the_right_tyres_only() -> None:
    clear = corridor_clearances(_wall_field(), Pose(0.0, 0.0, 0.0)).reshape(9, 3)
    straight = clear[4]  # the headings run -40° … +40°; index 4 is straight on
    assert straight[1] == pytest.approx(0.60, abs=0.051), "right tyres meet the step at x = 0.6 m"
    assert straight[0] > 2.0, "the left tyres have nothing to climb within view (the field's end is a drop)"
    assert straight[2] == straight[1], "the corridor's clearance is the nearer"
    assert clear[8, 2] < 1.0, "40° to the left, the corridor runs off the field's side"


def test_perturbed_start_moves_and_turns_the_rover() -> None:
    rover = Rover(_wall_field())
    start = rover.reset().pose
    moved = perturb_start(rover, 0.005, math.radians(2)).pose
    assert moved.y_m - start.y_m == pytest.approx(0.005, abs=1e-4)
    assert math.degrees(moved.yaw_rad - start.yaw_rad) == pytest.approx(2.0, abs=0.05)
    assert perturb_start(rover, 0.0, 0.0).pose == start, "no perturbation: the start itself"


def test_a_local_goal_ends_the_search_early() -> None:
    rover = Rover(StepField(np.full((12, 12), 0.05)))
    start = rover.reset()
    full = Instructor(InstructorConfig(budget=60)).search(rover)
    near = Instructor(InstructorConfig(budget=60)).search(rover, goal_x_m=start.pose.x_m + 0.5)
    assert full.found and near.found and len(near.actions) < len(full.actions)
    assert near.final.pose.x_m >= start.pose.x_m + 0.5 and not near.final.done
    outcome, actions = drive_receding(rover, 0.5, 40)
    assert outcome.success and set(actions) == {"forward"}, "on a flat field it just drives on"


def test_cloning_from_logged_paths(tmp_path: Path) -> None:
    tiny = Recipe(pattern="flat", train_fields=2, instructor=InstructorConfig(budget=40))
    paths = logged_paths(tmp_path, tiny)  # instructs the two fields, then reads the log
    assert sorted(s.field_id for s, _ in paths) == ["flat-s10000", "flat-s10001"] and all(a for _, a in paths)
    assert logged_paths(tmp_path, tiny) == paths, "the second time it only reads the log"
    path = tmp_path / "flat.csv"
    write_csv(StepField(np.full((4, 12), 0.05)), path)
    (source,) = sources_from_files([path])
    straight = ("forward",) * 6
    model, outcomes = clone_and_drive([(source, straight)], "corridor clearances (9 headings)", [source], 1, 1)
    assert model.classes == ("forward",) and outcomes == {"success": 1}
