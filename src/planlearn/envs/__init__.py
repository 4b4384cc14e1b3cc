"""Gymnasium environments for the two robots, with their ids and episode limits in one registry.

Importing this package registers the ids below with Gymnasium (idempotently)::

    import gymnasium as gym
    import planlearn.envs  # noqa: F401  (registers the ids)

    env = gym.make("planlearn/BipedWalk-v0")

``gym.make("planlearn.envs:planlearn/StepField-v0")`` does the import itself. The environment classes live in
``planlearn.envs.biped`` and ``planlearn.envs.stepfield``; they are imported lazily so that registering
the ids costs nothing and a broken optional piece cannot stop the other robot's environment from loading.
``docs/envs.md`` documents the spaces, rewards and limits.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import gymnasium

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.envs.biped import BipedWalkConfig, BipedWalkEnv
    from planlearn.envs.stepfield import StepFieldConfig, StepFieldEnv


@dataclass(frozen=True)
class EnvEntry:
    """What ``gymnasium.register`` needs for one id: the class, the episode limit and fixed constructor kwargs."""

    entry_point: str
    """The environment class, as ``module:Class``."""
    max_episode_steps: int
    """The episode limit (steps; Gymnasium's ``TimeLimit`` truncates there)."""
    kwargs: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    """Constructor keywords fixed for this id."""
    description: str = ""
    """What the id is, in words."""


# The one registry. Episode limits: the biped's 400 steps of 50 ms are 20 s, ample for the paper's 50 cm walk (the
# learned gaits cover it in well under that); the rover's 60 one-second actions are about three times what the A*
# instructor needs to cross one pallet, and half the rover's own 120 s time limit, so the TimeLimit wrapper
# (truncation) always ends an over-long episode before the rover reports a timeout.
REGISTRY: Mapping[str, EnvEntry] = MappingProxyType(
    {
        "planlearn/StepField-v0": EnvEntry(
            "planlearn.envs.stepfield:StepFieldEnv",
            60,
            MappingProxyType({"observation": "features"}),
            "rover on a seeded random step field; Discrete(8) actions; region plane-fit features + pitch/roll",
        ),
        "planlearn/StepFieldRaw-v0": EnvEntry(
            "planlearn.envs.stepfield:StepFieldEnv",
            60,
            MappingProxyType({"observation": "range_image"}),
            "as StepField-v0, observing the raw range image (no return = 0.0)",
        ),
        "planlearn/BipedWalk-v0": EnvEntry(
            "planlearn.envs.biped:BipedWalkEnv",
            400,
            MappingProxyType({}),
            "the biped under joint-position control, 50 ms steps, foot-pad forces observed",
        ),
    }
)
"""Every environment id, with its entry point, episode limit and fixed keywords."""


def register_envs() -> tuple[str, ...]:
    """Register every id in ``REGISTRY`` with Gymnasium (importing ``planlearn.envs`` does).

    Ids already registered to the same class are left alone, so a second call, or a re-import, neither warns nor
    replaces a spec someone has since looked up.

    Returns:
        The ids.
    """
    for env_id, entry in REGISTRY.items():
        existing = gymnasium.registry.get(env_id)
        if existing is not None and existing.entry_point == entry.entry_point:
            continue
        gymnasium.register(
            id=env_id,
            entry_point=entry.entry_point,
            max_episode_steps=entry.max_episode_steps,
            kwargs=dict(entry.kwargs),
        )
    return tuple(REGISTRY)


register_envs()

_EXPORTS = {
    "BipedWalkEnv": "planlearn.envs.biped",
    "BipedWalkConfig": "planlearn.envs.biped",
    "StepFieldEnv": "planlearn.envs.stepfield",
    "StepFieldConfig": "planlearn.envs.stepfield",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)


__all__ = [
    "REGISTRY",
    "BipedWalkConfig",
    "BipedWalkEnv",
    "EnvEntry",
    "StepFieldConfig",
    "StepFieldEnv",
    "register_envs",
]
