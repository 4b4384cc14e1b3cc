"""Option helpers the gait commands share: the robot, the trial (target, time limit, perturbations, realism).

``gait learn``, ``experiment``, ``space`` and ``compare`` take them; the preset's names are repeated here (not
imported from ``planlearn.gait.robots.realism``) so that ``planlearn --help`` stays quick. ``--robot`` names a robot of
``planlearn.gait.robots.registry.ROBOTS`` or a robot description file (docs/own-robot.md); for ``gait learn`` it may
also be a hardware robot file (a TOML file with a ``[bus]`` table, docs/hardware.md): :func:`robot_kind` tells which.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING

from planlearn.cli.argtypes import non_negative_float, non_negative_int, positive_float
from planlearn.errors import InputError, OptionError
from planlearn.gait.robots.registry import DEFAULT_ROBOT, ROBOTS

if TYPE_CHECKING:
    from planlearn.gait.robots.realism import RealismConfig


# flag, RealismConfig field, factor from the flag's unit to the field's, help (docs/biped.md gives the sources)
_REALISM_OPTIONS = (
    ("--goal-step-deg", "goal_step_rad", math.radians(1.0), "round servo goals to multiples of this (AX-12: 0.293)"),
    ("--read-step-deg", "read_step_rad", math.radians(1.0), "resolution of the servo position read-back"),
    ("--read-noise-deg", "read_noise_sd_rad", math.radians(1.0), "Gaussian sd of the position read-back"),
    ("--deadband-deg", "deadband_rad", math.radians(1.0), "compliance margin: no torque while the error is within"),
    ("--backlash-deg", "backlash_rad", math.radians(1.0), "gear free play, total"),
    ("--force-noise", "force_noise_frac", 1.0, "foot-sensor noise sd, a fraction of each reading"),
    ("--force-drift", "force_drift_sd", 1.0, "per-trial foot-sensor gain error sd (relative)"),
    ("--force-min-n", "force_min_n", 1.0, "a foot-sensor reading below this many N reads 0"),
    ("--push-dv", "push_dv_mps", 1.0, "one push on the torso per trial, at a random time: velocity change, m/s"),
    ("--tilt-deg", "tilt_max_deg", 1.0, "a random floor incline per trial, up to this many degrees"),
)
REALISM_PRESET_NAMES = (
    "off",
    "ax12",
)  # planlearn.gait.robots.realism.REALISM_PRESETS (not imported: --help stays quick)


def add_realism_options(p: argparse.ArgumentParser) -> None:
    """Servo and sensor realism: a preset, and each effect alone (overriding the preset's value)."""
    g = p.add_argument_group("robot realism (off by default; docs/biped.md, 'Servo and sensor realism')")
    g.add_argument(
        "--robot-noise", choices=REALISM_PRESET_NAMES, default="off",
        help="ax12: every effect below at its documented AX-12/FSR/floor magnitude",
    )  # fmt: skip
    for flag, _, _, text in _REALISM_OPTIONS:
        g.add_argument(flag, type=non_negative_float, default=None, help=text)
    g.add_argument("--realism-seed", type=non_negative_int, default=0, help="seed of the realism's random draws")


def realism_config(args: argparse.Namespace) -> RealismConfig:
    """The realism the options ask for; a value out of range is one line."""
    from planlearn.gait.robots.realism import REALISM_PRESETS, RealismConfig

    values = dataclasses.asdict(REALISM_PRESETS[getattr(args, "robot_noise", "off")])
    for flag, name, factor, _ in _REALISM_OPTIONS:
        given = getattr(args, flag.removeprefix("--").replace("-", "_"), None)
        if given is not None:
            values[name] = given * factor
    values["seed"] = getattr(args, "realism_seed", 0)
    try:
        return RealismConfig(**values)
    except ValueError as exc:
        raise OptionError(str(exc)) from None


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
    try:
        data = tomllib.loads(Path(robot).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        data = None
    if data is not None and isinstance(data.get("bus"), dict):
        return "hardware"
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


def add_trial_options(p: argparse.ArgumentParser, robot_defaults: bool = False) -> None:
    """What a trial is and which robot it runs on: the success distance, the time limit, the perturbations and the
    realism (``gait learn``, ``experiment`` and ``compare`` take the same). With ``robot_defaults`` the target and
    time limit default to ``None``: the robot's own (the cycloid's 0.5 m in 60 s)."""
    target, limit = (None, None) if robot_defaults else (0.5, 60.0)
    own = " (default: the robot's; the cycloid's is 0.5)" if robot_defaults else ""
    p.add_argument(
        "--target-m", type=positive_float, default=target, help=f"distance that makes a trial a success{own}"
    )
    p.add_argument(
        "--time-limit-s", type=positive_float, default=limit,
        help="simulated seconds before a trial fails" + (" (default: the robot's; the cycloid's is 60)" if own else ""),
    )  # fmt: skip
    p.add_argument("--mass-scale", type=positive_float, default=1.0, help="scale every body mass of the robot")
    p.add_argument("--friction-scale", type=positive_float, default=1.0, help="scale every friction coefficient")
    p.add_argument(
        "--perturb-sd", type=non_negative_float, default=0.0, help="per-attempt random mass/friction sd (relative)"
    )
    add_realism_options(p)
