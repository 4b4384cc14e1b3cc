"""The sensed rover: fed what a simulated rover senses, it reads as that rover does (pose, attitude, frames, state),
keeps the run's bookkeeping from the sensed states, and a controller driving through it takes the actions it takes
in ``evaluate``. No ROS here: the readings go in as :class:`Sensed` values."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import mujoco
import numpy as np
import pytest

import planlearn as pl
from planlearn.ros.sensed import SIM_STATE, Sensed, SensedRover, sensed_from, sim_state_of
from planlearn.terrain.control.controllers import Controller
from planlearn.terrain.control.envisage import EnvisageConfig, sensing_rng
from planlearn.terrain.world.actions import WHEEL_JOINTS
from planlearn.terrain.world.rover import Rover, RoverConfig, Status
from planlearn.terrain.world.sensors import RangeImage, axis_quat
from planlearn.terrain.world.sources import FieldSource
from planlearn.terrain.world.stepfield import StepField

RUBBLE = pl.fields(1, seed=7, pattern="rubble")[0]


def flat_like(field: StepField) -> StepField:
    """The field's footprint with every post at the floor: all a sensed rover needs to know of it."""
    return StepField(np.zeros(field.heights_m.shape), field.post_width_m, field.limits)


def without_origin(frame: RangeImage) -> RangeImage:
    """The frame as it comes over ROS (``cloud_to_frame(msg, None)``): no rays' origin."""
    return RangeImage(frame.range_m, frame.points_m, frame.valid)


@pytest.fixture
def world() -> Rover:
    """A simulated rover on rubble, three actions in: moving, turned, tilted."""
    rover = Rover(RUBBLE.load())
    for action in ("forward", "forward-left", "forward"):
        rover.apply(action)
    return rover


@pytest.fixture
def sensed_rover() -> SensedRover:
    return SensedRover(flat_like(RUBBLE.load()))


def frames_equal(a: RangeImage, b: RangeImage) -> bool:
    return (
        np.array_equal(a.range_m, b.range_m, equal_nan=True)
        and np.array_equal(a.valid, b.valid)
        and np.array_equal(a.points_m, b.points_m)
    )


# ---- (a) the readings --------------------------------------------------------------------------------------------
def test_a_sensed_rover_reads_as_the_world_rover(world: Rover, sensed_rover: SensedRover) -> None:
    frame = world.range_image()
    assert frame.origin_m is not None and (~frame.valid).any(), "a frame with its origin and pixels without returns"
    sensed_rover.sense(sensed_from(world, frame))
    assert sensed_rover.pose() == world.pose()  # frozen dataclasses of floats: bit for bit
    assert sensed_rover.attitude() == world.attitude()
    assert world.attitude().pitch_rad != 0.0 and world.pose().yaw_rad != 0.0, "a pose worth comparing"
    for got in (sensed_rover.range_image(), sensed_rover.frame(world.config.imager)):
        assert frames_equal(got, frame)
        assert got.origin_m is not None and np.array_equal(got.origin_m, frame.origin_m)


def test_a_frame_without_origin_gets_the_mount_of_the_rovers_model(world: Rover, sensed_rover: SensedRover) -> None:
    frame = world.range_image()
    sensed_rover.sense(sensed_from(world, without_origin(frame)))
    got = sensed_rover.frame(world.config.imager)
    assert frames_equal(got, frame)
    assert got.origin_m is not None and frame.origin_m is not None
    assert np.array_equal(got.origin_m, frame.origin_m), "filled from its own model, bit for bit the imager's"


def test_its_frame_is_the_one_sensed_whatever_imager_is_asked_for(world: Rover, sensed_rover: SensedRover) -> None:
    frame = world.range_image()
    sensed_rover.sense(sensed_from(world, frame))
    other = dataclasses.replace(world.config.imager, width_px=11, height_px=9, noise_sd_m=0.05)
    got = sensed_rover.frame(other, np.random.default_rng(0))
    assert got.range_m.shape == frame.range_m.shape and frames_equal(got, frame)


def test_sensed_from_reads_the_simulated_rovers_joints(world: Rover) -> None:
    frame = world.range_image()
    sensed = sensed_from(world, frame)
    data, q, v = world.sim.data, world.root_qpos_address, int(world.sim.joint_dof_index(["root"])[0])
    assert sensed.stamp_s == world.sim.time and sensed.frame is frame and sensed.sim_state is None
    assert sensed.position_m == tuple(data.qpos[q : q + 3])
    assert sensed.orientation_wxyz == tuple(data.qpos[q + 3 : q + 7])
    assert sensed.angular_radps == tuple(data.qvel[v + 3 : v + 6])  # a free joint's angular velocity: body frame
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, data.qpos[q + 3 : q + 7])
    assert np.allclose(rot.reshape(3, 3) @ sensed.linear_mps, data.qvel[v : v + 3], rtol=0, atol=1e-12)
    assert set(sensed.wheel_angle_rad) == set(WHEEL_JOINTS) == set(sensed.wheel_speed_radps)
    wheels = world.sim.joint_qpos_index(WHEEL_JOINTS)
    assert [sensed.wheel_angle_rad[n] for n in WHEEL_JOINTS] == data.qpos[wheels].tolist()


def test_the_sensed_velocity_is_in_the_chassis_frame() -> None:
    """Turned left and driving straight on flat ground: the velocity is all along the chassis' own x."""
    rover = Rover(StepField(np.zeros((12, 12))))
    rover.apply("forward-left")
    turned = rover.apply("forward")
    assert math.degrees(turned.pose.yaw_rad) > 10
    v = sensed_from(rover, rover.range_image()).linear_mps
    speed = rover.config.wheel_speed_rad_s * 0.10  # wheel radius 0.1 m
    assert v[0] == pytest.approx(speed, rel=0.05) and abs(v[1]) < 0.01 and abs(v[2]) < 0.01
    assert all(w == pytest.approx(rover.config.wheel_speed_rad_s, rel=0.05)
               for w in sensed_from(rover, rover.range_image()).wheel_speed_radps.values())  # fmt: skip


# ---- (b) the simulator's state ----------------------------------------------------------------------------------
def test_with_the_simulators_state_the_state_is_the_worlds(world: Rover, sensed_rover: SensedRover) -> None:
    sensed = dataclasses.replace(sensed_from(world, world.range_image()), sim_state=sim_state_of(world))
    sensed_rover.sense(sensed)
    assert np.array_equal(sim_state_of(sensed_rover), sim_state_of(world))  # SIM_STATE: the rover's own, no field's
    for name in ("qpos", "qvel", "qacc_warmstart", "ctrl"):
        assert np.array_equal(getattr(sensed_rover.sim.data, name), getattr(world.sim.data, name)), name
    assert sensed_rover.sim.time == world.sim.time
    mine, theirs = sensed_rover.snapshot().sim, world.snapshot().sim
    assert mine.time == theirs.time and mine.state.shape == theirs.state.shape
    size = mujoco.mj_stateSize(world.sim.model, SIM_STATE)
    assert sensed.sim_state is not None and sensed.sim_state.shape == (size,)


def test_without_the_simulators_state_only_the_sensed_parts_are_set(world: Rover, sensed_rover: SensedRover) -> None:
    """A robot has no solver state: the pose is exact, the velocities up to rounding (body ↔ world frame)."""
    sensed_rover.sense(sensed_from(world, world.range_image()))
    data, theirs = sensed_rover.sim.data, world.sim.data
    assert np.array_equal(data.qpos, theirs.qpos)
    assert np.allclose(data.qvel, theirs.qvel, rtol=0, atol=1e-12)
    assert not data.qacc_warmstart.any() and theirs.qacc_warmstart.any()


# ---- (c) the run's bookkeeping ----------------------------------------------------------------------------------
def test_the_first_sense_starts_the_run_and_each_later_one_counts_an_action(sensed_rover: SensedRover) -> None:
    world = Rover(RUBBLE.load())
    first = sensed_rover.sense(sensed_from(world, world.range_image()))
    assert first == world.observe()  # the same outcome: pose, attitude, progress 0, time 0, actions 0, running
    assert (first.actions, first.status, first.time_s) == (0, Status.RUNNING, 0.0)
    for n, action in enumerate(("forward", "forward", "forward-right"), start=1):
        expected = world.apply(action)
        got = sensed_rover.sense(sensed_from(world, world.range_image()))
        assert got == expected, f"after {action}"
        assert sensed_rover.observe().actions == n and sensed_rover.status is Status.RUNNING
        assert not sensed_rover.done


def at(start: Sensed, stamp_s: float, **changes: object) -> Sensed:
    """A sensed state like ``start`` at another time, at rest."""
    return dataclasses.replace(start, stamp_s=stamp_s, linear_mps=(0.0, 0.0, 0.0), angular_radps=(0.0, 0.0, 0.0),
                               **changes)  # type: ignore[arg-type]  # fmt: skip


@pytest.fixture
def started() -> tuple[SensedRover, Sensed]:
    """A sensed rover whose run has started, and the sensed state it started from (the field's start)."""
    world = Rover(RUBBLE.load())
    start = sensed_from(world, world.range_image())
    rover = SensedRover(flat_like(RUBBLE.load()))
    rover.sense(start)
    return rover, start


def test_past_the_goal_line_is_success(started: tuple[SensedRover, Sensed]) -> None:
    rover, start = started
    _, y, z = start.position_m
    short = rover.sense(at(start, 1.0, position_m=(rover.goal_x_m - 0.2, y, z)))
    assert short.status is Status.RUNNING and short.actions == 1
    past = rover.sense(at(start, 2.0, position_m=(rover.goal_x_m + 0.1, y, z)))
    assert past.status is Status.SUCCESS and past.success and past.actions == 2
    assert rover.done and rover.observe() == past and rover.status is Status.SUCCESS
    assert past.pose.x_m > rover.goal_x_m > rover.field.length_m


def test_tilted_past_the_flip_limit_is_flipped(started: tuple[SensedRover, Sensed]) -> None:
    rover, start = started
    limit = math.degrees(rover.config.flip_limit_rad)
    tilted = tuple(float(v) for v in axis_quat((1.0, 0.0, 0.0), math.radians(limit - 10)))
    assert rover.sense(at(start, 1.0, orientation_wxyz=tilted)).status is Status.RUNNING
    rolled = tuple(float(v) for v in axis_quat((1.0, 0.0, 0.0), math.radians(limit + 10)))
    outcome = rover.sense(at(start, 2.0, orientation_wxyz=rolled))
    assert outcome.status is Status.FLIPPED and outcome.failed and "roll" in outcome.detail
    assert math.degrees(outcome.attitude.roll_rad) == pytest.approx(limit + 10, abs=0.01)
    assert rover.done and rover.observe() == outcome


def test_beyond_a_side_has_left_the_field(started: tuple[SensedRover, Sensed]) -> None:
    rover, start = started
    x, _, z = start.position_m
    outcome = rover.sense(at(start, 1.0, position_m=(x + 0.8, rover.field.width_m / 2 + 0.1, z)))
    assert outcome.status is Status.LEFT_FIELD and outcome.failed


def test_no_progress_for_stuck_after_s_is_stuck(started: tuple[SensedRover, Sensed]) -> None:
    rover, start = started
    limit = rover.config.stuck_after_s
    x, y, z = start.position_m
    crept = rover.sense(at(start, limit - 1.0, position_m=(x + 0.03, y, z)))  # under stuck_progress_m: no progress
    assert crept.status is Status.RUNNING
    outcome = rover.sense(at(start, limit, position_m=(x + 0.04, y, z)))
    assert outcome.status is Status.STUCK and outcome.actions == 2


def test_progress_restarts_the_stuck_clock(started: tuple[SensedRover, Sensed]) -> None:
    rover, start = started
    limit = rover.config.stuck_after_s
    x, y, z = start.position_m
    assert rover.sense(at(start, limit - 1.0, position_m=(x + 0.2, y, z))).status is Status.RUNNING
    assert rover.sense(at(start, limit, position_m=(x + 0.2, y, z))).status is Status.RUNNING
    assert rover.sense(at(start, 2 * limit - 1.0, position_m=(x + 0.2, y, z))).status is Status.STUCK


def test_the_time_limit_ends_the_run() -> None:
    config = RoverConfig(time_limit_s=3.0, stuck_after_s=100.0)
    world = Rover(RUBBLE.load(), config)
    rover = SensedRover(flat_like(RUBBLE.load()), config)
    start = sensed_from(world, world.range_image())
    rover.sense(start)
    x, y, z = start.position_m
    assert rover.sense(at(start, 2.0, position_m=(x + 0.2, y, z))).status is Status.RUNNING
    assert rover.sense(at(start, 3.0, position_m=(x + 0.4, y, z))).status is Status.TIMEOUT


def test_a_robot_clock_far_from_zero_does_not_time_out_at_once(started: tuple[SensedRover, Sensed]) -> None:
    _, start = started
    rover = SensedRover(flat_like(RUBBLE.load()))
    epoch = 1.7e9  # a robot's wall clock: seconds since 1970
    rover.sense(at(start, epoch))
    x, y, z = start.position_m
    outcome = rover.sense(at(start, epoch + 1.0, position_m=(x + 0.3, y, z)))
    assert outcome.status is Status.RUNNING, outcome.detail
    assert outcome.time_s == 1.0, "the run's time counts from its first reading"


def test_a_finished_run_stays_finished(started: tuple[SensedRover, Sensed]) -> None:
    rover, start = started
    _, y, z = start.position_m
    past = rover.sense(at(start, 1.0, position_m=(rover.goal_x_m + 0.1, y, z)))
    assert past.status is Status.SUCCESS
    rover.sense(at(start, 2.0))  # the robot keeps publishing, back before the goal
    assert rover.done and rover.observe() == past


# ---- (d) controllers driving through a sensed rover ------------------------------------------------------------
def lockstep_run(source: FieldSource, controller: Controller, envisage: bool) -> tuple[list[str], Rover, SensedRover]:
    """A run as a lockstep ROS run makes it: the world senses, the sensed rover takes it in, the controller decides
    on the sensed rover, the world drives the action. The frames come without their origin, as over ROS."""
    world = Rover(source.load())
    rover = SensedRover(flat_like(world.field), world.config)
    imager, rng = EnvisageConfig().imager, sensing_rng(0, source.field_id)
    actions: list[str] = []
    while True:
        frame = world.frame(imager, rng) if envisage else world.range_image()
        sensed = sensed_from(world, without_origin(frame))
        if envisage:
            sensed = dataclasses.replace(sensed, sim_state=sim_state_of(world))
        outcome = rover.sense(sensed)
        if outcome.done:
            return actions, world, rover
        if not actions:
            controller.reset(rover, source.field_id)
        assert len(actions) < 40, "a run that should have ended"
        action = controller.act(rover)
        actions.append(action)
        world.apply(action)


CASES: list[tuple[str, Callable[[], Controller], tuple[int, ...]]] = [
    ("tree", lambda: pl.TreeController(pl.load_tree()), (10, 11)),  # short runs: left the field, crossed
    ("envisage", lambda: pl.EnvisageController(), (4, 6)),
]


@pytest.mark.parametrize(("name", "make", "seeds"), CASES, ids=[c[0] for c in CASES])
def test_a_controller_through_a_sensed_rover_acts_as_in_evaluate(
    name: str, make: Callable[[], Controller], seeds: tuple[int, ...]
) -> None:
    for seed in seeds:
        source = pl.fields(1, seed=seed, pattern="rubble")[0]
        run = pl.evaluate([source], [make()], workers=1).fields[0].runs[name]
        actions, world, rover = lockstep_run(source, make(), envisage=name == "envisage")
        assert tuple(actions) == run.action_sequence, source.field_id
        assert 0 < len(actions) <= 15
        # the world ended it at a check within the action, which reads the sensors one step behind: the detail's
        # figures may differ in the last digit, all else is the same
        assert dataclasses.replace(rover.observe(), detail="") == dataclasses.replace(world.observe(), detail="")
        assert (rover.observe().status.value, rover.observe().actions) == (run.reason, run.actions)


# ---- (e) refusals ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "changes",
    [
        {"stamp_s": math.inf},
        {"position_m": (0.0, math.nan, 0.1)},
        {"orientation_wxyz": (math.nan, 0.0, 0.0, 0.0)},
        {"linear_mps": (0.0, 0.0, -math.inf)},
        {"angular_radps": (math.nan, 0.0, 0.0)},
    ],
    ids=["stamp", "position", "orientation", "linear", "angular"],
)
def test_a_non_finite_reading_is_refused(world: Rover, sensed_rover: SensedRover, changes: dict[str, object]) -> None:
    sensed = dataclasses.replace(sensed_from(world, world.range_image()), **changes)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="non-finite"):
        sensed_rover.sense(sensed)


@pytest.mark.parametrize("quat", [(1.0, 0.0, 0.0, 0.1), (0.5, 0.5, 0.5, 0.49), (0.0, 0.0, 0.0, 0.0)])
def test_a_non_unit_quaternion_is_refused(
    world: Rover, sensed_rover: SensedRover, quat: tuple[float, float, float, float]
) -> None:
    sensed = dataclasses.replace(sensed_from(world, world.range_image()), orientation_wxyz=quat)
    with pytest.raises(ValueError, match="unit quaternion"):
        sensed_rover.sense(sensed)


def test_it_does_not_drive(world: Rover, sensed_rover: SensedRover) -> None:
    sensed_rover.sense(sensed_from(world, world.range_image()))
    for action in ("forward", 0):
        with pytest.raises(RuntimeError, match="does not drive"):
            sensed_rover.apply(action)
    assert sensed_rover.observe().actions == 0


def test_no_frame_before_the_first_sense(sensed_rover: SensedRover) -> None:
    with pytest.raises(RuntimeError, match=r"sense\(\) first"):
        sensed_rover.frame(RoverConfig().imager)
    with pytest.raises(RuntimeError, match=r"sense\(\) first"):
        sensed_rover.range_image()


@pytest.mark.parametrize("delta", [-1, 1])
def test_a_simulator_state_of_the_wrong_length_is_refused(world: Rover, sensed_rover: SensedRover, delta: int) -> None:
    state = sim_state_of(world)
    wrong = np.zeros(state.size + delta)
    with pytest.raises(ValueError, match="simulator state"):
        sensed_rover.sense(dataclasses.replace(sensed_from(world, world.range_image()), sim_state=wrong))


def test_a_refused_reading_leaves_the_state_as_it_was(world: Rover, sensed_rover: SensedRover) -> None:
    start = Rover(RUBBLE.load())
    sensed_rover.sense(sensed_from(start, start.range_image()))
    before = sensed_rover.snapshot()
    bad = dataclasses.replace(sensed_from(world, world.range_image()), sim_state=np.zeros(3))
    with pytest.raises(ValueError):
        sensed_rover.sense(bad)
    assert np.array_equal(sensed_rover.snapshot().sim.state, before.sim.state)


@pytest.mark.parametrize("which", ["wheel_angle_rad", "wheel_speed_radps"])
def test_a_non_finite_wheel_reading_is_refused(world: Rover, sensed_rover: SensedRover, which: str) -> None:
    sensed, nan = sensed_from(world, world.range_image()), {"wheel_fl": math.nan}
    if which == "wheel_angle_rad":
        sensed = dataclasses.replace(sensed, wheel_angle_rad=nan)
    else:
        sensed = dataclasses.replace(sensed, wheel_speed_radps=nan)
    with pytest.raises(ValueError):
        sensed_rover.sense(sensed)


def test_joints_beside_the_wheels_are_ignored(world: Rover, sensed_rover: SensedRover) -> None:
    sensed = sensed_from(world, world.range_image())
    extra = dataclasses.replace(sensed, wheel_angle_rad={**sensed.wheel_angle_rad, "pan_tilt": 0.3},
                                wheel_speed_radps={**sensed.wheel_speed_radps, "pan_tilt": 1.0})  # fmt: skip
    sensed_rover.sense(extra)
    assert sensed_rover.pose() == world.pose()


def test_odometry_from_where_the_robot_was_switched_on_is_moved_onto_the_field(world: Rover) -> None:
    from planlearn.ros.sensed import in_field

    sensed = sensed_from(world, world.range_image())
    assert in_field(sensed, 0.0, 0.0, 0.0) is sensed
    # a robot switched on at the start, facing along the field, reads its own start as the origin
    x0, y0, _ = sensed.position_m
    local = dataclasses.replace(sensed, position_m=(0.0, 0.0, sensed.position_m[2]))
    back = in_field(local, x0, y0, 0.0)
    assert np.allclose(back.position_m, sensed.position_m) and back.orientation_wxyz == sensed.orientation_wxyz
    # switched on turned 90° left: its x is the field's y
    turned = in_field(dataclasses.replace(sensed, position_m=(1.0, 0.0, 0.2), orientation_wxyz=(1.0, 0, 0, 0)),
                      0.5, 0.0, math.pi / 2)  # fmt: skip
    assert np.allclose(turned.position_m, (0.5, 1.0, 0.2))
    assert np.allclose(turned.orientation_wxyz, (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)))
    assert turned.linear_mps == sensed.linear_mps  # the chassis' own velocities stay
