"""A reality gap never reaches a planner's model: the instructor plans the same path with and without it, and
drives that path in the world, where its outcome may differ."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.terrain.control.controllers import InstructorController
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.control.policies import ActionSequence, drive_run, planning_rover
from planlearn.terrain.world.physics import WorldPhysics
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.stepfield import StepField

GAP = WorldPhysics(friction_scale=0.8, mass_scale=1.15, actuation_noise=0.05, seed=1)


@pytest.fixture(scope="module")
def field() -> StepField:
    heights = np.full((3, 8), 0.05)
    heights[1, 3] = 0.10  # a post to climb (a short search: the test stays quick)
    return StepField(heights)


def test_a_planner_searches_the_nominal_model_never_the_worlds(field: StepField) -> None:
    nominal = Rover(field)
    assert planning_rover(nominal) is nominal, "no gap: the planner searches the world's own rover, as before"
    world = Rover(field, world=GAP)
    model = planning_rover(world)
    assert model is not world and model.world.nominal and model.field is world.field
    assert np.array_equal(model.sim.model.geom_friction, nominal.sim.model.geom_friction)
    assert np.array_equal(model.sim.model.body_mass, nominal.sim.model.body_mass)


def test_the_instructor_plans_the_same_path_with_and_without_the_gap(field: StepField) -> None:
    nominal, world = Rover(field), Rover(field, world=GAP)
    planned, under_gap = (
        InstructorController(InstructorConfig(budget=30)),
        InstructorController(InstructorConfig(budget=30)),
    )
    planned.reset(nominal, "f")
    under_gap.reset(world, "f")
    assert under_gap._path.actions == planned._path.actions and under_gap.figures() == planned.figures()
    ran_nominal, ran_world = drive_run(nominal, planned.act), drive_run(world, under_gap.act)
    assert ran_nominal.final.success, "in the nominal world the path replays to the outcome the search saw"
    assert ran_world.actions == ran_nominal.actions[: len(ran_world.actions)]
    assert ran_world.poses != ran_nominal.poses, "the world did not follow the model"


def test_a_used_up_sequence_ends_the_run_where_it_is(field: StepField) -> None:
    run = drive_run(Rover(field), ActionSequence(["forward", "spin-left"]))
    assert run.actions == ("forward", "spin-left") and not run.final.done
