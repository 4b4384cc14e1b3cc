"""The arithmetic under the ROS messages, which needs no ROS: quaternions against MuJoCo's, the skid-steer's
velocities from the rover's own model, and each action found again from its velocity."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.ros.kinematics import (
    FULL_WHEEL_SPEED_RAD_S,
    ROVER_DRIVE,
    TRACK_WIDTH_M,
    WHEEL_RADIUS_M,
    SkidSteer,
    action_velocity,
    euler_from_quaternion,
    nearest_action,
    quaternion_from_euler,
)
from planlearn.terrain.world.rover import ACTION_NAMES, RoverConfig
from planlearn.terrain.world.scene import ROVER_XML_PATH
from planlearn.terrain.world.sensors import euler_zyx

# pitch kept off ±90°, where roll and yaw are one rotation and no decomposition can give both back
ROLL_YAW = st.floats(-math.pi + 1e-6, math.pi - 1e-6)
PITCH = st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3)


@fuzz(300)
@given(ROLL_YAW, PITCH, ROLL_YAW)
def test_euler_quaternion_round_trip(roll: float, pitch: float, yaw: float) -> None:
    q = quaternion_from_euler(roll, pitch, yaw)
    assert math.isclose(math.hypot(*q), 1.0, rel_tol=1e-12)
    back = euler_from_quaternion(*q)
    assert np.allclose(back, (roll, pitch, yaw), atol=1e-6)


@fuzz(200)
@given(ROLL_YAW, PITCH, ROLL_YAW)
def test_quaternions_agree_with_mujoco(roll: float, pitch: float, yaw: float) -> None:
    """The rover's own sensors read angles with ``euler_zyx`` off MuJoCo's (w, x, y, z) quaternions: the same."""
    x, y, z, w = quaternion_from_euler(roll, pitch, yaw)
    mj = np.empty(4)  # MuJoCo's composition of the same three turns, yaw first
    parts = [((0.0, 0.0, 1.0), yaw), ((0.0, 1.0, 0.0), pitch), ((1.0, 0.0, 0.0), roll)]
    quats = []
    for axis, angle in parts:
        q = np.empty(4)
        mujoco.mju_axisAngle2Quat(q, np.array(axis), angle)
        quats.append(q)
    mujoco.mju_mulQuat(mj, quats[0], quats[1])
    mujoco.mju_mulQuat(mj, mj.copy(), quats[2])
    assert np.allclose(mj, (w, x, y, z), atol=1e-9) or np.allclose(mj, (-w, -x, -y, -z), atol=1e-9)
    got_yaw, got_pitch, got_roll = euler_zyx(np.array([w, x, y, z]))
    assert np.allclose(euler_from_quaternion(x, y, z, w), (got_roll, got_pitch, got_yaw), atol=1e-9)


def test_unnormalised_quaternions_are_normalised_and_zero_ones_refused() -> None:
    x, y, z, w = quaternion_from_euler(0.1, -0.2, 0.3)
    assert np.allclose(euler_from_quaternion(3 * x, 3 * y, 3 * z, 3 * w), (0.1, -0.2, 0.3))
    with pytest.raises(ValueError, match="not a rotation"):
        euler_from_quaternion(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="not a rotation"):
        euler_from_quaternion(math.nan, 0.0, 0.0, 1.0)


def test_the_drive_constants_are_the_rover_models() -> None:
    """The wheel radius and track width are read off rover.xml here, so that a changed model fails this test."""
    root = ET.parse(ROVER_XML_PATH).getroot()
    wheel = root.find(".//default[@class='wheel']/geom")
    assert wheel is not None
    assert float(wheel.attrib["size"].split()[0]) == WHEEL_RADIUS_M
    ys = {float(b.attrib["pos"].split()[1]) for b in root.iter("body") if b.attrib["name"].startswith("wheel_")}
    assert ys == {TRACK_WIDTH_M / 2, -TRACK_WIDTH_M / 2}
    assert RoverConfig().wheel_speed_rad_s == FULL_WHEEL_SPEED_RAD_S


def test_action_velocities_by_hand() -> None:
    # r = 0.1 m, W = 0.4 m, full speed 3 rad/s: a wheel's rim moves at 0.3 m/s
    expected = {
        "forward": (0.3, 0.0),
        "back": (-0.3, 0.0),
        "forward-left": (0.15, 0.75),  # v = 0.1 (0 + 3)/2, ω = 0.1 (3 − 0)/0.4
        "forward-right": (0.15, -0.75),
        "spin-left": (0.0, 1.5),  # ω = 0.1 (3 + 3)/0.4
        "spin-right": (0.0, -1.5),
        "back-left": (-0.15, -0.75),  # reversing along forward-left's arc: right wheels backward, turning right
        "back-right": (-0.15, 0.75),
    }
    assert set(expected) == set(ACTION_NAMES)
    for name, (v, w) in expected.items():
        assert np.allclose(action_velocity(name), (v, w)), name
        assert np.allclose(action_velocity(ACTION_NAMES.index(name)), (v, w)), name


@pytest.mark.parametrize("drive", [ROVER_DRIVE, SkidSteer(0.05, 0.6, 10.0)])
def test_each_action_is_the_nearest_to_its_own_velocity(drive: SkidSteer) -> None:
    for name in ACTION_NAMES:
        assert nearest_action(*action_velocity(name, drive), drive) == name


def test_nearest_action_of_other_velocities() -> None:
    assert nearest_action(0.0, 0.0) is None  # a stop: no action stands still
    assert nearest_action(0.001, 0.001) is None
    assert nearest_action(5.0, 0.0) == "forward"  # faster than the rover can: still forward
    assert nearest_action(0.28, 0.1) == "forward"
    assert nearest_action(0.02, 1.2) == "spin-left"
    assert nearest_action(-0.1, 0.0) == "back"
    with pytest.raises(ValueError, match="not a velocity"):
        nearest_action(math.inf, 0.0)


@fuzz(200)
@given(st.floats(-1, 1), st.floats(-1, 1))
def test_wheel_speeds_round_trip(left: float, right: float) -> None:
    assert np.allclose(ROVER_DRIVE.wheel_fractions(*ROVER_DRIVE.body_velocity(left, right)), (left, right))


def test_bad_drives_and_actions_are_refused() -> None:
    with pytest.raises(ValueError, match="track_width_m"):
        SkidSteer(track_width_m=0.0)
    with pytest.raises(ValueError, match="no action 'sideways'"):
        action_velocity("sideways")
    with pytest.raises(ValueError, match="0 to 7"):
        action_velocity(8)


@fuzz(200)
@given(st.floats(0.06, 1), st.sampled_from(ACTION_NAMES))  # above the stop deadband, 0.05
def test_any_speed_of_an_action_is_that_action(scale: float, name: str) -> None:
    """An action's wheel speeds at a fraction of full speed are still that action (a slow reverse is ``back``)."""
    v, w = action_velocity(name)
    assert nearest_action(scale * v, scale * w) == name
