"""Sensing along a drive: the feature vector of a state (``sense``) and a replay of actions sensed before each
(``record``), and what a run on one field needs besides its controller (``FieldSetup``).

The instructor never senses (NOTES, System 1): only replays record the features the tree learns from, and the
closed-loop tree senses the same way, so a feature means the same thing in training and in driving.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from planlearn.terrain.learning.features import FeatureConfig, FeatureExtractor
from planlearn.terrain.world.rover import Outcome, Pose, Rover, RoverConfig, RoverSnapshot
from planlearn.terrain.world.sources import FieldSource


@dataclass(frozen=True)
class FieldSetup:
    """One field and how it is run: the rover's configuration and the features it senses. Every job that runs
    on a field (instruct, re-record, DAgger, evaluation, calibration) carries one."""

    source: FieldSource
    """Where the field comes from."""
    rover: RoverConfig = field(default_factory=RoverConfig)
    """The rover's action timing, start and outcome limits."""
    features: FeatureConfig = field(default_factory=FeatureConfig)
    """The features the rover senses."""

    @property
    def field_id(self) -> str:
        """The field's id."""
        return self.source.field_id

    def make_rover(self) -> Rover:
        """The rover on the field (loads or generates the field, compiles its scene).

        Returns:
            A new rover at the start.
        """
        return Rover(self.source.load(), self.rover)

    def extractor(self) -> FeatureExtractor:
        """The feature extractor of ``features``.

        Returns:
            A new extractor.
        """
        return FeatureExtractor(self.features)


@dataclass(frozen=True)
class Recording:
    """Features before each action of a driven sequence, and the outcome after it."""

    features: np.ndarray
    """The feature vector before each action, shape (steps, features)."""
    actions: tuple[str, ...]
    """The actions driven."""
    outcomes: tuple[Outcome, ...]
    """The outcome after each action."""


def sense(
    rover: Rover, extractor: FeatureExtractor, previous: Pose | None, rng: np.random.Generator | None = None
) -> np.ndarray:
    """The feature vector of the rover's current state (sensing never moves the state).

    Args:
        rover: the rover.
        extractor: turns the range image, attitude and poses into features.
        previous: the tracked pose before the last action; None at the start.
        rng: draws the imager's noise; None: a fresh generator.

    Returns:
        The features, in ``extractor.names`` order.
    """
    return extractor.extract(rover.range_image(rng), rover.attitude(), rover.pose(), previous)


def record(
    rover: Rover,
    actions: Sequence[str],
    extractor: FeatureExtractor,
    start: RoverSnapshot | None = None,
    rng: np.random.Generator | None = None,
    previous: Pose | None = None,
) -> Recording:
    """Replay ``actions`` from the start, or from a snapshot, sensing before each.

    Args:
        rover: the rover (reset or restored first).
        actions: the actions to drive, by name.
        extractor: turns what the rover senses into features.
        start: the snapshot to replay from; None: the start.
        rng: draws the imager's noise; None: a fresh generator.
        previous: the tracked pose before the action that led to ``start`` (None at the start).

    Returns:
        The features before each action and the outcome after it.
    """
    if start is None:
        rover.reset()
    else:
        rover.restore(start)
    rows, outcomes = [], []
    for name in actions:
        rows.append(sense(rover, extractor, previous, rng))
        previous = rover.pose()
        outcomes.append(rover.apply(name))
    width = len(extractor.names)
    return Recording(np.array(rows).reshape(-1, width), tuple(actions), tuple(outcomes))
