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

    robot: RobotSpec = dataclasses.field(default_factory=_default_robot)
    """The robot's description (the cycloid biped by default)."""
    scene: str | None = None
    """Another MJCF scene with the robot in it (a test's floating scene); None: the description's."""
    keyframe: str | None = None
    """The standing keyframe; None: the description's (``stand`` for the cycloid)."""
    control_period: float = 0.01
    """One tick (seconds): the PC-to-servo command rate over the tether."""
    timestep: float | None = None
    """The physics step (seconds); None keeps the scene's (5 ms)."""
    kp: float | None = None
    """The servos' P gain (N m/rad); None: the AX-12 gain of the description's compliance slope (cycloid: 8)."""
    max_torque: float = AX12_STALL_TORQUE
    """The servos' torque limit (N m), the AX-12's stall torque."""
    max_speed: float = AX12_MAX_SPEED
    """The ceiling on commanded moving speeds (rad/s)."""
    armature: float | None = None
    """The servo joints' reflected rotor inertia (kg m²); None keeps the MJCF's (docs/biped.md derives it)."""
    damping: float | None = None
    """The servo joints' damping, back-EMF (N m s/rad); None keeps the MJCF's."""
    frictionloss: float | None = None
    """The servo joints' gear-train dry friction (N m); None keeps the MJCF's."""
    mass_scale: float = 1.0
    """Every body's mass (and inertia) × this, a perturbation for robustness trials."""
    friction_scale: float = 1.0
    """Every geom's friction × this, a perturbation for robustness trials."""
    settle_time: float = 0.5
    """Held in the standing pose after a reset, so trials start at rest (seconds)."""
    fall_height: float | None = None
    """A fall: the torso origin below this (metres); None: the description's (cycloid: 0.12)."""
    fall_tilt: float | None = None
    """A fall: the torso's z axis further than this from vertical (radians); None: the description's (cycloid:
    0.8)."""
    zero_force: float | None = None
    """No contact: a foot reading at or below this (newtons); None: the description's (cycloid: 0.05)."""
    realism: RealismConfig = dataclasses.field(default_factory=RealismConfig)
    """Servo and sensor realism, pushes and tilt (off by default)."""

    @property
    def scene_path(self) -> str:
        """The MJCF scene the robot is simulated in."""
        return self.robot.scene if self.scene is None else self.scene

    @property
    def stand_key(self) -> str:
        """The standing keyframe in force: ``keyframe`` or the description's."""
        return self.robot.keyframe if self.keyframe is None else self.keyframe

    @property
    def gain(self) -> float:
        """The servos' P gain, N m/rad."""
        return ax12_kp(self.robot.compliance_slope) if self.kp is None else self.kp

    @property
    def fall_height_m(self) -> float:
        """The fall height in force (metres): ``fall_height`` or the description's."""
        return self.robot.fall_height_m if self.fall_height is None else self.fall_height

    @property
    def fall_tilt_rad(self) -> float:
        """The fall tilt in force (radians): ``fall_tilt`` or the description's."""
        return self.robot.fall_tilt_rad if self.fall_tilt is None else self.fall_tilt

    @property
    def zero_force_n(self) -> float:
        """The no-contact force in force (newtons): ``zero_force`` or the description's."""
        return self.robot.zero_force_n if self.zero_force is None else self.zero_force

    @classmethod
    def from_seed(cls, seed: int, mass_sd: float = 0.05, friction_sd: float = 0.05, **overrides: object) -> RobotConfig:
        """A config with mass and friction scales drawn from N(1, sd), clipped to [0.5, 1.5].

        Args:
            seed: seeds the draw: the same seed gives the same robot.
            mass_sd: the mass scale's standard deviation.
            friction_sd: the friction scale's standard deviation.
            **overrides: other fields of the config.

        Returns:
            The config.
        """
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
