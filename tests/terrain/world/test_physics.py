"""The world's physics beside the nominal model: nominal changes nothing, each scale changes exactly what it says,
and the actuation noise is seeded and replays from a snapshot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.stepfield import StepField

FIELD = StepField(np.full((3, 6), 0.05))


def _qpos_after(rover: Rover, actions: tuple[str, ...] = ("forward", "spin-left")) -> np.ndarray:
    rover.reset()
    for a in actions:
        rover.apply(a)
    return rover.sim.data.qpos.copy()


@pytest.fixture(scope="module")
def nominal() -> Rover:
    return Rover(FIELD)


def test_a_nominal_world_changes_nothing_bit_for_bit(nominal: Rover) -> None:
    spelled_out = WorldPhysics(friction_scale=1.0, mass_scale=1.0, actuation_noise=0.0, seed=7)
    assert spelled_out.nominal and NOMINAL_WORLD.nominal and not WorldPhysics(mass_scale=1.01).nominal
    twin = Rover(FIELD, world=spelled_out)
    for name in ("geom_friction", "body_mass", "body_inertia", "body_invweight0", "qpos0"):
        assert np.array_equal(getattr(twin.sim.model, name), getattr(nominal.sim.model, name)), name
    assert np.array_equal(_qpos_after(twin), _qpos_after(nominal))


def test_friction_scales_every_geoms_sliding_friction_only(nominal: Rover) -> None:
    world = Rover(FIELD, world=WorldPhysics(friction_scale=0.8))
    before, after = nominal.sim.model.geom_friction, world.sim.model.geom_friction
    assert np.array_equal(after[:, 0], before[:, 0] * 0.8), "wheels, chassis, posts and floor alike"
    assert np.array_equal(after[:, 1:], before[:, 1:]), "torsional and rolling friction stay"
    assert np.array_equal(world.sim.model.body_mass, nominal.sim.model.body_mass)


def test_mass_scales_every_rover_body_and_nothing_else(nominal: Rover) -> None:
    world = Rover(FIELD, world=WorldPhysics(mass_scale=1.15))
    m0, m1 = nominal.sim.model, world.sim.model
    rover = m0.body_rootid == m0.body("chassis").id
    assert rover.sum() == 5, "the chassis and four wheels"
    assert np.allclose(m1.body_mass[rover], 1.15 * m0.body_mass[rover])
    assert np.allclose(m1.body_inertia[rover], 1.15 * m0.body_inertia[rover])
    assert np.array_equal(m1.body_mass[~rover], m0.body_mass[~rover])
    assert math.isclose(m1.body_subtreemass[m1.body("chassis").id], 1.15 * m0.body_subtreemass[m0.body("chassis").id])
    assert np.array_equal(m1.geom_friction, m0.geom_friction)
    assert not np.array_equal(_qpos_after(world), _qpos_after(nominal)), "a heavier rover drives differently"


def test_actuation_noise_is_seeded_per_action_and_replays_from_a_snapshot() -> None:
    noisy = Rover(FIELD, world=WorldPhysics(actuation_noise=0.05, seed=3))
    first = _qpos_after(noisy)
    assert np.array_equal(_qpos_after(Rover(FIELD, world=WorldPhysics(actuation_noise=0.05, seed=3))), first)
    assert not np.array_equal(_qpos_after(Rover(FIELD, world=WorldPhysics(actuation_noise=0.05, seed=4))), first)
    noisy.reset()
    noisy.apply("forward")
    ctrl = noisy.sim.data.ctrl.copy()
    assert len(set(ctrl.round(12))) == 4 and np.all(np.abs(ctrl / 3.0 - 1) < 0.3), "each wheel its own factor"
    snap = noisy.snapshot()
    after = noisy.apply("forward")
    noisy.restore(snap)
    assert noisy.apply("forward") == after, "the noise is a function of the action's index: a replay draws it again"


def test_each_field_draws_its_own_noise_from_the_seed() -> None:
    world = WorldPhysics(actuation_noise=0.05, seed=1)
    assert world.for_field("a") == world.for_field("a") != world.for_field("b")
    assert world.for_field("a") != WorldPhysics(actuation_noise=0.05, seed=2).for_field("a")
    assert WorldPhysics(friction_scale=0.8).for_field("a") == WorldPhysics(friction_scale=0.8), "no noise, no seed"


@pytest.mark.parametrize(
    "kwargs",
    [{"friction_scale": 0.0}, {"friction_scale": math.nan}, {"mass_scale": 11.0}, {"mass_scale": math.inf},
     {"actuation_noise": -0.01}, {"actuation_noise": 1.5}, {"seed": -1}],
)  # fmt: skip
def test_out_of_range_worlds_are_refused(kwargs: dict[str, float]) -> None:
    (name,) = kwargs
    with pytest.raises(ValueError, match=rf"WorldPhysics\.{name} must be a (whole )?number"):
        WorldPhysics(**kwargs)  # type: ignore[arg-type]


def test_the_description_and_record_name_the_gap() -> None:
    gap = WorldPhysics(0.8, 1.15, 0.05, 2)
    assert gap.describe() == "world friction × 0.8, rover mass × 1.15, actuation noise 5% per wheel per action (seed 2)"
    assert WorldPhysics(**gap.to_json()) == gap
