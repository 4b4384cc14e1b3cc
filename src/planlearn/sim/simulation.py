"""A thin, fast layer over ``mujoco.MjModel``/``MjData``: stepping, named state access, snapshots, failures.

Everything in the hot path is resolved to arrays once (by name) so that a step costs a few
attribute look-ups more than ``mujoco.mj_step``; the ``sim`` benchmark section
(``python -m planlearn.bench --only sim``) measures the ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from planlearn.sim.model import require_names

STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
# Warnings that mean the physics can no longer be trusted (MuJoCo resets or clamps silently otherwise).
_BAD_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADCTRL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
    mujoco.mjtWarning.mjWARN_INERTIA,
)
_BAD_INDEX = np.array([int(w) for w in _BAD_WARNINGS], dtype=np.intp)


@dataclass(frozen=True, eq=False)
class Snapshot:
    """The full integration state (``mjSTATE_INTEGRATION``): restoring it makes a replay bit-exact."""

    state: np.ndarray
    time: float

    def __post_init__(self) -> None:
        self.state.setflags(write=False)


class Sim:
    """One model and its data. Reads by name; the index arrays are cached at construction."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self._state_size = mujoco.mj_stateSize(model, STATE_SPEC)
        self._scratch = np.empty(self._state_size)
        # live views for failure(), read every control tick (MjData's arrays never move)
        self._warnings, self._qpos, self._qvel = self.data.warning.number, self.data.qpos, self.data.qvel
        self._rebase()
        mujoco.mj_forward(model, self.data)

    # ---- stepping -------------------------------------------------------------------------------------
    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps (one C call)."""
        mujoco.mj_step(self.model, self.data, nstep)

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    # ---- failure detection ----------------------------------------------------------------------------
    def _warning_counts(self) -> np.ndarray:
        return self.data.warning.number[_BAD_INDEX]

    def _rebase(self) -> None:
        self._warn_base = self._warning_counts()
        self._warn_seen = self._warnings.tolist()  # every count, for failure()'s quick test

    def failure(self) -> str | None:
        """Why the physics is no longer trustworthy since the last reset/restore, or ``None``.

        Called every control tick, so the common case is a quick test on Python lists: no warning count has
        changed, and the sum of qpos and qvel is finite (a NaN or infinity in either makes it non-finite).
        Anything else (or a sum that overflows) goes to the exact test, which decides.
        """
        quiet = self._warnings.tolist() == self._warn_seen
        if quiet and math.isfinite(sum(self._qpos.tolist()) + sum(self._qvel.tolist())):
            return None
        return self._failure()

    def _failure(self) -> str | None:
        counts = self._warning_counts()
        if (counts > self._warn_base).any():
            warn = _BAD_WARNINGS[int(np.argmax(counts > self._warn_base))]
            return f"MuJoCo warning {warn.name}"
        if not (np.isfinite(self.data.qpos).all() and np.isfinite(self.data.qvel).all()):
            return "non-finite state"
        return None

    # ---- snapshots ------------------------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        state = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, state, STATE_SPEC)
        return Snapshot(state, self.time)

    def restore(self, snap: Snapshot) -> None:
        self._scratch[:] = snap.state
        mujoco.mj_setState(self.model, self.data, self._scratch, STATE_SPEC)
        mujoco.mj_forward(self.model, self.data)
        self._rebase()

    def reset(self, keyframe: str | None = None) -> None:
        if keyframe is None:
            mujoco.mj_resetData(self.model, self.data)
        else:
            (key,) = require_names(self.model, mujoco.mjtObj.mjOBJ_KEY, [keyframe])
            mujoco.mj_resetDataKeyframe(self.model, self.data, key)
        mujoco.mj_forward(self.model, self.data)
        self._rebase()

    # ---- named access ---------------------------------------------------------------------------------
    def joint_qpos_index(self, names: list[str] | tuple[str, ...]) -> np.ndarray:
        """qpos addresses of 1-dof (hinge/slide) joints, for fast vectorised reads."""
        ids = require_names(self.model, mujoco.mjtObj.mjOBJ_JOINT, names)
        return np.array([self.model.jnt_qposadr[i] for i in ids], dtype=np.intp)

    def joint_dof_index(self, names: list[str] | tuple[str, ...]) -> np.ndarray:
        ids = require_names(self.model, mujoco.mjtObj.mjOBJ_JOINT, names)
        return np.array([self.model.jnt_dofadr[i] for i in ids], dtype=np.intp)

    def actuator_index(self, names: list[str] | tuple[str, ...]) -> np.ndarray:
        return np.array(require_names(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, names), dtype=np.intp)

    def sensor_index(self, names: list[str] | tuple[str, ...]) -> np.ndarray:
        """sensordata addresses of scalar sensors (touch, jointpos, ...)."""
        ids = require_names(self.model, mujoco.mjtObj.mjOBJ_SENSOR, names)
        for name, i in zip(names, ids, strict=True):
            if self.model.sensor_dim[i] != 1:
                raise ValueError(f"sensor {name!r} has dimension {self.model.sensor_dim[i]}, expected a scalar")
        return np.array([self.model.sensor_adr[i] for i in ids], dtype=np.intp)

    def sensor(self, name: str) -> np.ndarray:
        """A view on one sensor's values (any dimension)."""
        (i,) = require_names(self.model, mujoco.mjtObj.mjOBJ_SENSOR, [name])
        adr, dim = self.model.sensor_adr[i], self.model.sensor_dim[i]
        return self.data.sensordata[adr : adr + dim]

    def body_id(self, name: str) -> int:
        return require_names(self.model, mujoco.mjtObj.mjOBJ_BODY, [name])[0]

    def body_pos(self, name: str) -> np.ndarray:
        return self.data.xpos[self.body_id(name)]

    def body_xmat(self, name: str) -> np.ndarray:
        return self.data.xmat[self.body_id(name)].reshape(3, 3)

    def site_id(self, name: str) -> int:
        return require_names(self.model, mujoco.mjtObj.mjOBJ_SITE, [name])[0]


def step_clean(model: mujoco.MjModel, seconds: float = 1.0) -> Sim:
    """Compile-and-step check used by every model's test: step ``seconds`` and raise on any warning."""
    sim = Sim(model)
    sim.step(max(1, round(seconds / sim.timestep)))
    why = sim.failure()
    if why is not None:
        raise AssertionError(f"model did not step cleanly: {why}")
    return sim
