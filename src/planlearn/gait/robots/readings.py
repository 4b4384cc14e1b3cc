"""What a simulated robot reads: servo positions, foot forces, domain quantities, progress and falls.

:class:`RobotReadings` is the reading half of :class:`planlearn.gait.robots.robot.Robot` (which builds the model,
commands
the servos and sets every attribute declared here). The controller reads positions and foot forces as the robot's
sensors give them (the realism's read-back and pad readings, when on); progress, falls and the centre of mass are
the simulator's truth, the score of a trial and not a sensor.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from planlearn.gait.robots.config import RobotConfig
from planlearn.gait.robots.realism import Realism
from planlearn.gait.robots.spec import RobotSpec
from planlearn.sim import Sim


class RobotReadings:
    """The robot's state as the controller and the trial read it (the attributes are :class:`Robot`'s)."""

    spec: RobotSpec
    config: RobotConfig
    sim: Sim
    data: mujoco.MjData
    realism: Realism | None
    joints: tuple[str, ...]
    _jindex: dict[str, int]
    _qadr: np.ndarray
    _pad_adr: dict[str, np.ndarray]
    _pad_span: dict[str, tuple[int, int]]
    _forces: tuple[tuple[str, str], ...]  # (sensor quantity, foot) per foot
    _feet: list[int]
    _torso: int
    _target: np.ndarray
    _setpoint: np.ndarray
    _xpos: np.ndarray
    _xmat: np.ndarray
    _subtree_com: np.ndarray
    _origin: tuple[float, float]
    _fall_height: float
    _fall_tilt: float
    _how: str

    def _index(self, name: str) -> int:
        try:
            return self._jindex[name]
        except KeyError:
            raise KeyError(f"no servo joint {name!r}; known: {list(self.joints)}") from None

    def _read(self) -> np.ndarray:
        """The servos' present positions as the controller reads them (the realism's read-back, if on)."""
        r = self.realism
        return self.data.qpos[self._qadr] if r is None or not r.config.reads else r.read

    def _pad(self, foot: str) -> np.ndarray:
        adr, r = self._pad_adr[foot], self.realism  # the realism's readings: every foot's sensors, foot by foot
        if r is None or not r.config.sensors:
            return self.data.sensordata[adr]
        start, stop = self._pad_span[foot]
        return r.pads[start:stop]

    def joint_angles(self) -> dict[str, float]:
        return dict(zip(self.joints, self._read().tolist(), strict=True))

    def joint_angle(self, name: str) -> float:
        return float(self._read()[self._index(name)])

    def targets(self) -> dict[str, float]:
        return dict(zip(self.joints, self._target.tolist(), strict=True))

    def setpoints(self) -> dict[str, float]:
        return dict(zip(self.joints, self._setpoint.tolist(), strict=True))

    def setpoints_reached(self, joints: tuple[str, ...] | None = None) -> bool:
        """Every (named) setpoint has finished ramping to its goal."""
        idx = slice(None) if joints is None else [self._index(j) for j in joints]
        return bool(np.all(self._setpoint[idx] == self._target[idx]))

    def at_targets(self, tol: float = 0.05, joints: tuple[str, ...] | None = None) -> bool:
        """Setpoints have reached their goals and the measured angles are within ``tol`` rad of them.

        Loaded joints rest a little off their goal (a P servo needs an error to make torque: up to
        ~0.03 rad under one-leg stance at the default gain), so a tight ``tol`` may never be met.
        """
        idx = slice(None) if joints is None else [self._index(j) for j in joints]
        err = np.abs(self._read()[idx] - self._target[idx])
        return self.setpoints_reached(joints) and bool(np.all(err <= tol))

    def binds(self, quantity: str) -> bool:
        """Does the robot's binding realise this joint quantity?"""
        return quantity in self.spec.quantity_joints

    def quantity(self, name: str) -> float:
        """A domain quantity's current value (joint quantities average their signed joints)."""
        for force, foot in self._forces:
            if name == force:
                return self.foot_force(foot)
        if name not in self.spec.quantity_joints:
            raise KeyError(f"unknown quantity {name!r}")
        pairs = self.spec.quantity_joints[name]
        return sum(sign * self.joint_angle(j) for j, sign in pairs) / len(pairs)

    def foot_force(self, foot: str) -> float:
        return float(self._pad(foot).sum())

    def foot_forces(self) -> tuple[float, ...]:
        """Each foot's force in N as the controller reads it (the sum of its sensors), in the description's order:
        (left, right) for the biped."""
        return tuple(float(self._pad(foot).sum()) for _, foot in self._forces)

    def sensor_values(self) -> dict[str, float]:
        """The domain's sensor quantities as read now: ``{"Force(Left)": N, ...}``."""
        return {force: float(self._pad(foot).sum()) for force, foot in self._forces}

    def corner_forces(self, foot: str) -> dict[str, float]:
        """A foot's sensors by their labels (the biped's pad corners fl, fr, bl, br), N."""
        return dict(zip(self.spec.foot(foot).labels, self._pad(foot).tolist(), strict=True))

    def in_contact(self, foot: str) -> bool:
        return self.foot_force(foot) > self.config.zero_force_n

    def com(self) -> np.ndarray:
        """Whole-robot centre of mass, world frame, m."""
        return self.data.subtree_com[self._torso].copy()

    def _com_x(self) -> float:
        return self._subtree_com.item(self._torso, 0)

    def _feet_x(self) -> float:
        if len(self._feet) == 2:
            left, right = self._feet
            return (self._xpos.item(left, 0) + self._xpos.item(right, 0)) / 2  # what np.mean of the two gives
        return sum(self._xpos.item(i, 0) for i in self._feet) / len(self._feet)

    def forward_distance(self) -> float:
        """x travel of the centre of mass since reset, m."""
        return self._com_x() - self._origin[0]

    def feet_distance(self) -> float:
        """x travel of the feet's mean position since reset, m (a fall barely moves it)."""
        return self._feet_x() - self._origin[1]

    def progress(self) -> float:
        """Distance walked, m, as the description measures it; by default the smaller of COM and feet travel.

        Why both: falling forward carries the COM ~15 cm without a step, and a foot flung forward moves
        the feet's midpoint without the body; neither is walking. This is the score a trial should report.
        """
        how = self._how
        if how == "com":
            return self._com_x() - self._origin[0]
        if how == "feet":
            return self._feet_x() - self._origin[1]
        return min(self._com_x() - self._origin[0], self._feet_x() - self._origin[1])  # the two distances

    def torso_height(self) -> float:
        return self._xpos.item(self._torso, 2)

    def torso_tilt(self) -> float:
        """Angle between the torso's z axis and the vertical, rad."""
        return math.acos(min(1.0, max(-1.0, self._xmat.item(self._torso, 8))))

    def fallen(self) -> bool:
        return self.torso_height() < self._fall_height or self.torso_tilt() > self._fall_tilt

    def failure(self) -> str | None:
        """Why the physics can no longer be trusted, or ``None``: the caller ends the trial."""
        return self.sim.failure()
