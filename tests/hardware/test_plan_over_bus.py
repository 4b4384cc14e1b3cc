"""The plan controller drives the Dynamixel robot as it drives the simulated biped: over the SDK and the emulated bus
whose servos follow the MuJoCo biped, the reference gait's first two seconds are the simulator's, action for action.
(The controller is typed on the robot interface, so both are a ``PlanController`` without a cast.)"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import pytest

from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.learning.controller import PlanController
from planlearn.gait.robots.robot import Biped
from planlearn.hardware import protocol as p
from planlearn.hardware.dynamixel import DynamixelRobot, open_robot
from planlearn.hardware.faults import TORQUE_OFF, ServoFault
from planlearn.hardware.robot_file import RobotFile


@pytest.fixture
def biped_robot(robot_file: RobotFile) -> Iterator[DynamixelRobot]:
    r = open_robot(dataclasses.replace(robot_file, emulator=dataclasses.replace(robot_file.emulator, model="biped")))
    try:
        yield r
    finally:
        r.close()


def test_the_reference_gait_over_the_bus_is_the_simulators(gait_problem, biped_robot: DynamixelRobot) -> None:
    plan, constraints = gait_problem.plan, gait_problem.constraints
    assignment = constraints.space.to_assignment(reference_point(constraints.space.free))
    sim = PlanController(Biped(), plan, constraints, time_limit_s=2.0)
    bus = PlanController(biped_robot, plan, constraints, time_limit_s=2.0)
    sim_outcome, bus_outcome = sim.run(assignment), bus.run(assignment)
    assert [(label, round(t, 2)) for label, t, *_ in bus.log] == [(label, round(t, 2)) for label, t, *_ in sim.log]
    assert bus_outcome.reason == sim_outcome.reason == "time limit"
    assert bus_outcome.distance_m == pytest.approx(sim_outcome.distance_m, abs=0.005)  # goals in 0.29° units


def test_an_overload_mid_trial_ends_it_with_torque_off(gait_problem, biped_robot: DynamixelRobot, monkeypatch) -> None:
    plan, constraints = gait_problem.plan, gait_problem.constraints
    assignment = constraints.space.to_assignment(reference_point(constraints.space.free))
    assert biped_robot.emulator is not None
    emulator, tick = biped_robot.emulator, biped_robot.tick
    ticks = {"n": 0}

    def tick_then_overload() -> None:
        ticks["n"] += 1
        if ticks["n"] == 40:
            emulator.set_error(10, p.ErrorBit.OVERLOAD)
        tick()

    monkeypatch.setattr(biped_robot, "tick", tick_then_overload)
    with pytest.raises(ServoFault, match=f"servo 10 \\(r_knee\\) reports overload; {TORQUE_OFF}"):
        PlanController(biped_robot, plan, constraints, time_limit_s=2.0).run(assignment)
    biped_robot.bus.read(100, p.MODEL_NUMBER, 2)  # after the broadcast torque-off, in order
    assert not any(emulator.torque_enabled().values())
