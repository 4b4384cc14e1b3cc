"""The command filter (clamp or refuse, never a register value outside the limits), the fall monitor and the torque
guard, without a bus."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.hardware import protocol as p
from planlearn.hardware.faults import TORQUE_OFF, CommunicationFault, RobotInterrupted, ServoFault, UnsafeCommand
from planlearn.hardware.robot_file import RobotFile
from planlearn.hardware.safety import CommandFilter, FallMonitor, TorqueGuard, force_torque_off

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from([1e308, -1e308, 0.0, -0.0, 5e-324])


@fuzz(300)
@given(st.integers(0, 11), ANY_FLOAT, ANY_FLOAT)
def test_a_row_is_inside_the_limits_or_refused(robot_file: RobotFile, k: int, goal: float, speed: float) -> None:
    f = CommandFilter(robot_file)
    j = robot_file.joints[k]
    try:
        row = f.row(j.name, f.goal(j.name, goal), f.speed(j.name, speed))
    except UnsafeCommand as exc:
        assert not (math.isfinite(goal) and math.isfinite(speed) and speed > 0), exc
        return
    lo, hi = j.raw_bounds()
    assert lo <= p.unword(row, 0) <= hi and 1 <= p.unword(row, 2) <= p.speed_to_raw(robot_file.max_speed)


def test_goals_are_clamped_like_the_simulator_clips_them(robot_file: RobotFile) -> None:
    f = CommandFilter(robot_file)
    knee = robot_file.joint("l_knee")
    assert f.goal("l_knee", 99.0) == knee.max_rad and f.goal("l_knee", -99.0) == knee.min_rad
    assert f.speed("l_knee", 99.0) == robot_file.max_speed and f.speed("l_knee", 1e-9) == p.SPEED_UNIT_RAD_S
    with pytest.raises(UnsafeCommand, match="goal nan rad is not finite; nothing was sent"):
        f.goal("l_knee", math.nan)
    with pytest.raises(UnsafeCommand, match="is not a number"):
        f.goal("l_knee", "1.0x")  # type: ignore[arg-type]
    with pytest.raises(UnsafeCommand, match="outside its limits"):
        f.goal_raw("l_knee", 3.0)  # a path around goal() is still stopped where the bytes are made


def test_the_fall_monitor_wants_both_pads_unloaded_for_the_fall_time(robot_file: RobotFile) -> None:
    m = FallMonitor(robot_file.safety, robot_file.control.period_s)
    assert m.ticks_needed == 30
    for _ in range(29):
        assert not m.update(0.0, 0.1)
    assert not m.update(0.0, 5.0)  # one foot down again: the count restarts
    assert not any(m.update(0.1, 0.2) for _ in range(29)) and m.update(0.0, 0.0)


def test_the_guard_turns_torque_off_through_repeated_interrupts() -> None:
    calls: list[int] = []

    def torque_off() -> None:
        calls.append(1)
        if len(calls) < 3:
            raise KeyboardInterrupt  # planlearn.interrupts repeats Ctrl-C every 0.1 s

    with pytest.raises(RobotInterrupted, match=f"interrupted \\(Ctrl-C\\); {TORQUE_OFF}"), TorqueGuard(torque_off):
        raise KeyboardInterrupt
    assert len(calls) == 3


def test_the_guard_says_when_torque_off_could_not_be_confirmed() -> None:
    def dead_bus() -> None:
        raise CommunicationFault("the port failed")

    confirmed = r"torque off could not be confirmed .* cut the servo power"
    with pytest.raises(CommunicationFault, match=confirmed), TorqueGuard(dead_bus):
        raise CommunicationFault("servo 3 (l_hip_pitch): read: no status packet")
    assert force_torque_off(dead_bus) == "(CommunicationFault: the port failed)"


def test_nested_guards_turn_torque_off_once_and_a_bug_gets_a_note() -> None:
    calls: list[int] = []
    guard = TorqueGuard(lambda: calls.append(1))
    with pytest.raises(CommunicationFault), guard, guard:
        raise CommunicationFault("x")
    assert len(calls) == 1
    with pytest.raises(ZeroDivisionError) as info, guard:
        _ = 1 / 0
    assert info.value.__notes__ == [TORQUE_OFF] and len(calls) == 2


def test_a_servo_fault_survives_pickling() -> None:
    import pickle

    fault = ServoFault("servo 4 (l_knee) reports overload", 4, p.ErrorBit.OVERLOAD)
    back = pickle.loads(pickle.dumps(fault))
    assert (str(back), back.servo_id, back.error, back.reason) == (str(fault), 4, 32, "servo error")
