"""The controllers that drive the rover — the one registry — and the closed-loop run they drive.

A controller is a policy ``rover -> action name`` made for one run on one field by a factory of
:data:`CONTROLLERS`:

* ``tree``: the learned situation-action rules — range image + attitude → features → tree → action;
* ``instructor``: the A* instructor searches the field first (simulator outcomes only), then drives its path;
  a search that finds none raises :class:`NoPathError`. It searches the nominal model (``planning_rover``): a
  world with other physics (``WorldPhysics``) drives the path open loop, and the run may end where the path does;
* ``envisage``: maps the field from its own range images and, before every action, searches with the A*
  instructor in a MuJoCo model of its map (``planlearn.terrain.control.envisage``); the tree, if given, is its
  prior;
* ``always-forward``: the baseline that shows how hard a field is;
* ``random``: uniform over the eight actions, seeded by ``PolicyOptions.seed`` and the field id, so the same field
  and seed give the same run wherever it is driven (evaluation, filming).

:func:`drive_run` applies a policy until the run ends, recording every outcome; ``on_action`` sees the snapshot
before each action, the action and its outcome (how a video films the frames within each one-second action).
Evaluation, filming and DAgger all drive through it. A policy that has no action left (a fixed sequence driven to
its end before the run ended) raises :class:`OutOfActions`, which ends the run there, still running.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from planlearn.errors import PlanlearnError
from planlearn.terrain.control.envisage import EnvisageConfig, EnvisagePolicy
from planlearn.terrain.control.instructor import Instructor, InstructorConfig, InstructorResult
from planlearn.terrain.learning.features import FeatureConfig, FeatureExtractor
from planlearn.terrain.learning.sensing import sense
from planlearn.terrain.learning.trees import TreeModel
from planlearn.terrain.world.rover import ACTION_NAMES, Outcome, Pose, Rover, RoverSnapshot

Policy = Callable[[Rover], str]
ActionHook = Callable[[RoverSnapshot, str, Outcome], None]


# ---- the closed-loop run ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DrivenRun:
    """A closed-loop run: the outcome at the start, each action taken and the outcome after it."""

    start: Outcome
    actions: tuple[str, ...]
    outcomes: tuple[Outcome, ...]

    @property
    def final(self) -> Outcome:
        return self.outcomes[-1] if self.outcomes else self.start

    @property
    def poses(self) -> tuple[Pose, ...]:
        """The tracked pose at the start and after each action."""
        return tuple(o.pose for o in (self.start, *self.outcomes))


def drive_run(
    rover: Rover,
    policy: Policy,
    start: Outcome | None = None,
    on_action: ActionHook | None = None,
    max_actions: int | None = None,
) -> DrivenRun:
    """Apply the policy's action until the run ends (success, failure or the time limit) or ``max_actions``;
    ``start`` is the outcome the rover is at (default: reset it to the field's start)."""
    first = outcome = start or rover.reset()
    actions: list[str] = []
    outcomes: list[Outcome] = []
    while not outcome.done and (max_actions is None or len(actions) < max_actions):
        try:
            action = policy(rover)
        except OutOfActions:
            break
        before = rover.snapshot() if on_action is not None else None
        outcome = rover.apply(action)
        actions.append(action)
        outcomes.append(outcome)
        if on_action is not None and before is not None:
            on_action(before, action, outcome)
    return DrivenRun(first, tuple(actions), tuple(outcomes))


def drive(rover: Rover, policy: Policy, start: Outcome | None = None) -> Outcome:
    """Apply the policy's action until the run ends; the final outcome."""
    return drive_run(rover, policy, start).final


def always_forward(rover: Rover) -> str:
    del rover  # the baseline never looks
    return "forward"


# ---- controllers -----------------------------------------------------------------------------------------------
class Controller(Protocol):
    """A policy made for one run, with the figures it reports beside the run (JSON-able)."""

    def __call__(self, rover: Rover) -> str: ...

    def figures(self) -> dict[str, Any]: ...


@dataclass(frozen=True)
class PolicyOptions:
    """What the factories may need: the tree, the instructor's search, the features, and the random seed."""

    model: TreeModel | None = None
    instructor: InstructorConfig = field(default_factory=InstructorConfig)
    features: FeatureConfig = field(default_factory=FeatureConfig)
    seed: int = 0  # the random controller's, combined with the field id (and the envisaging rover's imager noise)
    field_id: str = ""
    envisage: EnvisageConfig = field(default_factory=EnvisageConfig)


class OutOfActions(Exception):
    """A policy has no action left (its fixed sequence is used up) though the run has not ended."""


def planning_rover(rover: Rover) -> Rover:
    """The rover a planner searches: the world's own when its physics are nominal, else a twin on the same field
    with the nominal physics, so that a gap in the world never leaks into a planner's model."""
    return rover if rover.world.nominal else Rover(rover.field, rover.config)


class NoPathError(PlanlearnError):
    """The instructor's search found no path on the field, so it has nothing to drive."""

    def __init__(self, found: InstructorResult) -> None:
        self.found = found
        super().__init__(
            f"the instructor found no path ({found.status} after {found.expanded} expansions); "
            "raise --budget or choose another field"
        )


class TreePolicy:
    """The learned controller: range image + attitude → features → tree → action. Times every decision."""

    def __init__(self, model: TreeModel, features: FeatureConfig | None = None) -> None:
        self.model = model
        self.extractor = FeatureExtractor(features or FeatureConfig())
        if tuple(self.extractor.names) != model.feature_names:
            raise ValueError("the model was trained on other features than this feature configuration extracts")
        self.decision_s: list[float] = []
        self.previous: Pose | None = None  # the pose before the last action (the tracker's advance feature)

    def reset(self) -> None:
        self.previous = None

    def __call__(self, rover: Rover) -> str:
        t0 = time.perf_counter()
        action = self.model.predict_one(sense(rover, self.extractor, self.previous))
        self.decision_s.append(time.perf_counter() - t0)
        self.previous = rover.pose()
        return action

    def figures(self) -> dict[str, Any]:
        return {"decision_ms": round(1e3 * float(np.mean(self.decision_s)), 4)} if self.decision_s else {}


class ActionSequence:
    """Drives a fixed sequence of actions (the instructor's path, or a recorded run)."""

    def __init__(self, actions: Sequence[str], figures: Mapping[str, Any] | None = None) -> None:
        unknown = sorted(set(actions) - set(ACTION_NAMES))
        if unknown:
            raise ValueError(f"unknown actions {unknown}; known: {', '.join(ACTION_NAMES)}")
        self.actions = tuple(actions)
        self._next: Iterator[str] = iter(self.actions)
        self._figures = dict(figures or {})

    def __call__(self, rover: Rover) -> str:
        try:
            return next(self._next)
        except StopIteration:
            raise OutOfActions(f"all {len(self.actions)} actions driven") from None

    def figures(self) -> dict[str, Any]:
        return dict(self._figures)


class _Plain:
    """A policy function with no figures of its own."""

    def __init__(self, policy: Policy) -> None:
        self._policy = policy

    def __call__(self, rover: Rover) -> str:
        return self._policy(rover)

    def figures(self) -> dict[str, Any]:
        return {}


def _tree(rover: Rover, options: PolicyOptions) -> Controller:
    if options.model is None:
        raise ValueError("the tree controller needs a model (--model MODEL.json)")
    return TreePolicy(options.model, options.features)


def _instructor(rover: Rover, options: PolicyOptions) -> Controller:
    found = Instructor(options.instructor).search(planning_rover(rover))
    if not found.found:
        raise NoPathError(found)
    # the search's path replays bit for bit in the nominal world: driving it there gives the outcomes it saw
    return ActionSequence(found.actions, {"expanded": found.expanded, "simulated_steps": found.simulated_steps})


def _envisage(rover: Rover, options: PolicyOptions) -> Controller:
    # the tree, when given, is its prior; it plans in models it builds from its own map with rover.config, which
    # holds no world physics: a reality gap never reaches its model
    return EnvisagePolicy(rover, options.envisage, options.model, options.features, options.seed, options.field_id)


def _always_forward(rover: Rover, options: PolicyOptions) -> Controller:
    return _Plain(always_forward)


def _random(rover: Rover, options: PolicyOptions) -> Controller:
    rng = np.random.default_rng([options.seed, zlib.crc32(options.field_id.encode())])
    return _Plain(lambda _: ACTION_NAMES[int(rng.integers(len(ACTION_NAMES)))])


ControllerFactory = Callable[[Rover, PolicyOptions], Controller]
# The one registry of controllers: evaluation, filming, the plots' re-tracing and the CLI's choices read it.
CONTROLLERS: Mapping[str, ControllerFactory] = MappingProxyType(
    {
        "tree": _tree,
        "instructor": _instructor,
        "envisage": _envisage,
        "always-forward": _always_forward,
        "random": _random,
    }
)


# What an evaluation drives when it is not told: every controller but ``envisage``, which plans before each action
# (about a second of search per one-second action) and is asked for by name (``--controllers ... envisage``).
DEFAULT_CONTROLLERS: tuple[str, ...] = ("tree", "instructor", "always-forward", "random")


def make_controller(name: str, rover: Rover, options: PolicyOptions | None = None) -> Controller:
    """The controller ``name`` for a run of ``rover`` (the instructor searches now, from the rover's start)."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
    return CONTROLLERS[name](rover, options or PolicyOptions())
