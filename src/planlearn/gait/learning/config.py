"""What one learning attempt depends on, besides its seed: :class:`GaitConfig`, and its JSON form; what a comparison
of learners (``gait compare``) runs: :class:`CompareConfig`.

Every gait result file records the configuration its attempts were made with (``"config"``), and a resumed run
compares it with its own (:func:`planlearn.gait.learning.results.setting_differences`). ``to_json`` leaves out the
settings that are at the values files written before they existed had (the robot, the realism, the learner, the
start), so those files still resume.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from planlearn.config import check_knobs, knob
from planlearn.formats import JsonObject
from planlearn.gait.language.domain import DEFAULT_DOMAIN
from planlearn.gait.learning.hillclimb import HillClimbConfig
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER, OPTIMIZERS, check_optimizers
from planlearn.gait.learning.results import BOOLEAN, COUNT, NUMBER, TEXT, checked
from planlearn.gait.planning.search_spaces import SPACES, check_space_names
from planlearn.gait.robots.realism import RealismConfig
from planlearn.gait.robots.registry import DEFAULT_ROBOT, robot_spec

CONFIG_SCHEMA: JsonObject = {
    "type": "object",
    "properties": {
        **dict.fromkeys(("domain_path", "optimizer", "robot"), TEXT),
        **dict.fromkeys(("constrained", "tie_prefix", "symmetric"), BOOLEAN),
        **dict.fromkeys(("margin", "target_m", "time_limit_s", "mass_scale", "friction_scale", "perturb_sd"), NUMBER),
        "max_depth": COUNT,
        "hill": {
            "type": "object",
            "properties": {
                "max_trials": COUNT,
                "noise_frac": NUMBER,
                "max_redraws": COUNT,
                "restart_after": {"type": ["integer", "null"], "description": "an integer or null"},
            },
            "description": "the hill climber's settings (an object)",
        },
        "realism": {"type": "object", "description": "the realism's settings (an object)"},
        "start": {"type": "object", "additionalProperties": NUMBER, "description": "parameter names and numbers"},
    },
    "description": "the configuration (an object)",
}
"""What a result file's ``"config"`` may hold (other keys are ignored)."""


@dataclass(frozen=True)
class GaitConfig:
    """Everything one learning attempt depends on, besides its seed.

    The planning settings (``domain_path``, ``max_depth``, ``margin``, ``tie_prefix``, ``symmetric``, ``robot``)
    decide the attempt's :class:`~planlearn.gait.learning.attempt.GaitProblem`; the rest decide its trials and its
    learner.

    Examples:
        >>> GaitConfig.for_robot("quadruped").target_m
        0.3
    """

    domain_path: str = str(DEFAULT_DOMAIN)
    """The action-domain file the plan is found in (the robot's own by default: the biped's is walking.domain)."""
    max_depth: int = knob(24, low=1, high=1000)
    """The depth bound of the loop-finding search, in actions."""
    margin: float = knob(1e-3, above=0.0, high=1.0)
    """How far inside a strict inequality the bounds stay (a strict constraint made closed)."""
    constrained: bool = True
    """Learn in the space the plan's constraints bound; off: the ablation, every plan parameter independent within
    its joint range."""
    tie_prefix: bool = True
    """The run-up into the loop uses the loop's own parameters."""
    symmetric: bool = True
    """Mirror-image actions (a left and a right step) share their parameters."""
    target_m: float = knob(0.5, above=0.0, high=100.0)
    """The distance that makes a trial a success, metres (the robot's own by default)."""
    time_limit_s: float = knob(60.0, above=0.0, high=3600.0)  # a robot description's own limit for a trial
    """Simulated seconds before a trial fails (the robot's own by default)."""
    mass_scale: float = knob(1.0, low=0.1, high=10.0)
    """Every body mass of the robot × this."""
    friction_scale: float = knob(1.0, low=0.1, high=10.0)
    """Every friction coefficient × this."""
    perturb_sd: float = knob(0.0, low=0.0, high=1.0)
    """Each attempt's masses and frictions × a random factor of this relative standard deviation (0: none)."""
    hill: HillClimbConfig = field(default_factory=HillClimbConfig)
    """The trial budget and the hill climber's settings."""
    realism: RealismConfig = field(default_factory=RealismConfig)
    """Servo and sensor realism, pushes and tilts (off by default)."""
    optimizer: str = DEFAULT_OPTIMIZER
    """The learner: a name of the learner registry (hill-climb, random, cma-es, tpe, tpe-centred, gp)."""
    start: tuple[tuple[str, float], ...] | None = None
    """The first trial's parameters by name (the space's free ones, e.g. the best of a run on another robot); None:
    the learner's own first point."""
    robot: str = DEFAULT_ROBOT
    """The robot: a name of the robot registry or a robot description file."""

    def __post_init__(self) -> None:
        check_knobs(self)

    @classmethod
    def for_robot(cls, robot: str, **settings: Any) -> GaitConfig:
        """A configuration on ``robot`` whose domain, target and time limit default to the robot's own.

        Args:
            robot: a name of :data:`~planlearn.gait.robots.registry.ROBOTS` or a robot description file.
            **settings: any other fields of the configuration.

        Returns:
            The configuration.

        Raises:
            InputError: ``robot`` is neither a registered robot nor a readable description.
        """
        spec = robot_spec(robot)
        settings.setdefault("domain_path", spec.domain)
        settings.setdefault("target_m", spec.target_m)
        settings.setdefault("time_limit_s", spec.time_limit_s)
        return cls(robot=robot, **settings)

    @classmethod
    def from_json(cls, obj: Any) -> GaitConfig:
        """The configuration :meth:`to_json` wrote (other keys ignored), so a file's trials are replayed as run.

        Args:
            obj: the ``"config"`` object of a result file.

        Returns:
            The configuration; a learner not recorded is the hill climber's (``to_json`` leaves it out).

        Raises:
            FormatError: ``obj`` is not an object, or a setting has the wrong type (the message names it).
            TypeError: a setting the hill climber or the realism does not have.
            ValueError: a setting has a value its field refuses.
        """
        known = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in checked(obj, CONFIG_SCHEMA).items() if k in known}
        values.setdefault("optimizer", "hill-climb")
        if isinstance(values.get("hill"), Mapping):
            values["hill"] = HillClimbConfig(**values["hill"])
        if "realism" in values:
            values["realism"] = RealismConfig.from_json(values["realism"])
        if isinstance(values.get("start"), Mapping):
            values["start"] = tuple((str(k), float(v)) for k, v in values["start"].items())
        return cls(**values)

    @classmethod
    def defaults_json(cls) -> JsonObject:
        """What a file that does not record a setting had.

        Returns:
            Every setting at its default, but the learner: a file without one is the hill climber's (``to_json``
            leaves it out).
        """
        return dataclasses.asdict(cls(optimizer="hill-climb"))

    def to_json(self) -> JsonObject:
        """The configuration as a result file records it.

        Returns:
            Every field, but the robot, the realism, the learner and the start only when they are not the cycloid,
            off, the hill climber and none.
        """
        d = dataclasses.asdict(self)
        if self.robot == DEFAULT_ROBOT:
            del d["robot"]
        if not self.realism.enabled:
            del d["realism"]
        if self.optimizer == "hill-climb":
            del d["optimizer"]
        if self.start is None:
            del d["start"]
        else:
            d["start"] = dict(self.start)
        return d


def cell_name(optimizer: str, space: str) -> str:
    """A cell's name.

    Args:
        optimizer: the cell's learner.
        space: the cell's search space.

    Returns:
        ``"tpe/constrained"``.
    """
    return f"{optimizer}/{space}"


@dataclass(frozen=True)
class CompareConfig:
    """A comparison: the learners, the spaces, the trial budget of every attempt, and the gait configuration (the
    robot, the trial and the hill climber's settings; its own learner is not used).

    Raises:
        OptionError: an unknown learner or space, or a learner whose package is missing.
    """

    optimizers: tuple[str, ...] = knob(("hill-climb", "random", "cma-es", "tpe", "tpe-centred"),
                                       choices=tuple(OPTIMIZERS))  # fmt: skip
    """The learners compared, each on every space (gp needs torch)."""
    spaces: tuple[str, ...] = knob(("constrained", "symmetric", "box"), choices=tuple(SPACES))
    """The search spaces each learner searches: constrained (the plan's), symmetric (only the plan's mirror-image and
    run-up ties), box (every plan parameter independent within its joint range)."""
    max_trials: int = knob(150, low=1, high=1_000_000)
    """The trial budget of every attempt (trials)."""
    gait: GaitConfig = field(default_factory=GaitConfig)
    """The robot, the trial and the hill climber's settings every attempt shares."""

    def __post_init__(self) -> None:
        check_optimizers(self.optimizers)
        check_space_names(self.spaces)
        check_knobs(self)

    @property
    def cells(self) -> list[str]:
        """Every cell's name, learner by learner."""
        return [cell_name(o, s) for o in self.optimizers for s in self.spaces]

    def shared(self) -> GaitConfig:
        """What every attempt shares, as the file records it.

        Returns:
            The gait configuration with the budget as the hill climber's and the hill climber as its learner (each
            cell names its own).
        """
        hill = dataclasses.replace(self.gait.hill, max_trials=self.max_trials)
        return dataclasses.replace(self.gait, hill=hill, optimizer="hill-climb")

    def settings(self) -> JsonObject:
        """The settings the file records and a resume compares.

        Returns:
            ``shared()`` as JSON.
        """
        return self.shared().to_json()
