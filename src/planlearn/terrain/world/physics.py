"""The physics of the world the rover drives in, where they differ from the nominal model: a reality gap.

The paper's rover learned in a simulator and drove a real robot; here the world can differ from the model every
planner searches (the instructor, and any controller that builds its own scene) in friction, in the rover's mass
and in how faithfully the motors follow their commands. ``WorldPhysics()`` is the nominal world and changes
nothing; a ``Rover`` given another applies it to its own compiled model only (``apply_world``).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.sim import Sim, require_names

# The scales a world may have: beyond ×10 (or below ×0.1) it is another robot or a unit mistake, not a gap; noise
# past 100 % reverses half the commands.
WORLD_SCALE_RANGE: tuple[float, float] = (0.1, 10.0)
MAX_ACTUATION_NOISE = 1.0


@dataclass(frozen=True)
class WorldPhysics:
    """How the world the rover drives in differs from the nominal model (a reality gap); the defaults change nothing.

    * ``friction_scale`` multiplies every geom's sliding friction, the rover's and the terrain's: MuJoCo gives a
      contact the larger of its two geoms' frictions, so every contact's sliding friction becomes F × nominal (the
      wheels' alone would leave a chassis scraping a post unchanged). Torsional and rolling friction stay.
    * ``mass_scale`` multiplies the mass and inertia of every rover body (chassis and wheels: the same shape,
      denser); the motors' armature (reflected rotor inertia) and the terrain stay.
    * ``actuation_noise`` S: at each action every wheel's commanded speed is multiplied by its own 1 + N(0, S),
      drawn from ``numpy.random.default_rng([seed, action index])``: a function of the action's index in the run,
      so a run restored from a snapshot draws the same noise again (evaluation gives each field its own ``seed``:
      ``for_field``).
    """

    friction_scale: float = knob(1.0, low=WORLD_SCALE_RANGE[0], high=WORLD_SCALE_RANGE[1])
    """Every contact's sliding friction in the world × this (the planners keep 1)."""
    mass_scale: float = knob(1.0, low=WORLD_SCALE_RANGE[0], high=WORLD_SCALE_RANGE[1])
    """The rover's masses and inertias in the world × this."""
    actuation_noise: float = knob(0.0, low=0.0, high=MAX_ACTUATION_NOISE)
    """Each wheel's commanded speed × (1 + N(0, this)) per action in the world (0.05: 5 %)."""
    seed: int = knob(0, low=0, high=2**32 - 1)
    """The actuation noise's seed (each field draws its own stream from it and its id)."""

    def __post_init__(self) -> None:
        check_knobs(self)

    @property
    def nominal(self) -> bool:
        """Whether this world is the nominal model's (it changes nothing)."""
        return self.friction_scale == 1.0 and self.mass_scale == 1.0 and self.actuation_noise == 0.0

    def for_field(self, field_id: str) -> WorldPhysics:
        """The world of one field: its own actuation-noise stream, from the seed and the field's id.

        Args:
            field_id: the field's id (``rubble-s3``).

        Returns:
            This world with the field's own ``seed`` (the same seed and id give the same runs); itself when it has
            no actuation noise.
        """
        if self.actuation_noise == 0.0:
            return self
        state = np.random.SeedSequence([self.seed, zlib.crc32(field_id.encode())]).generate_state(1)
        return replace(self, seed=int(state[0]))

    def to_json(self) -> dict[str, float | int]:
        """The world as a results file records it.

        Returns:
            ``friction_scale``, ``mass_scale``, ``actuation_noise`` and ``seed`` by name.
        """
        return {"friction_scale": self.friction_scale, "mass_scale": self.mass_scale,
                "actuation_noise": self.actuation_noise, "seed": self.seed}  # fmt: skip

    def describe(self) -> str:
        """The world in words, for tables and reports.

        Returns:
            ``"nominal world physics"``, or each scale and the noise (``"world friction × 0.7, …"``).
        """
        if self.nominal:
            return "nominal world physics"
        return (f"world friction × {self.friction_scale:g}, rover mass × {self.mass_scale:g}, actuation noise "
                f"{self.actuation_noise:.0%} per wheel per action (seed {self.seed})")  # fmt: skip


NOMINAL_WORLD = WorldPhysics()


def apply_world(sim: Sim, world: WorldPhysics) -> None:
    """Change the compiled model into the world's (before the rover settles, so it settles in that world)."""
    model = sim.model
    if world.friction_scale != 1.0:
        model.geom_friction[:, 0] *= world.friction_scale
    if world.mass_scale != 1.0:
        (chassis,) = require_names(model, mujoco.mjtObj.mjOBJ_BODY, ["chassis"])
        bodies = model.body_rootid == chassis  # the chassis and everything attached to it: the whole rover
        model.body_mass[bodies] *= world.mass_scale
        model.body_inertia[bodies] *= world.mass_scale
        mujoco.mj_setConst(model, sim.data)  # the constants derived from the masses (subtree masses, inverse weights)
    mujoco.mj_forward(model, sim.data)
