"""The AX-12 servo model: its figures, its gain, MuJoCo actuators as such servos, and its moving-speed ramp.

Each control tick a servo's setpoint moves toward its goal by at most ``step = speed * period``:
``setpoint += clip(goal - setpoint, -step, step)``. :func:`ramp_tick` is that rule, in place and cheap (it
runs between physics steps); :func:`ramp_ticks` bounds how soon a ramp can finish, so a controller waiting
for one need not test for it every tick.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import mujoco
import numpy as np

from planlearn.gait.robots.realism import AX12_UNIT

# Dynamixel AX-12 at 12 V (Robotis e-manual): stall torque 1.5 N m, no-load speed 59 rpm.
AX12_STALL_TORQUE = 1.5
AX12_MAX_SPEED = 59.0 * 2.0 * math.pi / 60.0  # 6.18 rad/s


def ax12_kp(compliance_slope: int) -> float:
    """P gain (N m/rad) of an AX-12 whose torque reaches stall over ``compliance_slope`` position units."""
    return AX12_STALL_TORQUE / (compliance_slope * AX12_UNIT)


def configure_servos(
    model: mujoco.MjModel,
    actuators: np.ndarray,
    dofs: np.ndarray,
    kp: float,
    max_torque: float,
    dof_properties: Mapping[str, float | None],
) -> None:
    """Make the position actuators P servos clamped at ``max_torque``; each joint property given (a model
    field such as ``dof_damping``, not ``None``) replaces the MJCF's on ``dofs``."""
    # A position actuator's force is kp * (ctrl - q): gain (kp), bias (0, -kp, 0).
    model.actuator_gainprm[actuators, 0] = kp
    model.actuator_biasprm[actuators, 1] = -kp
    model.actuator_forcerange[actuators] = (-max_torque, max_torque)
    for field, value in dof_properties.items():
        if value is not None:
            getattr(model, field)[dofs] = value


def ramp_tick(setpoint: np.ndarray, target: np.ndarray, lo: np.ndarray, hi: np.ndarray, scratch: np.ndarray) -> None:
    """One tick of the rule, in place, with ``lo = -step`` and ``hi = step``. maximum-then-minimum is
    ``np.clip``'s arithmetic (the values are finite: goals and speeds are validated) without its wrapper's
    cost, and the preallocated arrays save allocations: this runs between physics steps."""
    np.subtract(target, setpoint, out=scratch)
    np.maximum(scratch, lo, out=scratch)
    np.minimum(scratch, hi, out=scratch)
    np.add(setpoint, scratch, out=setpoint)


def ramp_ticks(setpoint: np.ndarray, target: np.ndarray, step: np.ndarray) -> int:
    """A lower bound on the ticks before all these setpoints can equal their goals (the farthest decides).

    The ramp never overshoots, so a tick moves a setpoint by at most ``step`` plus the rounding of one
    addition, half an ulp of the largest magnitude on the way; ``slack`` (4 ulps) covers that, and one tick
    less covers the rounding of this estimate itself. Bit-exact users rely on it never being too large.
    """
    if not len(setpoint):
        return 0
    slack = 4.0 * np.spacing(np.maximum(np.abs(setpoint), np.abs(target)))
    return max(0, int(np.max(np.abs(target - setpoint) / (step + slack))) - 1)
