"""How to build and run one simulated robot (:class:`RobotConfig`), and the snapshot that replays it.

The robot itself (MJCF, joints, binding, feet, fall limits) is its description (:class:`RobotSpec`, from
:mod:`planlearn.gait.robots.registry`); the config adds the run's settings and perturbations. The robot-specific fields
(``scene``, ``keyframe``, ``kp``, the fall limits, ``zero_force``) are overrides: ``None`` takes the description's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from planlearn.gait.robots.realism import RealismConfig, RealismSnapshot
from planlearn.gait.robots.registry import DEFAULT_ROBOT, robot_spec
from planlearn.gait.robots.servos import AX12_MAX_SPEED, AX12_STALL_TORQUE, ax12_kp
from planlearn.gait.robots.spec import RobotSpec
from planlearn.sim import Snapshot


def _default_robot() -> RobotSpec:
    return robot_spec(DEFAULT_ROBOT)


@dataclass(frozen=True)
class RobotConfig:
    """How to build and run one robot. The scales perturb the compiled model (robustness trials)."""

    robot: RobotSpec = dataclasses.field(default_factory=_default_robot)  # the cycloid biped by default
    scene: str | None = None  # another MJCF scene with the robot in it (a test's floating scene); None: its own
    keyframe: str | None = None  # None: the description's standing keyframe ("stand" for the cycloid)
    control_period: float = 0.01  # s, one tick: the PC-to-servo command rate over the tether
    timestep: float | None = None  # s, physics step; None keeps the scene's (5 ms)
    kp: float | None = None  # N m/rad; None: the AX-12 gain of the description's compliance slope (cycloid: 8)
    max_torque: float = AX12_STALL_TORQUE  # N m
    max_speed: float = AX12_MAX_SPEED  # rad/s, ceiling for commanded moving speeds
    # Servo joint properties; None keeps the MJCF's (docs/biped.md derives those).
    armature: float | None = None  # kg m^2, reflected rotor inertia
    damping: float | None = None  # N m s/rad, back-EMF
    frictionloss: float | None = None  # N m, gear-train dry friction
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    settle_time: float = 0.5  # s held in the standing pose after reset, so trials start at rest
    fall_height: float | None = None  # m: torso origin below this is a fall (cycloid: 0.12)
    fall_tilt: float | None = None  # rad: torso z axis further than this from vertical is a fall (cycloid: 0.8)
    zero_force: float | None = None  # N: a foot reading at or below this is "no contact" (cycloid: 0.05)
    realism: RealismConfig = dataclasses.field(default_factory=RealismConfig)  # servo/sensor realism, push, tilt

    @property
    def scene_path(self) -> str:
        """The MJCF scene the robot is simulated in."""
        return self.robot.scene if self.scene is None else self.scene

    @property
    def stand_key(self) -> str:
        return self.robot.keyframe if self.keyframe is None else self.keyframe

    @property
    def gain(self) -> float:
        """The servos' P gain, N m/rad."""
        return ax12_kp(self.robot.compliance_slope) if self.kp is None else self.kp

    @property
    def fall_height_m(self) -> float:
        return self.robot.fall_height_m if self.fall_height is None else self.fall_height

    @property
    def fall_tilt_rad(self) -> float:
        return self.robot.fall_tilt_rad if self.fall_tilt is None else self.fall_tilt

    @property
    def zero_force_n(self) -> float:
        return self.robot.zero_force_n if self.zero_force is None else self.zero_force

    @classmethod
    def from_seed(cls, seed: int, mass_sd: float = 0.05, friction_sd: float = 0.05, **overrides: object) -> RobotConfig:
        """A config whose mass and friction scales are drawn N(1, sd) (clipped to [0.5, 1.5]) from ``seed``."""
        mass, friction = np.random.default_rng(seed).normal(1.0, [mass_sd, friction_sd])
        return cls(
            mass_scale=float(np.clip(mass, 0.5, 1.5)),
            friction_scale=float(np.clip(friction, 0.5, 1.5)),
            **overrides,  # type: ignore[arg-type]
        )


@dataclass(frozen=True, eq=False)
class RobotSnapshot:
    """Physics state plus the servo command state: restoring it replays a trial bit-exactly."""

    sim: Snapshot
    target: np.ndarray
    setpoint: np.ndarray
    speed: np.ndarray
    origin: tuple[float, float]
    realism: RealismSnapshot | None = None
