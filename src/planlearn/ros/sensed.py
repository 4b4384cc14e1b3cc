"""A rover known only from what it senses: the controllers' view of a robot that is not simulated here.

A planlearn controller reads a :class:`~planlearn.terrain.world.rover.Rover`: its pose, attitude, range frames and,
for the envisaging rover, its whole state (to start its model's search from). :class:`SensedRover` is that rover for
a robot elsewhere — a real one, or the simulator behind ROS topics. Each decision it is told what the robot sensed
(:class:`Sensed`: odometry, wheel joints, a range frame, all at one time) and puts its own MuJoCo copy of the rover
in that state, so every reading a controller takes — the tracked pose, the attitude, the chassis pose a map is
built with — is computed as the simulator computes it. Its frames are the ones it was given, whatever imager a
controller asks for: the robot's camera is the camera.

It never drives: ``apply`` raises. The run's bookkeeping (actions, progress, stuck, flipped, left the field) is
kept from the sensed states, one per decision, by the same rules as a simulated run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from planlearn.terrain.world.actions import WHEEL_JOINTS
from planlearn.terrain.world.outcomes import Outcome, Status
from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.sensors import RangeImage, RangeImagerConfig, axis_quat, imager_mount, mul_quat
from planlearn.terrain.world.stepfield import StepField

_S = mujoco.mjtState
SIM_STATE = int(_S.mjSTATE_TIME | _S.mjSTATE_QPOS | _S.mjSTATE_QVEL | _S.mjSTATE_ACT | _S.mjSTATE_WARMSTART
                | _S.mjSTATE_CTRL)  # fmt: skip
"""The parts of a simulated rover's MuJoCo state a lockstep run carries: the rover's own (its field adds none)."""


def sim_state_of(rover: Rover) -> np.ndarray:
    """A simulated rover's ``SIM_STATE`` (for :attr:`Sensed.sim_state`)."""
    out = np.empty(mujoco.mj_stateSize(rover.sim.model, SIM_STATE))
    mujoco.mj_getState(rover.sim.model, rover.sim.data, out, SIM_STATE)
    return out


@dataclass(frozen=True)
class Sensed:
    """What the robot sensed at one time, in the field's frame (REP 103/105: ``odom`` → ``base_link``).

    Attributes:
        stamp_s: when (seconds on the robot's clock; sim time in simulation); the run's time counts from the first.
        position_m: the chassis origin (x along the field from row 0's near edge, y across from its centre line, z
            up).
        orientation_wxyz: the chassis orientation, a unit quaternion (w, x, y, z).
        linear_mps: the chassis velocity in its own frame (m/s).
        angular_radps: the chassis angular velocity in its own frame (rad/s).
        frame: the range imager's frame, its points in the chassis frame.
        wheel_angle_rad: wheel joint angles by joint name (missing wheels: left as they are).
        wheel_speed_radps: wheel joint speeds by joint name (missing wheels: at rest).
        sim_state: see below.
    """

    stamp_s: float
    position_m: tuple[float, float, float]
    orientation_wxyz: tuple[float, float, float, float]
    linear_mps: tuple[float, float, float]
    angular_radps: tuple[float, float, float]
    frame: RangeImage
    wheel_angle_rad: Mapping[str, float] = field(default_factory=dict)
    wheel_speed_radps: Mapping[str, float] = field(default_factory=dict)
    sim_state: np.ndarray | None = None
    """The simulator's own physics state (``SIM_STATE``), which a lockstep run in simulation may carry so that its
    decisions equal a run in one process bit for bit; a robot has none."""


def in_field(sensed: Sensed, x_m: float, y_m: float, yaw_rad: float) -> Sensed:
    """Readings whose pose is in another frame (a robot's ``odom``, whose origin is where it was switched on) moved
    into the field's: that frame's origin is at ``(x_m, y_m)`` of the field, turned by ``yaw_rad``. The velocities
    are the chassis' own and do not change.

    Args:
        sensed: the readings, the pose in the robot's frame.
        x_m: where the robot's frame's origin is along the field (metres).
        y_m: across it (metres).
        yaw_rad: how its x axis is turned from the field's (radians, positive left).

    Returns:
        The readings, the pose in the field's frame.
    """
    if (x_m, y_m, yaw_rad) == (0.0, 0.0, 0.0):
        return sensed
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    px, py, pz = sensed.position_m
    q = mul_quat(axis_quat((0, 0, 1), yaw_rad), np.array(sensed.orientation_wxyz))
    return replace(sensed, position_m=(x_m + c * px - s * py, y_m + s * px + c * py, pz), orientation_wxyz=_four(q))


def sensed_from(rover: Rover, frame: RangeImage) -> Sensed:
    """What a simulated rover's sensors give now (the simulator's side of the topics).

    Args:
        rover: the simulated rover.
        frame: its imager's frame now.

    Returns:
        The readings: the chassis pose and velocity from its free joint, the wheels from their joints."""
    data, q = rover.sim.data, rover.root_qpos_address
    v = int(rover.sim.joint_dof_index(["root"])[0])
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, data.qpos[q + 3 : q + 7])
    linear_body = rot.reshape(3, 3).T @ data.qvel[v : v + 3]  # a free joint's linear velocity is in the world frame
    wheels = rover.sim.joint_qpos_index(WHEEL_JOINTS)
    speeds = rover.sim.joint_dof_index(WHEEL_JOINTS)
    return Sensed(
        stamp_s=rover.sim.time,
        position_m=_three(data.qpos[q : q + 3]),
        orientation_wxyz=_four(data.qpos[q + 3 : q + 7]),
        linear_mps=_three(linear_body),
        angular_radps=_three(data.qvel[v + 3 : v + 6]),
        frame=frame,
        wheel_angle_rad={n: float(data.qpos[i]) for n, i in zip(WHEEL_JOINTS, wheels, strict=True)},
        wheel_speed_radps={n: float(data.qvel[i]) for n, i in zip(WHEEL_JOINTS, speeds, strict=True)},
    )


def _three(values: np.ndarray) -> tuple[float, float, float]:
    return float(values[0]), float(values[1]), float(values[2])


def _four(values: np.ndarray) -> tuple[float, float, float, float]:
    return float(values[0]), float(values[1]), float(values[2]), float(values[3])


class SensedRover(Rover):
    """A rover whose state is what it sensed; see the module's docstring.

    Args:
        field: the field it drives on: the footprint (rows, columns, post width) is all the envisaging rover and the
            tree read; the instructor plans on its heights, so give it the real field.
        config: the rover's timing and limits (the same as the robot's, for the same outcomes).

    Examples:
        >>> import numpy as np
        >>> rover = SensedRover(StepField(np.zeros((4, 4))))
        >>> rover.observe().status.value
        'running'
    """

    simulates = False  # its state is the robot's: a planner searches a twin of it

    def __init__(self, field: StepField, config: RoverConfig | None = None) -> None:
        super().__init__(field, config or RoverConfig())
        self._frame: RangeImage | None = None
        self._t0_s: float | None = None  # the first reading's stamp
        self._sensed_once = False
        self._free_dof = int(self.sim.joint_dof_index(["root"])[0])
        self._wheel_qpos = dict(zip(WHEEL_JOINTS, self.sim.joint_qpos_index(WHEEL_JOINTS).tolist(), strict=True))
        self._wheel_qvel = dict(zip(WHEEL_JOINTS, self.sim.joint_dof_index(WHEEL_JOINTS).tolist(), strict=True))

    def sense(self, sensed: Sensed) -> Outcome:
        """Take the robot's state: every reading from now is computed from it. Every call after the first counts
        an action ended (its progress, the stuck and time limits, the run's end).

        Args:
            sensed: what the robot sensed.

        Returns:
            The run's outcome as the sensed state shows it.

        Raises:
            ValueError: a non-finite reading, an orientation that is not a unit quaternion, or a simulator state
                of another rover (nothing is taken then)."""
        quat = self._checked(sensed)
        data, q, v = self.sim.data, self.root_qpos_address, self._free_dof
        data.qpos[q : q + 3] = sensed.position_m
        data.qpos[q + 3 : q + 7] = quat
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        data.qvel[v : v + 3] = rot.reshape(3, 3) @ np.array(sensed.linear_mps)
        data.qvel[v + 3 : v + 6] = sensed.angular_radps
        for name, angle in sensed.wheel_angle_rad.items():
            if name in self._wheel_qpos:  # a robot's JointState may name joints beside the wheels
                data.qpos[self._wheel_qpos[name]] = angle
        for name in WHEEL_JOINTS:
            data.qvel[self._wheel_qvel[name]] = sensed.wheel_speed_radps.get(name, 0.0)
        data.qacc_warmstart[:] = 0.0  # a robot has no solver state to carry
        if self._t0_s is None:  # the run's clock starts at its first reading, as a simulated run's does at 0
            self._t0_s = sensed.stamp_s
        data.time = sensed.stamp_s - self._t0_s
        if sensed.sim_state is not None:
            mujoco.mj_setState(self.sim.model, data, np.array(sensed.sim_state, dtype=np.float64), SIM_STATE)
        mujoco.mj_forward(self.sim.model, data)
        self._frame = sensed.frame
        if not self._sensed_once:  # the run starts here: nothing driven yet
            self._sensed_once = True
            return self.restart_here()
        if self.done:  # a run over stays over, as a simulated one does
            return self.observe()
        status, detail = self._check_within_action()
        return self._account(status, detail)

    def _checked(self, sensed: Sensed) -> np.ndarray:
        """The reading's orientation, once every value is checked: a refused reading leaves the state as it was."""
        wheels = (*sensed.wheel_angle_rad.values(), *sensed.wheel_speed_radps.values())
        values = (sensed.stamp_s, *sensed.position_m, *sensed.orientation_wxyz, *sensed.linear_mps,
                  *sensed.angular_radps, *wheels)  # fmt: skip
        if not all(np.isfinite(values)):
            raise ValueError("a sensed state has a non-finite value")
        quat = np.array(sensed.orientation_wxyz)
        if abs(float(np.linalg.norm(quat)) - 1.0) > 1e-6:
            raise ValueError(f"a sensed orientation is a unit quaternion, got norm {np.linalg.norm(quat):.6f}")
        size = mujoco.mj_stateSize(self.sim.model, SIM_STATE)
        if sensed.sim_state is not None and sensed.sim_state.shape != (size,):
            raise ValueError(f"a simulator state has {sensed.sim_state.size} values, this rover's has {size}")
        return quat

    def frame(self, imager: RangeImagerConfig, rng: np.random.Generator | None = None) -> RangeImage:
        """The frame last sensed (the robot's own camera, whatever imager is asked for).

        Args:
            imager: the imager a controller senses with: only its mount (``site``) is read, the rays' origin for a
                frame that came without one; the robot's camera is the one there is.
            rng: not used (the camera's noise is its own).

        Returns:
            The frame of the last :meth:`sense`.

        Raises:
            RuntimeError: nothing sensed yet."""
        del rng
        if self._frame is None:
            raise RuntimeError("the sensed rover has no frame yet: sense() first")
        if self._frame.origin_m is not None:
            return self._frame
        origin, _ = imager_mount(self.sim, imager.site)  # the rays' origin: the mount on this rover's model
        f = self._frame
        return RangeImage(f.range_m, f.points_m, f.valid, origin)

    def apply(self, action: int | str) -> Outcome:
        """Refused: the robot drives itself; tell this rover what it sensed instead.

        Args:
            action: the action asked for.

        Returns:
            Nothing: it always raises.

        Raises:
            RuntimeError: always."""
        raise RuntimeError(f"a sensed rover does not drive (asked for {action!r}): send the action to the robot")

    @property
    def status(self) -> Status:
        """The run's status as the sensed states show it."""
        return self.observe().status
