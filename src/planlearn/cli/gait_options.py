"""Option helpers the gait commands share: the robot, the plan, the trial, the hill climber and the realism.

Every setting of :class:`~planlearn.gait.learning.config.GaitConfig`, its
:class:`~planlearn.gait.learning.hillclimb.HillClimbConfig` and its
:class:`~planlearn.gait.robots.realism.RealismConfig` is an option generated from the field
(``planlearn.cli.config_options``): its range, its docstring as help, its default. ``--robot`` names a robot of
``planlearn.gait.robots.registry.ROBOTS`` or a robot description file (docs/own-robot.md); for ``gait learn`` it may
also be a hardware robot file (a TOML file with a ``[bus]`` table, docs/hardware.md): :func:`robot_kind` tells which.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tomllib
from dataclasses import replace
from pathlib import Path

from planlearn.cli.config_options import (
    ConfigOptions,
    Scaled,
    add_aliases,
    add_config_options,
    config_from_args,
    given_flags,
)
from planlearn.errors import InputError, OptionError
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.hillclimb import HillClimbConfig
from planlearn.gait.learning.optimizers import OPTIMIZERS
from planlearn.gait.robots.realism import REALISM_PRESETS, RealismConfig
from planlearn.gait.robots.registry import DEFAULT_ROBOT, ROBOTS

_PLAN = ("domain_path", "max_depth", "margin", "tie_prefix", "symmetric")
_LEARNER = ("constrained", "optimizer")
_NOT_OPTIONS = ("start", "robot", "hill", "realism")  # --init-from, --robot; their own options
_FIELDS = tuple(f.name for f in dataclasses.fields(GaitConfig))

PLAN_OPTIONS = ConfigOptions(
    GaitConfig, names={"domain_path": "domain"}, omit=frozenset(_FIELDS) - set(_PLAN),
    inherit=frozenset({"domain_path"}), inherit_help="the robot's own",
)  # fmt: skip
LEARNER_OPTIONS = ConfigOptions(GaitConfig, omit=frozenset(_FIELDS) - set(_LEARNER))
TRIAL_OPTIONS = ConfigOptions(
    GaitConfig, omit=frozenset({*_PLAN, *_LEARNER, *_NOT_OPTIONS}), inherit=frozenset({"target_m", "time_limit_s"}),
    inherit_help="the robot's own",
)  # fmt: skip
HILL_OPTIONS = ConfigOptions(
    HillClimbConfig, names={"max_trials": "max-trials", "noise_frac": "noise"},
    title="the trial budget and the hill climber (the paper's learner)",
)  # fmt: skip
_DEG = math.radians(1.0)
REALISM_OPTIONS = ConfigOptions(
    RealismConfig,
    names={"force_noise_frac": "force-noise", "force_drift_sd": "force-drift", "push_dv_mps": "push-dv",
           "tilt_max_deg": "tilt-deg", "seed": "realism-seed"},
    scaled={name: Scaled(name.removesuffix("_rad").replace("_sd", "").replace("_", "-") + "-deg", _DEG, "degrees")
            for name in ("goal_step_rad", "read_step_rad", "read_noise_sd_rad", "deadband_rad", "backlash_rad")},
    inherit=frozenset(f.name for f in dataclasses.fields(RealismConfig)), inherit_help="the --robot-noise preset's",
    title="robot realism (off by default): a preset, and each effect alone",
)  # fmt: skip
# the short forms a user's scripts have used, kept: each the same as its --no- option
ALIASES = {"--unconstrained": ("constrained", False), "--asymmetric": ("symmetric", False),
           "--untied-prefix": ("tie_prefix", False)}  # fmt: skip


def add_realism_options(p: argparse.ArgumentParser) -> None:
    """Servo and sensor realism: a preset, and each effect alone (overriding the preset's value)."""
    p.add_argument("--robot-noise", choices=tuple(REALISM_PRESETS), default="off",
                   help="ax12: every effect at its documented AX-12/FSR/floor magnitude")  # fmt: skip
    add_config_options(p, REALISM_OPTIONS)


def realism_config(args: argparse.Namespace) -> RealismConfig:
    """The realism the options ask for: the preset's, with each effect given overriding it; out of range is one
    line."""
    config: RealismConfig = config_from_args(args, REALISM_OPTIONS, REALISM_PRESETS[args.robot_noise])
    return config


def robot_arg(value: str) -> str:
    """``--robot``: a registered name as it is, a description file as its absolute path (so a run records the
    same robot from any directory)."""
    if value in ROBOTS:
        return value
    path = Path(value)
    if not path.is_file():
        raise argparse.ArgumentTypeError(
            f"{value!r} is neither a robot ({', '.join(ROBOTS)}) nor a robot description file"
        )
    return str(path.resolve())


# keys only a simulated robot's description has (docs/own-robot.md); both kinds of file have name and joints
_DESCRIPTION_KEYS = frozenset({"scene", "mjcf", "domain", "keyframe", "torso", "servos", "binding", "feet", "fall",
                               "trial"})  # fmt: skip


def robot_kind(robot: str) -> str:
    """``--robot``'s kind: ``"hardware"`` for a robot file with a ``[bus]`` table (docs/hardware.md), ``"simulated"``
    for a registered name or a robot description (read and checked here: its own errors); a file that is neither
    (not TOML, or neither's keys) is one line saying so."""
    if robot in ROBOTS:
        return "simulated"
    from planlearn.hardware.robot_file import is_robot_file

    if is_robot_file(robot):
        return "hardware"
    try:
        data = tomllib.loads(Path(robot).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        data = None
    from planlearn.gait.robots.registry import robot_spec

    try:
        robot_spec(robot)
    except InputError as exc:
        if data is not None and _DESCRIPTION_KEYS & data.keys():
            raise  # a description with a mistake: its own line
        raise InputError(exc.location, "neither a hardware robot file (a [bus] table, docs/hardware.md) nor a robot "
                         f"description (docs/own-robot.md): {exc.message}") from None  # fmt: skip
    return "simulated"


def add_robot_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robot", type=robot_arg, default=DEFAULT_ROBOT, metavar="NAME|FILE",
        help=f"the robot: {', '.join(ROBOTS)} (default {DEFAULT_ROBOT}) or a robot description file "
        "(docs/own-robot.md); the domain, target and time limit default to the robot's own; for `gait learn` also "
        "a hardware robot file (docs/hardware.md): learning on the robot",
    )  # fmt: skip


def add_plan_options(p: argparse.ArgumentParser) -> None:
    """The robot and the plan's settings (every command that plans)."""
    add_robot_option(p)
    add_config_options(p, PLAN_OPTIONS)
    add_aliases(p, PLAN_OPTIONS, {k: v for k, v in ALIASES.items() if k != "--unconstrained"})


def add_trial_options(p: argparse.ArgumentParser, budget: bool = True) -> None:
    """What a trial is and which robot it runs on: the success distance, the time limit, the perturbations, the
    hill climber (``budget``: and the trial budget, ``--max-trials``) and the realism."""
    add_config_options(p, TRIAL_OPTIONS)
    hill = HILL_OPTIONS if budget else replace(HILL_OPTIONS, omit=frozenset({"max_trials"}))
    add_config_options(p, hill)
    add_realism_options(p)


def add_learner_options(p: argparse.ArgumentParser) -> None:
    """The learner and its space (``--optimizer``, ``--constrained/--no-constrained``)."""
    add_config_options(p, LEARNER_OPTIONS)
    add_aliases(p, LEARNER_OPTIONS, {"--unconstrained": ALIASES["--unconstrained"]})


def gait_settings(args: argparse.Namespace, learner: bool = True, budget: bool = True) -> GaitConfig:
    """The configuration the options give, on the robot (its own domain, target and time limit unless given)."""
    config = GaitConfig.for_robot(args.robot)
    config = config_from_args(args, PLAN_OPTIONS, config)
    config = config_from_args(args, TRIAL_OPTIONS, config)
    hill = HILL_OPTIONS if budget else replace(HILL_OPTIONS, omit=frozenset({"max_trials"}))
    config = replace(config, hill=config_from_args(args, hill, config.hill), realism=realism_config(args))
    if learner:
        config = config_from_args(args, LEARNER_OPTIONS, config)
    if config.optimizer not in OPTIMIZERS:
        raise OptionError(f"--optimizer {config.optimizer}: no such learner; known: {', '.join(OPTIMIZERS)}")
    return config


def hill_only_flags(args: argparse.Namespace) -> list[str]:
    """The hill climber's own options the command line set."""
    return given_flags(args, HILL_OPTIONS, ["noise_frac", "restart_after", "max_redraws"])
