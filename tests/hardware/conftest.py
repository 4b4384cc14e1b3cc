"""The hardware tests' robot: the shipped example robot file on the emulated bus, with the first-order servo model
(no physics: fast) unless a test asks for the biped."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path

import pytest

from planlearn.hardware.dynamixel import DynamixelRobot, open_robot
from planlearn.hardware.emulator import EmulatedBus
from planlearn.hardware.robot_file import RobotFile, load_robot_file

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "cycloid-emulated.toml"


@pytest.fixture(scope="session")
def example_text() -> str:
    return EXAMPLE.read_text(encoding="utf-8")


@pytest.fixture(scope="session")
def robot_file() -> RobotFile:
    rf = load_robot_file(EXAMPLE)
    return dataclasses.replace(rf, emulator=dataclasses.replace(rf.emulator, model="first-order", time_constant_s=0.01))


@pytest.fixture
def robot(robot_file: RobotFile) -> Iterator[DynamixelRobot]:
    """A connected robot over the emulated bus (``robot.emulator``), closed (torque off) afterwards."""
    r = open_robot(robot_file)
    try:
        yield r
    finally:
        r.close()


@pytest.fixture
def bus(robot: DynamixelRobot) -> EmulatedBus:
    assert robot.emulator is not None
    return robot.emulator
