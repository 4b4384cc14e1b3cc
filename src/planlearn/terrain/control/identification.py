"""Online identification of the world's physics from the rover's own motion: the envisaging rover's model learns
the friction and mass the nominal model got wrong (a reality gap).

After every action the rover knows where its tracker says it went. :class:`PhysicsIdentifier` replays that action,
from the state it started in, in the model under each candidate physics of a small grid (friction × mass scales)
and adds each candidate's squared pose error to its score; the model the rover plans in takes the candidate of
least total error so far (the nominal one until ``min_actions`` actions are in, and on ties). Only actions that
begin and end level are replayed (``level_deg``): on slopes the map's model, not the physics, explains most of the
error. A replay is one simulated action (about 6 ms), so the default grid of 8 candidates costs ~50 ms a decision
on level ground and nothing on slopes.

The score uses only what the rover senses (its tracked pose, x, y and heading) and its own commanded actions; the
world's physics are never read. ``PhysicsSetter`` writes a candidate's scales into a compiled model in place (from
the nominal values kept at construction), so one compiled scene serves every candidate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from planlearn.sim import require_names
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Pose, Rover, RoverSnapshot
from planlearn.terrain.world.sensors import Attitude


@dataclass(frozen=True)
class IdentifyConfig:
    """The candidate physics (a grid of friction × mass scales, nominal included) and how poses are compared."""

    # A grid around the nominal, not the benchmark's gap (friction 0.8, mass 1.15 are not on it).
    friction_scales: tuple[float, ...] = (0.7, 0.85, 1.0, 1.15)
    mass_scales: tuple[float, ...] = (1.0, 1.25)
    # A radian of heading error weighs as much as this many metres of position error: a skid-steer's friction
    # shows most in how far a spin turns, and 0.2 m per rad makes a 10° miss count like 3.5 cm.
    yaw_weight_m_per_rad: float = 0.2
    min_actions: int = 2  # replayed actions before the model may leave the nominal physics
    # Only actions that begin and end this level (pitch and roll, from the attitude sensor) are replayed: on a
    # slope the rover slides and tips where the map's model is least exact (unseen cells, post edges), and those
    # errors are the map's, not the physics'. Without the gate, nominal worlds had non-nominal physics "identified"
    # on diagonal hills.
    level_deg: float = 8.0

    def __post_init__(self) -> None:
        for name in ("friction_scales", "mass_scales"):
            scales = getattr(self, name)
            if not scales or 1.0 not in scales:
                raise ValueError(f"IdentifyConfig.{name} must be a non-empty grid that includes 1.0 (the nominal)")
            for value in scales:  # WorldPhysics checks the range and says which
                WorldPhysics(friction_scale=value) if name == "friction_scales" else WorldPhysics(mass_scale=value)
        if not (math.isfinite(self.yaw_weight_m_per_rad) and self.yaw_weight_m_per_rad >= 0):
            raise ValueError(f"IdentifyConfig.yaw_weight_m_per_rad must be ≥ 0, got {self.yaw_weight_m_per_rad!r}")
        if not (math.isfinite(self.level_deg) and 0 < self.level_deg <= 90):
            raise ValueError(f"IdentifyConfig.level_deg must be in (0, 90], got {self.level_deg!r}")
        if not (isinstance(self.min_actions, int) and self.min_actions >= 0):
            raise ValueError(f"IdentifyConfig.min_actions must be a whole number ≥ 0, got {self.min_actions!r}")

    def candidates(self) -> tuple[WorldPhysics, ...]:
        """The grid, the nominal first (so it wins ties)."""
        grid = [WorldPhysics(friction_scale=f, mass_scale=m) for f in self.friction_scales for m in self.mass_scales]
        return (NOMINAL_WORLD, *(w for w in grid if not w.nominal))


class PhysicsSetter:
    """Sets a compiled rover scene's friction and rover mass to a world's scales, from the nominal values."""

    def __init__(self, rover: Rover) -> None:
        model = rover.sim.model
        self.rover = rover
        (chassis,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, ["chassis"])
        self._bodies = model.body_rootid == chassis
        self._friction = model.geom_friction[:, 0].copy()
        self._mass = model.body_mass[self._bodies].copy()
        self._inertia = model.body_inertia[self._bodies].copy()
        self.world = NOMINAL_WORLD

    def set(self, world: WorldPhysics) -> None:
        if world == self.world:
            return
        model, data = self.rover.sim.model, self.rover.sim.data
        model.geom_friction[:, 0] = self._friction * world.friction_scale
        model.body_mass[self._bodies] = self._mass * world.mass_scale
        model.body_inertia[self._bodies] = self._inertia * world.mass_scale
        mujoco.mj_setConst(model, data)  # subtree masses and inverse weights follow (to rounding: ~1e-16 relative)
        self.world = world


def _level(attitude: Attitude | None, limit_deg: float) -> bool:
    return attitude is None or max(abs(attitude.pitch_rad), abs(attitude.roll_rad)) <= math.radians(limit_deg)


def pose_error_m2(a: Pose, b: Pose, yaw_weight_m_per_rad: float) -> float:
    """Squared pose difference, the heading's weighted into metres (wrapped to ±π)."""
    dyaw = math.remainder(a.yaw_rad - b.yaw_rad, math.tau)
    return (a.x_m - b.x_m) ** 2 + (a.y_m - b.y_m) ** 2 + (yaw_weight_m_per_rad * dyaw) ** 2


class PhysicsIdentifier:
    """Scores the candidate physics by how well each predicts the rover's tracked motion (see the module)."""

    def __init__(self, config: IdentifyConfig = IdentifyConfig()) -> None:
        self.config = config
        self.candidates = config.candidates()
        self.errors_m2 = np.zeros(len(self.candidates))
        self.replayed = 0
        self._setter: PhysicsSetter | None = None  # of the last model: it keeps that model's nominal values

    @property
    def best(self) -> WorldPhysics:
        """The candidate of least total error (the nominal before ``min_actions`` replays, and on ties)."""
        if self.replayed < self.config.min_actions:
            return NOMINAL_WORLD
        return self.candidates[int(np.argmin(self.errors_m2))]

    def update(
        self, model: Rover, start: RoverSnapshot, action: str, tracked: Pose, attitude: Attitude | None = None
    ) -> WorldPhysics:
        """Replay ``action`` from ``start`` in ``model`` under every candidate, score them against the
        ``tracked`` pose the world reached (and its ``attitude`` then: an action that began or ended tilted past
        ``level_deg`` is not replayed), and leave ``model`` with the best physics (its state is the caller's to
        restore). Returns the best."""
        if self._setter is None or self._setter.rover is not model:
            self._setter = PhysicsSetter(model)
        setter = self._setter
        model.restore(start)
        if not (_level(model.attitude(), self.config.level_deg) and _level(attitude, self.config.level_deg)):
            setter.set(self.best)
            return self.best
        for i, world in enumerate(self.candidates):
            setter.set(world)
            model.restore(start)
            predicted = model.apply(action).pose
            self.errors_m2[i] += pose_error_m2(predicted, tracked, self.config.yaw_weight_m_per_rad)
        self.replayed += 1
        setter.set(self.best)
        return self.best
