"""Online identification: the candidate physics that best replay the rover's tracked motion win, from its own
motion only."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.terrain.control.identification import IdentifyConfig, PhysicsIdentifier, PhysicsSetter
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.stepfield import StepField

FLAT = StepField(np.zeros((3, 6)))
GRID = IdentifyConfig(friction_scales=(0.7, 1.0), mass_scales=(1.0,), min_actions=1)


def _identify(world: WorldPhysics, actions: tuple[str, ...]) -> PhysicsIdentifier:
    truth, model = Rover(FLAT, world=world), Rover(FLAT)
    identifier = PhysicsIdentifier(GRID)
    for action in actions:
        before = truth.snapshot()
        truth.apply(action)
        identifier.update(model, before, action, tracked=truth.pose())
    return identifier


def test_a_slippery_world_is_recognised_from_how_the_rover_turns() -> None:
    identifier = _identify(WorldPhysics(friction_scale=0.7), ("spin-left", "forward-right"))
    assert identifier.best == WorldPhysics(friction_scale=0.7)
    assert identifier.errors_m2[1] < identifier.errors_m2[0], "the slippery candidate predicts better"


def test_in_the_nominal_world_the_nominal_model_is_exact_and_kept() -> None:
    identifier = _identify(NOMINAL_WORLD, ("spin-left", "forward"))
    assert identifier.best == NOMINAL_WORLD and identifier.errors_m2[0] < 1e-20  # the replay is the world's own


def test_the_nominal_model_is_kept_until_enough_motion_is_seen() -> None:
    identifier = PhysicsIdentifier(IdentifyConfig(min_actions=3))
    identifier.errors_m2[1:] = -1.0  # whatever the scores, too little evidence
    identifier.replayed = 2
    assert identifier.best == NOMINAL_WORLD


def test_the_setter_writes_scales_from_the_nominal_and_back() -> None:
    rover = Rover(FLAT)
    model = rover.sim.model
    friction, mass = model.geom_friction.copy(), model.body_mass.copy()
    setter = PhysicsSetter(rover)
    setter.set(WorldPhysics(friction_scale=0.5, mass_scale=2.0))
    assert np.allclose(model.geom_friction[:, 0], 0.5 * friction[:, 0])
    assert model.body_mass.sum() > mass.sum()
    setter.set(NOMINAL_WORLD)
    assert np.array_equal(model.geom_friction, friction) and np.array_equal(model.body_mass, mass)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"friction_scales": (0.8, 0.9)}, "includes 1.0"),
        ({"mass_scales": ()}, "non-empty"),
        ({"friction_scales": (1.0, 50.0)}, "friction_scale"),
        ({"min_actions": -1}, "min_actions"),
        ({"level_deg": 0.0}, "level_deg"),
    ],
)
def test_bad_grids_are_refused_by_name(change: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        IdentifyConfig(**change)


def test_actions_on_a_slope_are_not_replayed() -> None:
    # the world is slippery, but the rover reports it is tilted: the action is left out, the nominal model stays
    from planlearn.terrain.world.sensors import Attitude

    truth, model = Rover(FLAT, world=WorldPhysics(friction_scale=0.7)), Rover(FLAT)
    identifier = PhysicsIdentifier(GRID)
    before = truth.snapshot()
    truth.apply("spin-left")
    tilted = Attitude(pitch_rad=0.0, roll_rad=0.3)
    assert identifier.update(model, before, "spin-left", truth.pose(), attitude=tilted) == NOMINAL_WORLD
    assert identifier.replayed == 0 and not identifier.errors_m2.any()
    identifier.update(model, before, "spin-left", truth.pose(), attitude=truth.attitude())
    assert identifier.replayed == 1 and identifier.best == WorldPhysics(friction_scale=0.7)
