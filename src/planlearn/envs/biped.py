"""``planlearn/BipedWalk-v0``: the biped under joint-position control, as a Gymnasium environment.

Each step sets the twelve servo goals and runs a fixed control interval (``ticks_per_step`` ticks of the
robot's 10 ms command period); within it the servos ramp toward their goals at no more than the AX-12's moving
speed (``Biped.tick``), so the speed limit holds whatever the policy asks. ``docs/envs.md`` has the tables.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from planlearn.envs.camera import CameraConfig, EnvCamera
from planlearn.gait.robots.robot import JOINTS, PAD_SENSORS, SIDES, Biped, BipedConfig
from planlearn.sim import require_names

# How a policy's action becomes the twelve servo goals (each in the joint's range; out-of-range goals are clipped):
#   "normalized": a ∈ [-1, 1]^12 mapped linearly onto each joint's range (-1 → lower limit, +1 → upper limit);
#   "radians":    a is the goal in rad, the Box being the joint ranges themselves;
#   "stand_offset": a ∈ [-1, 1]^12 scaled by ``offset_scale_rad`` and added to the standing pose, so that the
#                 zero action (a fresh Gaussian policy's mean) holds the robot up instead of jumping mid-range.
ACTION_MODES = ("normalized", "radians", "stand_offset")

_FORCE_SENSORS: tuple[str, ...] = tuple(s for side in SIDES for s in PAD_SENSORS[side])
# The observation, group by group: (names, low, high). Bounds are generous physical limits; values are clipped to
# them so that the observation is always inside the Box (reaching one means something violent happened).
_LAYOUT: tuple[tuple[tuple[str, ...], float, float], ...] = (
    (tuple(f"qpos.{j}" for j in JOINTS), -math.pi, math.pi),  # rad
    (tuple(f"qvel.{j}" for j in JOINTS), -100.0, 100.0),  # rad/s
    # rad: the servos' ramped setpoints, state that the speed limit makes differ from the goals
    (tuple(f"setpoint.{j}" for j in JOINTS), -math.pi, math.pi),
    (tuple(f"torso.quat_{c}" for c in "wxyz"), -1.0, 1.0),  # world orientation of the torso
    (("torso.height_m",), -1.0, 2.0),  # torso origin (hip-joint height) above the floor, m
    (tuple(f"torso.vel_{c}" for c in "xyz"), -20.0, 20.0),  # m/s, world frame
    (tuple(f"torso.angvel_{c}" for c in "xyz"), -100.0, 100.0),  # rad/s, torso frame
    # N: touch sensors read contact normal force, never negative; 1000 N is ~50 body weights, impacts included
    (tuple(f"force.{s}" for s in _FORCE_SENSORS), 0.0, 1000.0),
)


def observation_names() -> tuple[str, ...]:
    return tuple(name for names, _, _ in _LAYOUT for name in names)


def _observation_bounds() -> tuple[np.ndarray, np.ndarray]:
    low = np.concatenate([np.full(len(names), lo) for names, lo, _ in _LAYOUT])
    high = np.concatenate([np.full(len(names), hi) for names, _, hi in _LAYOUT])
    return low.astype(np.float32), high.astype(np.float32)


@dataclass(frozen=True)
class BipedWalkConfig:
    """The environment's knobs; every field can be given to ``gymnasium.make`` as a keyword."""

    robot: BipedConfig = field(default_factory=BipedConfig)
    """The simulated biped: servos, perturbations, fall limits."""
    ticks_per_step: int = 5
    """The robot's 10 ms command periods per step: 5 is a 50 ms control interval."""
    action_mode: str = "normalized"
    """How an action becomes the twelve servo goals: ``normalized`` (-1 … 1 onto each joint's range), ``radians``
    (the goals themselves) or ``stand_offset`` (-1 … 1 times ``offset_scale_rad`` added to the standing pose, so the
    zero action holds the robot up)."""
    offset_scale_rad: float = 0.5
    """With ``stand_offset``: how far an action of magnitude 1 moves a joint from the stand (radians)."""
    forward_weight: float = 100.0
    """Reward per metre of ``Biped.progress()`` (1 per centimetre walked)."""
    alive_bonus: float = 0.05
    """Reward per step that ends upright: 20 over a full 400-step episode, worth 20 cm."""
    ctrl_cost_weight: float = 0.01
    """The effort cost: this × Σ_j (τ_j / τ_stall)², averaged over the interval's ticks."""
    mass_sd: float = 0.0
    """Above 0: each reset draws the mass scale from N(1, this) with the env's RNG (clipped to 0.5 … 1.5)."""
    friction_sd: float = 0.0
    """Above 0: each reset draws the friction scale from N(1, this) with the env's RNG (clipped to 0.5 … 1.5)."""
    camera: CameraConfig = field(default_factory=lambda: CameraConfig(distance_m=1.0))
    """The ``rgb_array`` frames' size and the camera following the torso."""

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"unknown action_mode {self.action_mode!r}; known: {', '.join(ACTION_MODES)}")
        if self.ticks_per_step < 1:
            raise ValueError(f"ticks_per_step must be at least 1, got {self.ticks_per_step}")
        if self.mass_sd < 0 or self.friction_sd < 0:
            raise ValueError("mass_sd and friction_sd must be non-negative")


class BipedWalkEnv(gym.Env[np.ndarray, np.ndarray]):
    """Walk forward (+x) without falling. See ``docs/envs.md`` for the spaces, reward and termination.

    Args:
        render_mode: ``"rgb_array"`` for ``render()`` frames; None: no frames.
        config: the environment's settings; None: the defaults.
        **overrides: fields of ``BipedWalkConfig`` replacing the config's (``gymnasium.make`` passes its keywords
            here; a ``camera`` may be a plain mapping).

    Raises:
        ValueError: an unknown render mode or a bad setting.

    Attributes:
        biped: the simulated robot.
        observation_names: what each entry of an observation is.
        action_names: the joint each entry of an action drives.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}  # noqa: RUF012 - Gymnasium's class attribute

    def __init__(self, render_mode: str | None = None, config: BipedWalkConfig | None = None, **overrides: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if isinstance(overrides.get("camera"), Mapping):  # plain kwargs from gymnasium.make
            overrides["camera"] = CameraConfig(**overrides["camera"])
        self.config = cfg = replace(config or BipedWalkConfig(), **overrides)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.biped = biped = Biped(cfg.robot)
        sim = biped.sim
        # Everything is resolved by name once; the per-step reads are then plain array indexing.
        self._qpos = sim.joint_qpos_index(JOINTS)
        self._qvel = sim.joint_dof_index(JOINTS)
        self._act = sim.actuator_index(JOINTS)
        self._forces = sim.sensor_index(_FORCE_SENSORS)
        self._torso = sim.body_id("torso")
        (root,) = require_names(biped.model, mujoco.mjtObj.mjOBJ_JOINT, ["root"])
        root_dof = int(biped.model.jnt_dofadr[root])
        self._root_vel = slice(root_dof, root_dof + 3)  # free joint: linear velocity in the world frame
        self._root_angvel = slice(root_dof + 3, root_dof + 6)  # angular velocity in the body frame
        self._lo = biped.model.actuator_ctrlrange[self._act, 0].copy()
        self._hi = biped.model.actuator_ctrlrange[self._act, 1].copy()
        self._stand = np.array([biped.targets()[j] for j in JOINTS])  # a fresh Biped holds its standing pose

        self.observation_names = observation_names()
        self.action_names = JOINTS
        low, high = _observation_bounds()
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        if cfg.action_mode == "radians":
            self.action_space = spaces.Box(self._lo.astype(np.float32), self._hi.astype(np.float32), dtype=np.float32)
        else:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(len(JOINTS),), dtype=np.float32)
        self._obs_low, self._obs_high = low.astype(np.float64), high.astype(np.float64)
        self._scales = (cfg.robot.mass_scale, cfg.robot.friction_scale)
        self._camera = EnvCamera("torso", cfg.camera)

    @property
    def dt(self) -> float:
        """Simulated seconds per step."""
        return self.config.ticks_per_step * self.config.robot.control_period

    # ---- API ------------------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Back to the settled standing pose, a new episode.

        Args:
            seed: seeds the env's RNG (Gymnasium's convention); None: carry on with it.
            options: may fix ``mass_scale`` and ``friction_scale`` for this episode; otherwise, with ``mass_sd`` or
                ``friction_sd`` above 0, they are drawn from the RNG.

        Returns:
            The observation and an info dict: ``mass_scale``, ``friction_scale``, ``progress_m``.
        """
        super().reset(seed=seed)
        cfg, options = self.config, options or {}
        mass, friction = cfg.robot.mass_scale, cfg.robot.friction_scale
        if cfg.mass_sd > 0 or cfg.friction_sd > 0:
            dm, df = self.np_random.normal(1.0, [cfg.mass_sd, cfg.friction_sd])
            mass, friction = float(np.clip(mass * dm, 0.5, 1.5)), float(np.clip(friction * df, 0.5, 1.5))
        mass = float(options.get("mass_scale", mass))
        friction = float(options.get("friction_scale", friction))
        if (mass, friction) != self._scales:
            # Only re-perturb on a change: the settled stance is cached per perturbation, and re-settling an
            # unchanged model would cost a settle for nothing (it would give the same state, bit for bit).
            self.biped.perturb(mass, friction)
            self._scales = (mass, friction)
        self.biped.reset()
        info = {"mass_scale": mass, "friction_scale": friction, "progress_m": self.biped.progress()}
        return self._observe(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Set the twelve servo goals and run one control interval.

        Args:
            action: the goals, as ``config.action_mode`` says (shape (12,), in ``action_names`` order).

        Returns:
            The observation, the reward, whether the episode terminated (a fall or a physics failure), whether it
            was truncated (never: the ``TimeLimit`` wrapper does that), and an info dict of the reward's terms,
            ``progress_m``, ``fallen``, ``failure`` and ``foot_forces``.

        Raises:
            ValueError: an action of the wrong shape or with non-finite entries.
        """
        cfg, biped = self.config, self.biped
        goals = self._goals(np.asarray(action, dtype=np.float64))
        biped.command(dict(zip(JOINTS, goals.tolist(), strict=True)))
        before = biped.progress()
        effort, ticks, failure = 0.0, 0, None
        for _ in range(cfg.ticks_per_step):
            biped.tick()
            ticks += 1
            failure = biped.failure()
            if failure is not None:  # stop stepping physics that can no longer be trusted
                break
            torque = biped.data.actuator_force[self._act] / cfg.robot.max_torque
            effort += float(np.dot(torque, torque))
        fallen = failure is None and biped.fallen()
        terminated = failure is not None or fallen
        advance = biped.progress() - before if failure is None else 0.0
        terms = {
            "reward_forward": cfg.forward_weight * advance,
            "reward_alive": 0.0 if terminated else cfg.alive_bonus,
            "reward_ctrl": -cfg.ctrl_cost_weight * effort / ticks,
        }
        reward = float(sum(terms.values()))
        info = {
            **terms,
            "progress_m": biped.progress() if failure is None else 0.0,
            "fallen": fallen,
            "failure": failure or "",
            "foot_forces": dict(zip(SIDES, biped.foot_forces(), strict=True)),
        }
        return self._observe(), reward, terminated, False, info

    def render(self) -> np.ndarray | None:
        """A frame of the robot now, from a camera following its torso.

        Returns:
            An RGB image (height × width × 3, uint8); None, with a warning, without a render mode.
        """
        return self._camera.render(self.render_mode, self.biped.sim)

    def close(self) -> None:
        """Release the renderer (and its GL context), if a frame made one."""
        self._camera.close()

    # ---- helpers --------------------------------------------------------------------------------------------
    def _goals(self, action: np.ndarray) -> np.ndarray:
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.isfinite(action).all():
            raise ValueError(f"action has non-finite entries: {action}")
        mode = self.config.action_mode
        if mode == "radians":
            goals = action
        else:
            a = np.clip(action, -1.0, 1.0)  # a policy's Gaussian sample may stray outside the Box
            if mode == "normalized":
                goals = self._lo + (a + 1.0) * 0.5 * (self._hi - self._lo)
            else:
                goals = self._stand + self.config.offset_scale_rad * a
        return np.clip(goals, self._lo, self._hi)

    def _observe(self) -> np.ndarray:
        d = self.biped.data
        setpoints = self.biped.setpoints()
        obs = np.concatenate(
            [
                d.qpos[self._qpos],
                d.qvel[self._qvel],
                [setpoints[j] for j in JOINTS],
                d.xquat[self._torso],
                [d.xpos[self._torso, 2]],
                d.qvel[self._root_vel],
                d.qvel[self._root_angvel],
                d.sensordata[self._forces],
            ]
        )
        # A failed physics step can leave NaN behind; the episode terminates, but the last observation must
        # still be a valid member of the space.
        obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
        return np.clip(obs, self._obs_low, self._obs_high).astype(np.float32)
