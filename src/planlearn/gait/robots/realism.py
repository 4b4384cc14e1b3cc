"""Servo and sensor realism for the simulated biped: off by default, seeded, per trial.

AX-12 position servos: goals rounded to the goal-position register's unit, a present-position read-back with
noise and the same unit, the compliance margin (a deadband: no torque while the measured error is within it)
and gear backlash (a dead-zone spring: the output moves freely within ±half the free play of the command).
Foot pads: per-reading noise, a per-trial gain drift and the sensor's actuation threshold. Disturbances: one
horizontal push on the torso at a random time of each trial, and a random floor incline per trial (gravity
tilted, which is the same physics as a tilted plane floor). ``docs/biped.md`` gives each magnitude's source.

:class:`Realism` is the per-robot state that :class:`planlearn.gait.robots.robot.Biped` calls from its control tick;
with :class:`RealismConfig`'s defaults the biped never builds one, so its default path is unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from planlearn.config import check_knobs, knob

AX12_UNIT = math.radians(300.0 / 1023.0)  # one AX-12 position unit (goal and present position), 0.293 deg


@dataclass(frozen=True)
class RealismConfig:
    """Each realism effect and its magnitude; 0 turns it off. ``AX12_REALISM`` is the documented set. The ceilings
    of the ranges are where a value stops being a worn servo and becomes a unit mistake."""

    goal_step_rad: float = knob(0.0, low=0.0, high=0.1)
    """Servo goals are rounded to multiples of this (the AX-12's goal-position unit, 0.293°), radians; 0: off."""
    read_step_rad: float = knob(0.0, low=0.0, high=0.1)
    """The unit of the servo position the controller reads back, radians."""
    read_noise_sd_rad: float = knob(0.0, low=0.0, high=0.1)
    """Gaussian noise on the position read back (before it is rounded), radians."""
    deadband_rad: float = knob(0.0, low=0.0, high=0.2)
    """Compliance margin: no torque while the error between goal and read-back is within it, radians."""
    backlash_rad: float = knob(0.0, low=0.0, high=0.2)
    """Total gear free play: the output moves freely within ±half of it, radians."""
    force_noise_frac: float = knob(0.0, low=0.0, high=1.0)
    """Each foot-pad reading's Gaussian noise, as a fraction of the reading."""
    force_drift_sd: float = knob(0.0, low=0.0, high=1.0)
    """Each pad sensor's gain error per trial: × N(1, this)."""
    force_min_n: float = knob(0.0, low=0.0, high=20.0)
    """A pad reading below this many newtons reads 0 (the sensor's actuation force)."""
    push_dv_mps: float = knob(0.0, low=0.0, high=2.0)
    """One horizontal push on the torso per trial: the whole robot's velocity change, m/s (0: no push)."""
    push_duration_s: float = knob(0.1, above=0.0, high=10.0)
    """The push lasts this long (seconds; its force is mass × velocity change / duration)."""
    push_start_s: float = knob(1.0, low=0.0, high=3600.0)
    """The push comes at a time uniform between this and ``push_end_s`` (seconds into the trial)."""
    push_end_s: float = knob(20.0, low=0.0, high=3600.0)
    """The latest time the push may come (a shorter trial is not pushed), seconds."""
    tilt_max_deg: float = knob(0.0, low=0.0, high=30.0)
    """A floor incline per trial, uniform up to this many degrees, its downhill direction uniform."""
    seed: int = knob(0, low=0, high=2**32 - 1)
    """The realism's own seed (trial k draws from it, the attempt and k)."""

    def __post_init__(self) -> None:
        check_knobs(self)
        if self.push_start_s > self.push_end_s:
            raise ValueError(f"RealismConfig: the push window must start before it ends, got [{self.push_start_s}, "
                             f"{self.push_end_s}] s")  # fmt: skip

    @property
    def reads(self) -> bool:
        return self.read_step_rad > 0 or self.read_noise_sd_rad > 0

    @property
    def servo(self) -> bool:
        return self.reads or self.goal_step_rad > 0 or self.deadband_rad > 0 or self.backlash_rad > 0

    @property
    def sensors(self) -> bool:
        return self.force_noise_frac > 0 or self.force_drift_sd > 0 or self.force_min_n > 0

    @property
    def enabled(self) -> bool:
        return self.servo or self.sensors or self.push_dv_mps > 0 or self.tilt_max_deg > 0

    @classmethod
    def from_json(cls, obj: Any) -> RealismConfig:
        if isinstance(obj, RealismConfig):
            return obj
        if not isinstance(obj, dict):
            raise ValueError(f"realism must be an object of settings, got {obj!r}")
        return cls(**obj)


# The documented set (docs/biped.md, "Servo and sensor realism"): AX-12 e-manual units and registers, the
# FSR 400 data sheet's repeatability, drift and actuation force; the rest are marked estimates there.
AX12_REALISM = RealismConfig(
    goal_step_rad=AX12_UNIT,
    read_step_rad=AX12_UNIT,
    read_noise_sd_rad=0.5 * AX12_UNIT,
    deadband_rad=AX12_UNIT,  # compliance margin register, factory value 1
    backlash_rad=math.radians(1.0),
    force_noise_frac=0.02,
    force_drift_sd=0.05,
    force_min_n=0.2,
    push_dv_mps=0.05,
    tilt_max_deg=1.19,  # 1:48, the steepest cross slope of an accessible walking surface (ADA 2010, 403.3)
)
REALISM_PRESETS: dict[str, RealismConfig] = {"off": RealismConfig(), "ax12": AX12_REALISM}


@dataclass(frozen=True, eq=False)
class RealismSnapshot:
    rng: Mapping[str, Any]
    read: np.ndarray
    pads: np.ndarray
    trial: tuple[Any, ...]


class Realism:
    """One robot's realism state. The biped calls ``begin_trial`` at reset, ``start`` when the trial's clock
    starts, and ``before_step``/``after_step`` around each control tick's physics."""

    def __init__(
        self,
        config: RealismConfig,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        qadr: np.ndarray,
        act: np.ndarray,
        pads: np.ndarray,
        torso: int,
        kp: float,
        period_s: float,
    ) -> None:
        self.config, self.model, self.data = config, model, data
        # contiguous index arrays become slices: the tick reads and writes views, not fancy-indexed copies
        self._qadr, self._act, self._pads = _as_index(qadr), _as_index(act), _as_index(pads)
        self._torso, self._nq, self._npads = torso, len(qadr), len(pads)
        self._noisy = config.read_noise_sd_rad > 0 or config.force_noise_frac > 0
        self._noise_size = len(qadr) + len(pads)
        self._kp, self._period = kp, period_s
        self._gravity = model.opt.gravity.copy()
        self._rng = np.random.default_rng([config.seed, 0, 0])
        self._gain = np.ones(len(pads))
        self.read = data.qpos[qadr].copy()  # the present-position register, sampled after each tick
        self.pads = data.sensordata[pads].copy()  # the pad sensors as read, sampled after each tick
        self.push_ticks = max(1, round(config.push_duration_s / period_s))
        self._armed = self._pushing = False
        self.push_at_s = math.inf  # this trial's push: start time and force (N, world frame)
        self.push_force = np.zeros(3)
        self.pushed = 0  # ticks of this trial the push has acted
        self.tilt_rad = 0.0

    # ---- trials ---------------------------------------------------------------------------------------
    def begin_trial(self, stream: int, trial: int, mass_kg: float) -> bool:
        """Draw trial ``trial`` of ``stream``'s randomness; True when the floor tilts (the robot must re-settle).
        ``trial < 0`` is the settling of the nominal robot: no disturbance."""
        c = self.config
        self._rng = rng = np.random.default_rng([c.seed, stream, trial] if trial >= 0 else [c.seed, 2**32 - 1])
        self._gain = np.maximum(0.0, 1.0 + c.force_drift_sd * rng.standard_normal(self._npads))
        azimuth, tilt, push_at, push_dir = rng.uniform(0, 2 * math.pi), rng.uniform(), rng.uniform(), rng.uniform()
        self.tilt_rad = math.radians(c.tilt_max_deg) * tilt if trial >= 0 else 0.0
        self.model.opt.gravity[:] = self._gravity
        if self.tilt_rad > 0:  # gravity leaning toward the downhill direction: the floor tilted under the robot
            g, s = float(np.linalg.norm(self._gravity)), math.sin(self.tilt_rad)
            down = (s * g * math.cos(azimuth), s * g * math.sin(azimuth), -g * math.cos(self.tilt_rad))
            self.model.opt.gravity[:] = down
        self.model.actuator_gainprm[self._act, 0] = self._kp  # the servos' gains as a tick leaves them engaged
        self.model.actuator_biasprm[self._act, 1] = -self._kp
        mujoco.mj_forward(self.model, self.data)  # sensors at the start state, whatever the last trial left set
        self._armed, self._pushing, self.pushed, self.push_at_s = False, False, 0, math.inf
        self.push_force = np.zeros(3)
        if c.push_dv_mps > 0 and trial >= 0:
            self.push_at_s = c.push_start_s + push_at * (c.push_end_s - c.push_start_s)
            magnitude = mass_kg * c.push_dv_mps / (self.push_ticks * self._period)  # the impulse m dv, exactly
            a = 2 * math.pi * push_dir
            self.push_force = np.array([magnitude * math.cos(a), magnitude * math.sin(a), 0.0])
        self.sample()
        return self.tilt_rad > 0

    def start(self) -> None:
        """The trial's clock starts (after any re-settling on the tilted floor): the push may come."""
        self._armed = True
        self.sample()

    # ---- the control tick -----------------------------------------------------------------------------
    def before_step(self, setpoint: np.ndarray) -> None:
        """Servo commands for this tick's physics, from the state at its start (the servo's own loop)."""
        c, m, d = self.config, self.model, self.data
        if c.servo:
            ctrl, engaged = servo_law(setpoint, d.qpos[self._qadr], self.read, c.backlash_rad, c.deadband_rad)
            d.ctrl[self._act] = ctrl
            gain = self._kp * engaged
            m.actuator_gainprm[self._act, 0] = gain
            m.actuator_biasprm[self._act, 1] = -gain
        else:
            d.ctrl[self._act] = setpoint
        if self._armed and self.pushed == 0 and not self._pushing and d.time >= self.push_at_s - 1e-9:
            d.xfrc_applied[self._torso, :3] = self.push_force
            self._pushing = True

    def after_step(self) -> None:
        if self._pushing:
            self.pushed += 1
            if self.pushed >= self.push_ticks:
                self.data.xfrc_applied[self._torso, :3] = 0.0
                self._pushing = False
        self.sample()

    def sample(self) -> None:
        """What the controller reads until the next tick: the servos' present positions and the pad sensors."""
        c = self.config
        q = self.data.qpos[self._qadr]
        if self._noisy:  # one draw per tick for both: the position noise, then the force noise
            n = self._rng.standard_normal(self._noise_size)
            if c.read_noise_sd_rad > 0:
                q = q + c.read_noise_sd_rad * n[: self._nq]
        self.read = quantise(q, c.read_step_rad)
        if c.sensors:
            f = self.data.sensordata[self._pads] * self._gain
            if c.force_noise_frac > 0:
                f *= 1.0 + c.force_noise_frac * n[-len(f) :]
            f *= f >= max(c.force_min_n, 0.0)  # below the sensor's actuation threshold it reads 0
            self.pads = f

    def goal(self, value: float, lo: float, hi: float) -> float:
        """A goal as the servo's register holds it: rounded to the unit, kept inside [lo, hi]."""
        step = self.config.goal_step_rad
        if step <= 0:
            return value
        q = float(quantise(np.array([value]), step)[0])
        return q - step if q > hi else q + step if q < lo else q

    # ---- replay ---------------------------------------------------------------------------------------
    def snapshot(self) -> RealismSnapshot:
        trial = (self._gain.copy(), self.tilt_rad, self._armed, self._pushing, self.push_at_s, self.push_force.copy(),
                 self.pushed, self.model.opt.gravity.copy())  # fmt: skip
        return RealismSnapshot(self._rng.bit_generator.state, self.read.copy(), self.pads.copy(), trial)

    def restore(self, snap: RealismSnapshot) -> None:
        self._rng.bit_generator.state = snap.rng
        self.read, self.pads = snap.read.copy(), snap.pads.copy()
        gain, self.tilt_rad, self._armed, self._pushing, self.push_at_s, force, self.pushed, gravity = snap.trial
        self._gain, self.push_force = gain.copy(), force.copy()
        self.model.opt.gravity[:] = gravity


def _as_index(idx: np.ndarray) -> np.ndarray | slice:
    lo = int(idx[0]) if len(idx) else 0
    return slice(lo, lo + len(idx)) if np.array_equal(idx, np.arange(lo, lo + len(idx))) else idx


def quantise(values: np.ndarray, step: float) -> np.ndarray:
    return values.copy() if step <= 0 else np.rint(values / step) * step  # ties to even, as np.round


def servo_law(
    setpoint: np.ndarray, q: np.ndarray, read: np.ndarray, backlash_rad: float, deadband_rad: float
) -> tuple[np.ndarray, np.ndarray]:
    """(position command, gain factor 0/1) per servo. Backlash is the dead-zone model of a geared drive (Nordin
    & Gutman 2002): the torque is kp * (e - b/2 sign e) beyond half the free play b and 0 within it, so the
    command is the band's edge. The compliance margin gives no torque while the error the servo measures (goal
    minus its own present-position reading) is within it, as the AX-12 does; beyond it the P law holds."""
    if backlash_rad > 0:
        half = 0.5 * backlash_rad
        e = setpoint - q
        ctrl = setpoint - np.minimum(np.maximum(e, -half), half)  # ufuncs: np.clip's wrapper costs more here
        engaged = np.abs(e) > half
    else:
        ctrl, engaged = setpoint, np.ones(len(setpoint), dtype=bool)
    if deadband_rad > 0:
        engaged &= np.abs(setpoint - read) > deadband_rad + 1e-12  # the AX-12 compares whole units: "within"
    return ctrl, engaged
