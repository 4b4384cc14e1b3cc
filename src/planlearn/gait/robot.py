"""The simulated Cycloid-II-like biped: AX-12 position servos with a moving-speed limit, foot-pad sensors.

Joints are addressed by name; the gait domain's quantities (``theta(Hip.x, Left)``, ``Force(Left)`` ...)
map onto joints and sensors through the explicit registries :data:`QUANTITY_JOINTS` and
:data:`QUANTITY_SENSORS`. ``docs/biped.md`` documents the model's figures, sign conventions and sources.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from planlearn.gait.realism import Realism, RealismConfig, RealismSnapshot
from planlearn.gait.servos import AX12_MAX_SPEED, AX12_STALL_TORQUE, ax12_kp, configure_servos, ramp_tick, ramp_ticks
from planlearn.sim import Sim, Snapshot, load_model, require_names

MODELS = Path(__file__).resolve().parent / "models"
SCENE_XML = MODELS / "scene.xml"

SIDES = ("Left", "Right")
_PREFIX = {"Left": "l", "Right": "r"}
_JOINT_SUFFIXES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
JOINTS: tuple[str, ...] = tuple(f"{p}_{j}" for p in ("l", "r") for j in _JOINT_SUFFIXES)
CORNERS = ("fl", "fr", "bl", "br")  # front-left, front-right, back-left, back-right of each pad
PAD_SENSORS: dict[str, tuple[str, ...]] = {s: tuple(f"{_PREFIX[s]}_{c}" for c in CORNERS) for s in SIDES}

# A joint quantity is a signed set of joints: commanding value v sets joint j to sign_j * v, and reading it
# averages sign_j * q_j. The lateral hip angle "toward leg s" rolls both hips by +v and both ankles by -v
# (soles stay flat); toward the right leg is the same motion reversed, so theta(Hip.y, Right) =
# -theta(Hip.y, Left). Hip.z (yaw) is not in the paper's domain; it is bound so the yaws can be held.
_LATERAL = (("l_hip_roll", 1.0), ("r_hip_roll", 1.0), ("l_ankle_roll", -1.0), ("r_ankle_roll", -1.0))
QUANTITY_JOINTS: dict[str, tuple[tuple[str, float], ...]] = {
    "theta(Hip.y, Left)": _LATERAL,
    "theta(Hip.y, Right)": tuple((j, -s) for j, s in _LATERAL),
    "theta(Hip.x, Left)": (("l_hip_pitch", 1.0),),
    "theta(Knee.x, Left)": (("l_knee", 1.0),),
    "theta(Ankle.x, Left)": (("l_ankle_pitch", 1.0),),
    "theta(Hip.z, Left)": (("l_hip_yaw", 1.0),),
    "theta(Hip.x, Right)": (("r_hip_pitch", 1.0),),
    "theta(Knee.x, Right)": (("r_knee", 1.0),),
    "theta(Ankle.x, Right)": (("r_ankle_pitch", 1.0),),
    "theta(Hip.z, Right)": (("r_hip_yaw", 1.0),),
}
# Force(s) is the sum of the four corner sensors of pad s, in N.
QUANTITY_SENSORS: dict[str, tuple[str, ...]] = {f"Force({s})": PAD_SENSORS[s] for s in SIDES}


@dataclass(frozen=True)
class BipedConfig:
    """How to build and run one biped. The scales perturb the compiled model (robustness trials)."""

    scene_path: str = str(SCENE_XML)
    keyframe: str = "stand"  # "stand" (crouched) or "stand_straight"
    control_period: float = 0.01  # s, one tick: the PC-to-servo command rate over the tether
    timestep: float | None = None  # s, physics step; None keeps the scene's (5 ms)
    kp: float = ax12_kp(8)  # 36.6 N m/rad; the factory slope 32 (9.2 N m/rad) cannot hold one-leg stance
    max_torque: float = AX12_STALL_TORQUE  # N m
    max_speed: float = AX12_MAX_SPEED  # rad/s, ceiling for commanded moving speeds
    # Servo joint properties; None keeps the MJCF's (docs/biped.md derives those).
    armature: float | None = None  # kg m^2, reflected rotor inertia
    damping: float | None = None  # N m s/rad, back-EMF
    frictionloss: float | None = None  # N m, gear-train dry friction
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    settle_time: float = 0.5  # s held in the standing pose after reset, so trials start at rest
    fall_height: float = 0.12  # m: torso origin (hip height, 0.177 crouched) below this is a fall
    fall_tilt: float = 0.8  # rad: torso z axis further than this from vertical is a fall
    zero_force: float = 0.05  # N: a pad reading at or below this is "no contact"
    realism: RealismConfig = dataclasses.field(default_factory=RealismConfig)  # servo/sensor realism, push, tilt

    @classmethod
    def from_seed(cls, seed: int, mass_sd: float = 0.05, friction_sd: float = 0.05, **overrides: object) -> BipedConfig:
        """A config whose mass and friction scales are drawn N(1, sd) (clipped to [0.5, 1.5]) from ``seed``."""
        mass, friction = np.random.default_rng(seed).normal(1.0, [mass_sd, friction_sd])
        return cls(
            mass_scale=float(np.clip(mass, 0.5, 1.5)),
            friction_scale=float(np.clip(friction, 0.5, 1.5)),
            **overrides,  # type: ignore[arg-type]
        )


@dataclass(frozen=True, eq=False)
class BipedSnapshot:
    """Physics state plus the servo command state: restoring it replays a trial bit-exactly."""

    sim: Snapshot
    target: np.ndarray
    setpoint: np.ndarray
    speed: np.ndarray
    origin: tuple[float, float]
    realism: RealismSnapshot | None = None


class Biped:
    """One simulated robot. ``command`` sets servo goals and speeds, ``tick`` advances one control period."""

    def __init__(self, config: BipedConfig | None = None) -> None:
        self.config = config = config or BipedConfig()
        model = load_model(config.scene_path)
        if config.timestep is not None:
            model.opt.timestep = config.timestep
        self.sim = Sim(model)
        self.model, self.data = model, self.sim.data
        self._qadr = self.sim.joint_qpos_index(JOINTS)
        self._act = self.sim.actuator_index(JOINTS)
        self._jindex = {name: i for i, name in enumerate(JOINTS)}
        self._pad_adr = {s: self.sim.sensor_index(PAD_SENSORS[s]) for s in SIDES}
        self._feet = [self.sim.body_id(f"{_PREFIX[s]}_foot") for s in SIDES]
        self._torso = self.sim.body_id("torso")
        self._lo = model.actuator_ctrlrange[self._act, 0].copy()
        self._hi = model.actuator_ctrlrange[self._act, 1].copy()
        steps = config.control_period / model.opt.timestep
        self._substeps = round(steps)
        if self._substeps < 1 or abs(steps - self._substeps) > 1e-6:
            raise ValueError(
                f"control period {config.control_period} s is not a whole number of "
                f"{model.opt.timestep} s physics steps"
            )
        props = {f"dof_{f}": getattr(config, f) for f in ("armature", "damping", "frictionloss")}
        configure_servos(model, self._act, self.sim.joint_dof_index(JOINTS), config.kp, config.max_torque, props)
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self._nominal_friction = model.geom_friction.copy()
        (key,) = require_names(model, mujoco.mjtObj.mjOBJ_KEY, [config.keyframe])
        self._stand = model.key_qpos[key][self._qadr].copy()
        n = len(JOINTS)
        self._target, self._setpoint = self._stand.copy(), self._stand.copy()
        self._speed = np.full(n, config.max_speed)
        # the ramp's per-tick move and its negative (both set by _servos_changed), and its workspace
        self._step, self._neg_step, self._scratch = np.empty(n), np.empty(n), np.empty(n)
        self._servos_changed()
        # live views of what every control tick reads and writes (MjData's arrays never move)
        self._xpos, self._xmat, self._subtree_com = self.data.xpos, self.data.xmat, self.data.subtree_com
        self._ctrl = self.data.ctrl
        self._origin = (0.0, 0.0)  # COM x and feet-midpoint x at reset
        self._settled: Snapshot | None = None
        self.realism = (  # None unless an effect is on: the default path is exactly the plain servo model
            Realism(config.realism, model, self.data, self._qadr, self._act,
                    np.concatenate([self._pad_adr[s] for s in SIDES]), self._torso, config.kp, config.control_period)
            if config.realism.enabled else None
        )  # fmt: skip
        self._stream, self._trial = 0, 0  # the realism's trial k of stream s (reseed)
        self.perturb(config.mass_scale, config.friction_scale)
        self.reset()

    # ---- model set-up ---------------------------------------------------------------------------------
    def perturb(self, mass_scale: float = 1.0, friction_scale: float = 1.0) -> None:
        """Scale every body's mass (and inertia) and every geom's friction relative to the nominal model."""
        if not (mass_scale > 0 and friction_scale > 0):
            raise ValueError(f"scales must be positive, got mass {mass_scale}, friction {friction_scale}")
        self.model.body_mass[:] = self._nominal_mass * mass_scale
        self.model.body_inertia[:] = self._nominal_inertia * mass_scale
        self.model.geom_friction[:] = self._nominal_friction * friction_scale
        # subtree masses and other inertia-derived constants are compiled in: recompute them
        mujoco.mj_setConst(self.model, self.data)
        self.mass_scale, self.friction_scale = mass_scale, friction_scale
        self._settled = None  # the rest state depends on mass and friction

    @property
    def total_mass(self) -> float:
        return float(self.model.body_subtreemass[self._torso])

    @property
    def weight(self) -> float:
        return self.total_mass * float(-self.model.opt.gravity[2])

    # ---- episode --------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the standing keyframe, settled at rest with every servo holding it; time restarts at 0.

        The keyframe puts the soles exactly on the floor, so its first instants are a small drop whose
        force transient would trip a force-gated phase. The settled state is computed once per
        perturbation and then restored bit-exactly.
        """
        r = self.realism
        if self._settled is None:
            self.sim.reset(self.config.keyframe)
            self._hold_stand()
            if r is not None:
                r.begin_trial(self._stream, -1, self.total_mass)  # the nominal settling: no push, no tilt
            self.run(self.config.settle_time)
            self.data.time = 0.0
            self._settled = self.sim.snapshot()
        else:
            self.sim.restore(self._settled)
        self._hold_stand()
        if r is not None:
            self._trial += 1
            if r.begin_trial(self._stream, self._trial - 1, self.total_mass):  # a tilted floor: settle on it
                self.run(self.config.settle_time)
                self.data.time = 0.0
            r.start()
        self._origin = (self._com_x(), self._feet_x())

    def reseed(self, stream: int) -> None:
        """Start the realism's trial count again on ``stream`` (an attempt's seed): its next trial is trial 0."""
        self._stream, self._trial = stream, 0

    def _hold_stand(self) -> None:
        self._setpoint[:] = self._stand
        self._target[:] = self._stand
        self._speed[:] = self.config.max_speed
        self._servos_changed()
        self.data.ctrl[self._act] = self._stand

    def _servos_changed(self) -> None:
        # speeds were set: the ramp's per-tick move (computed here, not every tick)
        np.multiply(self._speed, self.config.control_period, out=self._step)
        np.negative(self._step, out=self._neg_step)

    def snapshot(self) -> BipedSnapshot:
        r = None if self.realism is None else self.realism.snapshot()
        return BipedSnapshot(
            self.sim.snapshot(), self._target.copy(), self._setpoint.copy(), self._speed.copy(), self._origin, r
        )

    def restore(self, snap: BipedSnapshot) -> None:
        self.sim.restore(snap.sim)
        self._target[:], self._setpoint[:], self._speed[:] = snap.target, snap.setpoint, snap.speed
        self._servos_changed()
        self._origin = snap.origin
        if self.realism is not None and snap.realism is not None:
            self.realism.restore(snap.realism)

    @property
    def time(self) -> float:
        return self.data.time  # a float already; read every control tick, so not through Sim.time

    # ---- commanding -----------------------------------------------------------------------------------
    def command(self, targets: Mapping[str, float], speeds: Mapping[str, float] | None = None) -> None:
        """Set servo goals (rad, by joint name, clipped to the joint range) and moving speeds (rad/s).

        A joint without a speed moves at the servo maximum; speeds are clipped to the maximum. Joints not
        named keep their goal and speed. Non-finite values and non-positive speeds are errors.
        """
        speeds = speeds or {}
        unknown = set(speeds) - set(targets)
        if unknown:
            raise KeyError(f"speeds given for joints without a target: {sorted(unknown)}")
        try:
            for name, value in targets.items():
                i = self._index(name)
                speed = float(speeds.get(name, self.config.max_speed))
                if not (math.isfinite(value) and math.isfinite(speed) and speed > 0):
                    raise ValueError(f"joint {name!r}: bad target {value!r} or speed {speed!r}")
                self._target[i] = min(max(float(value), self._lo[i]), self._hi[i])
                if self.realism is not None:  # the goal-position register's unit
                    self._target[i] = self.realism.goal(float(self._target[i]), self._lo[i], self._hi[i])
                self._speed[i] = min(speed, self.config.max_speed)
        finally:  # the joints set before a bad one keep their new speeds, as before
            self._servos_changed()

    def quantity_targets(self, values: Mapping[str, float]) -> dict[str, float]:
        """Joint goals that realise domain quantities; two quantities may not disagree on one joint."""
        out: dict[str, float] = {}
        for quantity, value in values.items():
            if quantity not in QUANTITY_JOINTS:
                raise KeyError(f"no joint binding for quantity {quantity!r}; known: {sorted(QUANTITY_JOINTS)}")
            for joint, sign in QUANTITY_JOINTS[quantity]:
                goal = sign * float(value)
                if joint in out and abs(out[joint] - goal) > 1e-12:
                    raise ValueError(f"quantities disagree on joint {joint!r}: {out[joint]} vs {goal}")
                out[joint] = goal
        return out

    def tick(self) -> None:
        """One control period: each setpoint moves toward its goal by at most speed * period, then the
        physics runs with the servos tracking the new setpoints (the AX-12's moving-speed register)."""
        ramp_tick(self._setpoint, self._target, self._neg_step, self._step, self._scratch)
        if self.realism is None:
            self._ctrl[self._act] = self._setpoint
            self.sim.step(self._substeps)
        else:
            self.realism.before_step(self._setpoint)
            self.sim.step(self._substeps)
            self.realism.after_step()

    def ramp_ticks(self, joints: tuple[str, ...]) -> int:
        """Ticks before the named setpoints can all have reached their goals: until then
        :meth:`setpoints_reached` (and so :meth:`at_targets`) is false for them."""
        idx = [self._index(j) for j in joints]
        return ramp_ticks(self._setpoint[idx], self._target[idx], self._step[idx])

    def run(self, seconds: float) -> None:
        for _ in range(max(1, round(seconds / self.config.control_period))):
            self.tick()

    # ---- reading state --------------------------------------------------------------------------------
    def _index(self, name: str) -> int:
        try:
            return self._jindex[name]
        except KeyError:
            raise KeyError(f"no servo joint {name!r}; known: {list(JOINTS)}") from None

    def _read(self) -> np.ndarray:
        """The servos' present positions as the controller reads them (the realism's read-back, if on)."""
        r = self.realism
        return self.data.qpos[self._qadr] if r is None or not r.config.reads else r.read

    def _pad(self, side: str) -> np.ndarray:
        adr, r = self._pad_adr[side], self.realism  # the realism's readings: the left pad's four, then the right's
        return self.data.sensordata[adr] if r is None or not r.config.sensors else r.pads[SIDES.index(side) * 4 :][:4]

    def joint_angles(self) -> dict[str, float]:
        return dict(zip(JOINTS, self._read().tolist(), strict=True))

    def joint_angle(self, name: str) -> float:
        return float(self._read()[self._index(name)])

    def targets(self) -> dict[str, float]:
        return dict(zip(JOINTS, self._target.tolist(), strict=True))

    def setpoints(self) -> dict[str, float]:
        return dict(zip(JOINTS, self._setpoint.tolist(), strict=True))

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

    def quantity(self, name: str) -> float:
        """A domain quantity's current value (joint quantities average their signed joints)."""
        if name in QUANTITY_SENSORS:
            return self.foot_force(name.removeprefix("Force(").removesuffix(")"))
        if name not in QUANTITY_JOINTS:
            raise KeyError(f"unknown quantity {name!r}")
        pairs = QUANTITY_JOINTS[name]
        return sum(sign * self.joint_angle(j) for j, sign in pairs) / len(pairs)

    def foot_force(self, side: str) -> float:
        return float(self._pad(side).sum())

    def foot_forces(self) -> tuple[float, float]:
        """(left, right) pad forces in N as the controller reads them, each the sum of its four corner sensors."""
        return float(self._pad("Left").sum()), float(self._pad("Right").sum())

    def corner_forces(self, side: str) -> dict[str, float]:
        return dict(zip(CORNERS, self._pad(side).tolist(), strict=True))

    def in_contact(self, side: str) -> bool:
        return self.foot_force(side) > self.config.zero_force

    def com(self) -> np.ndarray:
        """Whole-robot centre of mass, world frame, m."""
        return self.data.subtree_com[self._torso].copy()

    def _com_x(self) -> float:
        return self._subtree_com.item(self._torso, 0)

    def _feet_x(self) -> float:
        left, right = self._feet
        return (self._xpos.item(left, 0) + self._xpos.item(right, 0)) / 2  # what np.mean of the two gives

    def forward_distance(self) -> float:
        """x travel of the centre of mass since reset, m."""
        return self._com_x() - self._origin[0]

    def feet_distance(self) -> float:
        """x travel of the midpoint between the feet since reset, m (a fall barely moves it)."""
        return self._feet_x() - self._origin[1]

    def progress(self) -> float:
        """Distance walked, m: the smaller of COM travel and feet travel.

        Why both: falling forward carries the COM ~15 cm without a step, and a foot flung forward moves
        the feet's midpoint without the body; neither is walking. This is the score a trial should report.
        """
        return min(self._com_x() - self._origin[0], self._feet_x() - self._origin[1])  # the two distances

    def torso_height(self) -> float:
        return self._xpos.item(self._torso, 2)

    def torso_tilt(self) -> float:
        """Angle between the torso's z axis and the vertical, rad."""
        return math.acos(min(1.0, max(-1.0, self._xmat.item(self._torso, 8))))

    def fallen(self) -> bool:
        return self.torso_height() < self.config.fall_height or self.torso_tilt() > self.config.fall_tilt

    def failure(self) -> str | None:
        """Why the physics can no longer be trusted, or ``None``: the caller ends the trial."""
        return self.sim.failure()
