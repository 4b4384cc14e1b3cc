"""The one controller registry and the run loop every closed-loop run goes through."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.terrain.control.envisage import EnvisageConfig
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.control.policies import (
    CONTROLLERS,
    DEFAULT_CONTROLLERS,
    ActionSequence,
    NoPathError,
    PolicyOptions,
    TreePolicy,
    always_forward,
    drive,
    drive_run,
    make_controller,
)
from planlearn.terrain.learning.features import REGIONS, FeatureConfig
from planlearn.terrain.world.rover import ACTION_NAMES, Rover
from planlearn.terrain.world.stepfield import StepField, generate


@pytest.fixture(scope="module")
def rover() -> Rover:
    return Rover(generate("random", 4))


def test_the_registry_names_the_five_controllers_and_refuses_others(rover: Rover, small_tree) -> None:
    assert list(CONTROLLERS) == ["tree", "instructor", "envisage", "always-forward", "random"]
    assert set(DEFAULT_CONTROLLERS) == set(CONTROLLERS) - {"envisage"}, "envisage is asked for by name"
    options = PolicyOptions(model=small_tree, instructor=InstructorConfig(budget=30), field_id="random-s4",
                            envisage=EnvisageConfig(lazy_budget=12))  # fmt: skip
    for name in CONTROLLERS:
        controller = make_controller(name, rover, options)
        assert controller(rover) in ACTION_NAMES and isinstance(controller.figures(), dict)
    with pytest.raises(ValueError, match="unknown controller 'dijkstra'; known: tree, instructor"):
        make_controller("dijkstra", rover)
    with pytest.raises(ValueError, match="needs a model"):
        make_controller("tree", rover)


def test_the_run_loop_sees_the_state_before_each_action(rover: Rover) -> None:
    seen = []
    run = drive_run(rover, always_forward, on_action=lambda before, action, outcome: seen.append((before, action)))
    assert run.final.done and len(seen) == len(run.actions) == len(run.outcomes)
    assert len(run.poses) == len(run.actions) + 1 and run.poses[0] == run.start.pose
    # the snapshot before an action replays it bit for bit: the hook can film or label exactly that state
    before, action = seen[2]
    rover.restore(before)
    assert rover.apply(action) == run.outcomes[2]
    assert drive(rover, always_forward) == run.final, "the same run again from a reset"


def test_max_actions_stops_a_run_early(rover: Rover) -> None:
    run = drive_run(rover, always_forward, max_actions=2)
    assert len(run.actions) == 2 and not run.final.done


def test_random_is_seeded_by_the_seed_and_the_field(rover: Rover) -> None:
    def actions(seed: int, field_id: str) -> tuple[str, ...]:
        return drive_run(rover, make_controller("random", rover, PolicyOptions(seed=seed, field_id=field_id))).actions

    assert actions(1, "a") == actions(1, "a")
    assert actions(1, "a") != actions(1, "b") and actions(1, "a") != actions(2, "a")


def test_the_instructor_drives_its_path_or_says_it_found_none() -> None:
    short = Rover(StepField(np.zeros((2, 12))))
    controller = make_controller("instructor", short, PolicyOptions(instructor=InstructorConfig(budget=50)))
    run = drive_run(short, controller)
    assert run.final.success and run.actions == ("forward",) * 4
    assert controller.figures()["expanded"] > 0
    far = Rover(generate("random", 0))
    with pytest.raises(NoPathError, match=r"no path \(budget after 1 expansions\)") as caught:
        make_controller("instructor", far, PolicyOptions(instructor=InstructorConfig(budget=1)))
    assert caught.value.found.expanded == 1


def test_a_fixed_sequence_refuses_unknown_actions_and_the_tree_checks_its_features(small_tree) -> None:
    with pytest.raises(ValueError, match="unknown actions"):
        ActionSequence(["forward", "jump"])
    fewer = FeatureConfig(regions=tuple(REGIONS.values())[:3])
    with pytest.raises(ValueError, match="other features"):
        TreePolicy(small_tree, fewer)
