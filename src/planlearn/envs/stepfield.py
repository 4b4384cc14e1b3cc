"""``planlearn/StepField-v0`` and ``planlearn/StepFieldRaw-v0``: the rover crossing a step field.

One step is one of the paper's eight one-second actions (``Rover.apply``). The observation is what the cloned
controller sees — the region plane-fit features of the range image plus pitch and roll
(:mod:`planlearn.terrain.learning.features`) — or, for the raw variant, the range image itself. The terrain is a seeded
random step field drawn at every ``reset(seed=)``, or a fixed field given to the constructor.
``docs/envs.md`` has the tables.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from planlearn.envs.camera import CameraConfig, EnvCamera
from planlearn.terrain.learning.features import FeatureConfig, FeatureExtractor
from planlearn.terrain.learning.sensing import sense
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.rover import ACTION_NAMES, Outcome, Pose, Rover, RoverConfig, Status
from planlearn.terrain.world.stepfield import FieldConfig, StepField, generate, read_csv

OBSERVATIONS = ("features", "range_image")
# Outcomes that end an episode, and those that cost the failure penalty. A physics failure ends the episode
# without a penalty: it is the simulator's fault, not the policy's. The rover's own TIMEOUT is a truncation.
_TERMINAL = frozenset({Status.SUCCESS, Status.FLIPPED, Status.STUCK, Status.LEFT_FIELD, Status.PHYSICS})
_PENALISED = frozenset({Status.FLIPPED, Status.STUCK, Status.LEFT_FIELD})


@dataclass(frozen=True)
class StepFieldConfig:
    """The environment's knobs; every field can be given to ``gymnasium.make`` as a keyword."""

    observation: str = "features"
    """What the policy observes: ``features`` (the cloned controller's, with a mask of which are present) or
    ``range_image`` (metres per pixel)."""
    patterns: tuple[str, ...] = ("random",)
    """A reset draws one of these topographies uniformly (``PATTERNS``)."""
    field_config: FieldConfig = field(default_factory=FieldConfig)
    """The random fields' shape: pallet size, post width, height unit, tallest post."""
    rover: RoverConfig = field(default_factory=RoverConfig)
    """The rover's action timing, start and outcome limits, and its range imager."""
    features: FeatureConfig = field(default_factory=FeatureConfig)
    """With ``features``: which regions and features."""
    progress_weight: float = 10.0
    """Reward per metre gained along the field (x); a crossing is worth about 21."""
    success_bonus: float = 10.0
    """Reward on reaching the goal line (the rover's centre 0.3 m past the last row)."""
    failure_penalty: float = 10.0
    """Penalty on flipping, getting stuck (no progress for 5 s) or leaving the field's sides."""
    missing_fill: float = 0.0
    """With ``features``: the value of a missing feature (its mask entry is then 0), within ±π."""
    no_return_m: float = 0.0
    """With ``range_image``: the value of a pixel without a return (metres; valid ranges are at least 0.3 m)."""
    camera: CameraConfig = field(
        default_factory=lambda: CameraConfig(distance_m=2.0, elevation_deg=-25.0, azimuth_deg=20.0)
    )
    """The ``rgb_array`` frames: behind and a little to the right of the rover, looking along +x over the field."""

    def __post_init__(self) -> None:
        if self.observation not in OBSERVATIONS:
            raise ValueError(f"unknown observation {self.observation!r}; known: {', '.join(OBSERVATIONS)}")
        if not self.patterns:
            raise ValueError("patterns must name at least one step-field pattern")
        if not abs(self.missing_fill) <= math.pi:  # inside every feature's bound, so it survives the clip
            raise ValueError(f"missing_fill must lie in [-π, π], got {self.missing_fill}")
        if not 0.0 <= self.no_return_m <= self.rover.imager.max_range_m:
            raise ValueError(f"no_return_m must lie in [0, {self.rover.imager.max_range_m}] m")


class StepFieldEnv(gym.Env[np.ndarray, np.int64]):
    """Cross the step field (+x) without flipping, sticking or driving off its sides. See ``docs/envs.md``.

    Args:
        render_mode: ``"rgb_array"`` for ``render()`` frames; None: no frames.
        field: a fixed field for every episode, or the path of its CSV; None: a seeded random field per reset.
        config: the environment's settings; None: the defaults.
        **overrides: fields of ``StepFieldConfig`` replacing the config's (``gymnasium.make`` passes its keywords
            here; ``patterns`` may be one name, ``camera`` a plain mapping).

    Raises:
        ValueError: an unknown render mode, pattern or observation, or a bad setting.
        InputError: a field CSV that cannot be read.

    Attributes:
        rover: the rover of the current episode (None before the first reset).
        field: the current episode's field.
        fixed_field: the field given to the constructor, if any.
        observation_names: what each entry of a ``features`` observation is (empty for the range image).
        action_names: the eight actions, by index.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 1}  # noqa: RUF012 - Gymnasium's class attribute

    def __init__(
        self,
        render_mode: str | None = None,
        field: StepField | str | Path | None = None,
        config: StepFieldConfig | None = None,
        **overrides: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if "patterns" in overrides and isinstance(overrides["patterns"], str):
            overrides["patterns"] = (overrides["patterns"],)
        if isinstance(overrides.get("camera"), Mapping):  # plain kwargs from gymnasium.make
            overrides["camera"] = CameraConfig(**overrides["camera"])
        self.config = cfg = replace(config or StepFieldConfig(), **overrides)
        self.render_mode = render_mode
        # A CSV path is accepted so that a fixed field can be named in gymnasium.make kwargs.
        self.fixed_field = read_csv(field) if isinstance(field, str | Path) else field
        unknown = [name for name in cfg.patterns if name not in PATTERNS]
        if unknown:  # fail at construction, not at the first reset
            raise ValueError(f"unknown step-field patterns {unknown}; known: {', '.join(PATTERNS)}")
        self.action_space: spaces.Discrete = spaces.Discrete(len(ACTION_NAMES))
        self.action_names = ACTION_NAMES
        imager = cfg.rover.imager
        if cfg.observation == "features":
            self._extractor: FeatureExtractor | None = FeatureExtractor(cfg.features)
            names = self._extractor.names
            self.observation_names: tuple[str, ...] = (*names, *(f"present.{n}" for n in names))
            bound = np.array([_feature_bound(n, imager.max_range_m) for n in names])
            low = np.concatenate([-bound, np.zeros(len(names))]).astype(np.float32)
            high = np.concatenate([bound, np.ones(len(names))]).astype(np.float32)
            self.observation_space = spaces.Box(low, high, dtype=np.float32)
        else:
            self._extractor = None
            self.observation_names = ()  # pixels: row-major (height_px, width_px)
            self.observation_space = spaces.Box(
                0.0, imager.max_range_m, shape=(imager.height_px, imager.width_px), dtype=np.float32
            )
        self._low = self.observation_space.low.astype(np.float64)
        self._high = self.observation_space.high.astype(np.float64)
        self.rover: Rover | None = None
        self.field: StepField | None = None
        self._field_info: dict[str, Any] = {}
        self._progress_m = 0.0
        self._previous_pose: Pose | None = None  # the tracked pose before the last action (tracker features)
        self._camera = EnvCamera("chassis", cfg.camera)

    # ---- API ------------------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """A new episode on a seeded random field (drawn from the env's RNG), or on the fixed field.

        Args:
            seed: seeds the env's RNG (Gymnasium's convention); None: carry on with it.
            options: ``{"field": StepField}`` runs this one episode on the given field.

        Returns:
            The observation and an info dict: the field's ``pattern`` and ``field_seed`` and the outcome's values
            (``status``, ``pose``, ``pitch_rad``, ``progress_m`` …).

        Raises:
            TypeError: ``options["field"]`` is not a ``StepField``.
        """
        super().reset(seed=seed)
        options = options or {}
        if "field" in options:
            terrain, info = options["field"], {"pattern": "given", "field_seed": -1}
        elif self.fixed_field is not None:
            terrain, info = self.fixed_field, {"pattern": "fixed", "field_seed": -1}
        else:
            patterns = self.config.patterns
            pattern = patterns[int(self.np_random.integers(len(patterns)))]
            field_seed = int(self.np_random.integers(2**31 - 1))
            terrain = generate(pattern, field_seed, self.config.field_config)
            info = {"pattern": pattern, "field_seed": field_seed}
        if not isinstance(terrain, StepField):
            raise TypeError(f"a field must be a StepField, got {type(terrain).__name__}")
        if self.rover is None or self.field is not terrain:
            # Compiling a field's scene takes a few ms; reusing the rover keeps fixed-field episodes cheaper still.
            self.rover = Rover(terrain, self.config.rover)
            self.field = terrain
        outcome = self.rover.reset()
        self._field_info = info
        self._progress_m = outcome.progress_m
        self._previous_pose = None
        return self._observe(), {**info, **_outcome_info(outcome)}

    def step(self, action: int | np.integer) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Drive one of the eight one-second actions.

        Args:
            action: the action's index in ``action_names``.

        Returns:
            The observation, the reward, whether the episode terminated (success, a failure or bad physics), whether
            it was truncated (the rover's time limit), and an info dict of the reward's terms, the field's and the
            outcome's values and the ``action``'s name.

        Raises:
            RuntimeError: no episode was started, or it is over (``reset()`` first).
            ValueError: an action outside the eight.
        """
        if self.rover is None:
            raise RuntimeError("call reset() before step()")
        if self.rover.done:  # the rover would repeat its final outcome, and its bonus or penalty with it
            raise RuntimeError(f"the episode is over ({self.rover.observe().status.value}); call reset()")
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an int in [0, {self.action_space.n}), got {action!r}")
        cfg = self.config
        self._previous_pose = self.rover.pose()
        outcome = self.rover.apply(int(action))
        advance = outcome.progress_m - self._progress_m
        if not math.isfinite(advance):  # only after a physics failure
            advance = 0.0
        else:
            self._progress_m = outcome.progress_m
        terms = {
            "reward_progress": cfg.progress_weight * advance,
            "reward_success": cfg.success_bonus if outcome.status is Status.SUCCESS else 0.0,
            "reward_failure": -cfg.failure_penalty if outcome.status in _PENALISED else 0.0,
        }
        reward = float(sum(terms.values()))
        terminated = outcome.status in _TERMINAL
        truncated = outcome.status is Status.TIMEOUT
        info = {**terms, **self._field_info, **_outcome_info(outcome), "action": ACTION_NAMES[int(action)]}
        return self._observe(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """A frame of the rover now, from a camera following its chassis.

        Returns:
            An RGB image (height × width × 3, uint8); None, with a warning, without a render mode.

        Raises:
            RuntimeError: no episode was started.
        """
        return self._camera.render(self.render_mode, self.rover.sim if self.rover is not None else None)

    def close(self) -> None:
        """Release the renderer (and its GL context), if a frame made one."""
        self._camera.close()

    # ---- helpers --------------------------------------------------------------------------------------------
    def _observe(self) -> np.ndarray:
        assert self.rover is not None
        # The imager's noise (off by default) is drawn from the env's RNG, so seeded episodes stay reproducible.
        if self._extractor is None:
            image = self.rover.range_image(self.np_random)
            obs = np.where(image.valid, image.range_m, self.config.no_return_m)
        else:
            # sensed exactly as the training examples and the cloned controller sense, so that a policy trained
            # here sees what the tree sees
            values = sense(self.rover, self._extractor, self._previous_pose, self.np_random)
            present = np.isfinite(values)
            obs = np.concatenate([np.where(present, values, self.config.missing_fill), present])
        return np.clip(np.nan_to_num(obs, nan=0.0), self._low, self._high).astype(np.float32)


def _feature_bound(name: str, max_range_m: float) -> float:
    """Symmetric bound of a feature, from its unit suffix: angles within ±π, lengths within the imager's range."""
    if name.endswith("_rad"):
        return math.pi
    if name.endswith("_m"):
        return max_range_m
    raise ValueError(f"feature {name!r} has no unit suffix (_m or _rad) to bound it by")


def _outcome_info(outcome: Outcome) -> dict[str, Any]:
    """The outcome as plain values: comparable with ==, so that Gymnasium's determinism check can compare infos."""
    pose, attitude = outcome.pose, outcome.attitude
    return {
        "status": outcome.status.value,
        "detail": outcome.detail,
        "pose": {"x_m": pose.x_m, "y_m": pose.y_m, "yaw_rad": pose.yaw_rad},
        "pitch_rad": attitude.pitch_rad,
        "roll_rad": attitude.roll_rad,
        "progress_m": outcome.progress_m,
        "time_s": outcome.time_s,
        "actions": outcome.actions,
    }
