"""The deadman: zero velocity on a stale input, a tilt past the flip limit, an e-stop, shutdown; no decision from old
data. No ROS needed: time is the caller's."""

from __future__ import annotations

import math

import pytest

from planlearn.ros.safety import INPUTS, ZERO, Deadman, SafetyLimits

GO = (0.3, 0.0)


def _fresh(now: float = 0.0) -> Deadman:
    gate = Deadman()
    for name in INPUTS:
        gate.heard(name, now)
    gate.attitude(0.0, 0.0)
    return gate


def test_fresh_inputs_and_a_level_rover_drive() -> None:
    gate = _fresh()
    assert gate.stop_reason(0.4) is None and gate.command(GO, 0.4) == GO


def test_the_rover_stops_within_the_limit_when_the_point_cloud_stops() -> None:
    gate = _fresh()
    tick = 0.05  # the command rate: 20 Hz
    stopped_at = None
    for k in range(1, 40):  # odometry and the IMU go on; the range images stop at t = 0
        now = k * tick
        gate.heard("odometry", now)
        gate.heard("imu", now)
        if gate.command(GO, now) == ZERO:
            stopped_at = now
            break
    assert stopped_at is not None and stopped_at <= 0.6, stopped_at  # the deadman's figure to reach: ≤ 0.6 s
    assert gate.stop_reason(stopped_at) == f"points is {stopped_at:.2f} s old (limit 0.5 s)"
    gate.heard("points", stopped_at)  # the camera comes back: the rover may go on
    assert gate.command(GO, stopped_at) == GO


def test_a_message_is_as_old_as_its_stamp_not_its_arrival() -> None:
    gate = _fresh()
    gate.heard("points", -10.0)  # a late message stamped long ago does not freshen the input
    assert gate.command(GO, 0.7) == ZERO and "points is 0.70 s old" in (gate.stop_reason(0.7) or "")


@pytest.mark.parametrize(("roll", "pitch"), [(0.0, math.radians(56)), (math.radians(-60), 0.0), (math.nan, 0.0)])
def test_a_tilt_past_the_flip_limit_stops_it(roll: float, pitch: float) -> None:
    gate = _fresh()
    gate.attitude(roll, pitch)
    assert gate.command(GO, 0.1) == ZERO and "flip limit 55°" in (gate.stop_reason(0.1) or "")


def test_the_e_stop_holds_it_until_released_and_shutdown_for_good() -> None:
    gate = _fresh()
    gate.estop(True)
    assert gate.command(GO, 0.1) == ZERO and gate.stop_reason(0.1) == "e-stop"
    gate.estop(False)
    assert gate.command(GO, 0.1) == GO
    gate.shut_down()
    gate.estop(False)
    assert gate.command(GO, 0.1) == ZERO and gate.stop_reason(0.1) == "shut down"


def test_nothing_moves_before_every_input_has_come_and_nothing_absurd_goes_out() -> None:
    gate = Deadman()
    assert gate.command(GO, 0.0) == ZERO and gate.stop_reason(0.0) == "no points yet"
    assert _fresh().command((math.inf, 0.0), 0.1) == ZERO


def test_no_decision_from_data_older_than_the_limit() -> None:
    gate = _fresh()
    stamps = {"points": 1.0, "odometry": 1.4, "imu": 1.45}
    assert gate.may_decide(stamps, 1.5) is None
    assert gate.may_decide(stamps, 1.6) == "the decision's points is 0.60 s old (limit 0.5 s)"
    assert gate.may_decide({"points": 1.5}, 1.5) == "no odometry in the decision"


def test_the_limits_are_checked() -> None:
    with pytest.raises(ValueError, match="stale_after_s must be"):
        SafetyLimits(stale_after_s=0.0)
    with pytest.raises(ValueError, match="inputs must be some of"):
        SafetyLimits(inputs=("lidar",))
    assert Deadman(SafetyLimits(inputs=("points", "odometry"))).limits.inputs == ("points", "odometry")
