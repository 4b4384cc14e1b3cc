"""The rover: the eight actions do what their names say, replays are bit-exact, outcomes are detected."""

import math
from pathlib import Path

import numpy as np
import pytest

from planlearn.terrain.control.calibration import drive_forward, search_crossing
from planlearn.terrain.world.rover import ACTION_NAMES, ACTIONS, Rover, RoverConfig, Status
from planlearn.terrain.world.sensors import RangeImage, RangeImagerConfig
from planlearn.terrain.world.stepfield import StepField, generate

FLAT = StepField(np.zeros((12, 12)))  # a field of floor-level posts: flat ground all the way


@pytest.fixture(scope="module")
def flat_rover() -> Rover:
    return Rover(FLAT)


def test_exactly_the_papers_eight_actions() -> None:
    assert ACTION_NAMES == (
        "forward-left", "forward", "forward-right", "spin-left", "spin-right", "back-left", "back", "back-right",
    )  # fmt: skip
    assert all(abs(a.left) <= 1 and abs(a.right) <= 1 for a in ACTIONS.values())


# Expected signs over two seconds on flat ground: (dx, dy, dyaw); 0 means "small".
EXPECTED = {
    "forward-left": (+1, +1, +1),
    "forward": (+1, 0, 0),
    "forward-right": (+1, -1, -1),
    "spin-left": (0, None, +1),
    "spin-right": (0, None, -1),
    "back-left": (-1, +1, -1),  # reversing along an arc centred on the left: tail swings left, nose right
    "back": (-1, 0, 0),
    "back-right": (-1, -1, +1),
}


@pytest.mark.parametrize("name", ACTION_NAMES)
def test_each_action_on_flat_ground_moves_as_named(flat_rover: Rover, name: str) -> None:
    start = flat_rover.reset()
    flat_rover.apply(name)
    end = flat_rover.apply(ACTION_NAMES.index(name))  # by index as well as by name
    assert end.status is Status.RUNNING and end.actions == 2 and end.time_s == pytest.approx(2.0)
    dx, dy = end.pose.x_m - start.pose.x_m, end.pose.y_m - start.pose.y_m
    dyaw = math.degrees(end.pose.yaw_rad - start.pose.yaw_rad)
    sx, sy, syaw = EXPECTED[name]
    assert dx > 0.2 if sx > 0 else dx < -0.2 if sx < 0 else abs(dx) < 0.1, f"dx {dx:+.3f}"
    if sy is not None:
        assert dy > 0.01 if sy > 0 else dy < -0.01 if sy < 0 else abs(dy) < 0.01, f"dy {dy:+.3f}"
    assert dyaw > 20 if syaw > 0 else dyaw < -20 if syaw < 0 else abs(dyaw) < 1, f"dyaw {dyaw:+.1f}"
    assert abs(math.degrees(end.attitude.pitch_rad)) < 3 and abs(math.degrees(end.attitude.roll_rad)) < 3


def test_straight_forward_speed_is_the_preset(flat_rover: Rover) -> None:
    start = flat_rover.reset()
    flat_rover.apply("forward")
    end = flat_rover.apply("forward")  # the second second runs at steady speed
    speed = flat_rover.config.wheel_speed_rad_s * 0.10  # wheel radius 0.1 m
    assert end.progress_m - start.progress_m == pytest.approx(2 * speed, rel=0.05)


def test_snapshot_restore_replays_bit_exactly() -> None:
    rover = Rover(generate("random", 0))
    for name in ("forward", "forward-left", "forward"):
        rover.apply(name)
    snap = rover.snapshot()
    first = [rover.apply(name) for name in ("forward", "spin-right", "forward")]
    qpos, qvel = rover.sim.data.qpos.copy(), rover.sim.data.qvel.copy()
    rover.apply("back")  # wander off, then come back
    rover.restore(snap)
    again = [rover.apply(name) for name in ("forward", "spin-right", "forward")]
    assert again == first  # frozen dataclasses of floats: equality is bit-exactness
    assert np.array_equal(qpos, rover.sim.data.qpos) and np.array_equal(qvel, rover.sim.data.qvel)
    assert rover.reset() == Rover(generate("random", 0)).reset(), "two rovers on one field start identically"


def test_success_past_the_field(flat_rover: Rover) -> None:
    outcome = drive_forward(flat_rover)
    assert outcome.status is Status.SUCCESS and outcome.success and outcome.done
    assert outcome.pose.x_m >= flat_rover.goal_x_m > FLAT.length_m
    assert flat_rover.apply("back") == outcome, "a finished run stays finished"


def test_flip_is_detected(flat_rover: Rover) -> None:
    flat_rover.reset()
    placed = flat_rover.place(0.6, 0.0, roll_rad=math.radians(80))
    assert math.degrees(placed.attitude.roll_rad) == pytest.approx(80, abs=0.5)  # REP 103: left side up
    outcome = flat_rover.apply("forward")
    assert outcome.status is Status.FLIPPED and outcome.failed and "roll" in outcome.detail
    assert outcome.time_s - placed.time_s < 0.2, "detected within the action, not at its end"


def test_pitch_sign_and_nose_down_flip(flat_rover: Rover) -> None:
    flat_rover.reset()
    placed = flat_rover.place(0.6, 0.0, pitch_rad=math.radians(70))
    assert placed.attitude.pitch_rad == pytest.approx(math.radians(70), abs=0.01)  # REP 103: nose down
    assert flat_rover.apply("forward").status is Status.FLIPPED


def test_leaving_the_sides_is_a_failure(flat_rover: Rover) -> None:
    flat_rover.reset()
    flat_rover.place(0.6, 0.3, yaw_rad=math.pi / 2)  # heading for the left side, 0.3 m away
    outcomes = [flat_rover.apply("forward") for _ in range(4)]
    assert outcomes[-1].status is Status.LEFT_FIELD
    assert abs(outcomes[-1].pose.y_m) > FLAT.width_m / 2


def test_stuck_at_a_step_too_tall_to_climb() -> None:
    heights = np.zeros((12, 12))
    heights[3:, :] = 0.15  # 1.5 wheel radii (taller walls it can climb part-way and flip over backwards)
    rover = Rover(StepField(heights), RoverConfig(stuck_after_s=4.0))
    outcome = drive_forward(rover)
    assert outcome.status is Status.STUCK and outcome.actions <= 10
    assert outcome.pose.x_m < 0.3, "it never got up the step"


def test_physics_failure_is_an_outcome_not_a_crash(flat_rover: Rover, mujoco_log_here: Path) -> None:
    flat_rover.reset()
    flat_rover.sim.data.qvel[:] = np.nan
    outcome = flat_rover.apply("forward")
    assert outcome.status is Status.PHYSICS and outcome.failed
    assert flat_rover.reset().status is Status.RUNNING, "reset recovers"


def test_a_pillar_stops_forward_but_not_a_search() -> None:
    heights = np.full((12, 12), 0.05)
    heights[5, 3:5] = 0.15  # two pillars two units above the rest, in the right wheel's path
    rover = Rover(StepField(heights))
    assert drive_forward(rover).failed
    found = search_crossing(rover, budget=60)
    assert found.success, found
    rover.reset()
    for name in found.actions:
        outcome = rover.apply(name)
    assert outcome.success, "the path replays to success"


# ---- standing still: hold ------------------------------------------------------------------------------------------
def test_hold_passes_time_without_an_action_or_moving(flat_rover: Rover) -> None:
    start = flat_rover.reset()
    held = flat_rover.hold(2.0)
    assert held.time_s - start.time_s == pytest.approx(2.0, abs=1e-9)
    assert held.status is Status.RUNNING and held.actions == 0 == flat_rover.observe().actions
    assert abs(held.pose.x_m - start.pose.x_m) < 1e-3 and abs(held.pose.y_m - start.pose.y_m) < 1e-3
    assert abs(held.pose.yaw_rad - start.pose.yaw_rad) < 1e-3
    driven = flat_rover.apply("forward")
    after = flat_rover.hold(1.0)
    assert after.actions == driven.actions == 1, "a hold is no action"
    assert after.pose.x_m - driven.pose.x_m < 0.02, "the wheels held: it stops, it does not drive on"
    assert after.time_s - driven.time_s == pytest.approx(1.0, abs=1e-9)


def test_hold_is_whole_checks_and_at_least_one(flat_rover: Rover) -> None:
    check = flat_rover.config.check_every_s
    start = flat_rover.reset()
    assert flat_rover.hold(0.01).time_s - start.time_s == pytest.approx(check, abs=1e-9)
    before = flat_rover.observe()
    assert flat_rover.hold(3.3 * check).time_s - before.time_s == pytest.approx(3 * check, abs=1e-9)


def test_holding_without_progress_is_stuck_and_the_run_stays_over(flat_rover: Rover) -> None:
    limit = flat_rover.config.stuck_after_s
    flat_rover.reset()
    assert flat_rover.hold(limit - 0.5).status is Status.RUNNING
    stuck = flat_rover.hold(1.0)
    assert stuck.status is Status.STUCK and stuck.failed and stuck.done and stuck.actions == 0
    assert stuck.time_s >= limit
    assert flat_rover.hold(2.0) == stuck, "a finished run stays finished"
    assert flat_rover.apply("forward") == stuck and flat_rover.observe() == stuck
    assert flat_rover.reset().status is Status.RUNNING


def test_holding_counts_towards_the_time_limit() -> None:
    rover = Rover(FLAT, RoverConfig(time_limit_s=2.0, stuck_after_s=100.0))
    rover.apply("forward")
    outcome = rover.hold(1.5)
    assert outcome.status is Status.TIMEOUT and outcome.actions == 1


# ---- frames of any imager: frame ------------------------------------------------------------------------------------
def assert_same_frame(a: RangeImage, b: RangeImage) -> None:
    assert np.array_equal(a.range_m, b.range_m, equal_nan=True) and np.array_equal(a.valid, b.valid)
    assert np.array_equal(a.points_m, b.points_m)
    assert a.origin_m is not None and b.origin_m is not None and np.array_equal(a.origin_m, b.origin_m)


def test_frame_of_the_rovers_own_imager_is_its_range_image(flat_rover: Rover) -> None:
    flat_rover.reset()
    flat_rover.apply("forward-left")
    own = flat_rover.range_image()
    assert_same_frame(flat_rover.frame(flat_rover.config.imager), own)
    assert_same_frame(flat_rover.frame(RangeImagerConfig()), own)  # an equal configuration: the same imager
    assert own.valid.any() and own.range_m.shape == own.valid.shape == (36, 44)


def test_frame_of_another_imager_has_its_resolution(flat_rover: Rover) -> None:
    flat_rover.reset()
    coarse = flat_rover.frame(RangeImagerConfig(width_px=22, height_px=18))
    assert coarse.range_m.shape == coarse.valid.shape == (18, 22)
    assert coarse.points_m.shape == (int(coarse.valid.sum()), 3) and coarse.valid.any()
    own = flat_rover.range_image()
    assert own.origin_m is not None and coarse.origin_m is not None
    assert np.array_equal(coarse.origin_m, own.origin_m), "the same mount"
    tilted = flat_rover.frame(RangeImagerConfig(tilt_up_deg=20.0))
    assert tilted.range_m.shape == own.range_m.shape and np.nanmean(tilted.range_m) > np.nanmean(own.range_m)


def test_frame_noise_comes_from_the_generator(flat_rover: Rover) -> None:
    flat_rover.reset()
    noisy = RangeImagerConfig(noise_sd_per_m=0.01)
    first = flat_rover.frame(noisy, np.random.default_rng(5))
    assert_same_frame(flat_rover.frame(noisy, np.random.default_rng(5)), first)  # the same seed, the same frame
    other = flat_rover.frame(noisy, np.random.default_rng(6))
    exact = flat_rover.range_image()
    for frame in (other, exact):
        both = first.valid & frame.valid
        assert not np.array_equal(first.range_m[both], frame.range_m[both])
    both = first.valid & exact.valid
    assert np.abs(first.range_m[both] - exact.range_m[both]).max() < 0.2, "noise of about 1 cm per metre"
    assert_same_frame(flat_rover.range_image(), exact)  # sensing never moves the state
