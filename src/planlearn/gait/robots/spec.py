"""A robot as data: its description (:class:`RobotSpec`) and the TOML file it is read from, checked at the boundary.

A description names the robot's MJCF scene (the floor and the robot's own file, included), its default action
domain, its servo joints, the binding of the domain's joint quantities to signed joints, the foot sensors behind
each sensor quantity, the standing keyframe, the fall limits and the trial (target distance, time limit, how
progress is measured). Every problem in the file is one :class:`~planlearn.errors.InputError` line naming the file
and the key (``binding."theta(Knee.x, FL)".fl_knee``); unknown keys are refused, so a typo is not a silent default.
What needs the compiled MJCF or the domain (does the joint exist, is every quantity bound) is
:mod:`planlearn.gait.robots.binding`'s. docs/own-robot.md describes the format; ``models/*.toml`` are the examples.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from planlearn.errors import InputError, SourceLocation
from planlearn.io import read_capped
from planlearn.toml_table import TomlTable

Binding = tuple[tuple[str, float], ...]  # (joint, sign) pairs: commanding v sets joint j to sign_j * v
PROGRESS_MEASURES = ("com-and-feet", "com", "feet")  # see RobotSpec.progress


@dataclass(frozen=True)
class Foot:
    """One foot: the domain's sensor quantity it gives (the sum of its touch sensors, N) and its body."""

    name: str  # "Left", "FL"
    force: str  # the sensor quantity of the domain, "Force(Left)"
    sensors: tuple[str, ...]  # MJCF touch sensors, summed
    labels: tuple[str, ...]  # a short name per sensor ("fl" for l_fl): the keys of Robot.corner_forces
    body: str  # MJCF body whose position is the foot's (progress)


@dataclass(frozen=True)
class RobotSpec:
    """Everything planlearn knows of one robot; paths are absolute (resolved against the description file)."""

    name: str
    path: str  # the description file, named by every error about it
    scene: str  # MJCF scene to simulate (includes the robot's own MJCF)
    mjcf: str  # the robot's own MJCF file
    domain: str  # its default action domain
    joints: tuple[str, ...]  # servo joints, each with a position actuator of the same name
    binding: tuple[tuple[str, Binding], ...]  # joint quantity -> signed joints, in file order
    feet: tuple[Foot, ...]
    torso: str  # the body that falls: its height and tilt are the fall test, its subtree the COM
    keyframe: str  # the standing pose a trial starts from
    compliance_slope: int  # AX-12 compliance slope: the servo's P gain (gait.servos.ax12_kp)
    fall_height_m: float  # torso origin below this is a fall
    fall_tilt_rad: float  # torso z axis further than this from vertical is a fall
    zero_force_n: float  # a foot reading at or below this is "no contact"
    target_m: float  # the trial's default success distance
    time_limit_s: float  # the trial's default time limit
    default_speed_rad_s: float = 0.5  # how fast the plan controller moves a joint its action gives no rate
    # "com-and-feet": the lesser of COM travel and the feet's mean travel (a fall forward moves the COM without
    # a step, a flung foot moves the feet without the body); "com" or "feet" alone.
    progress: str = "com-and-feet"

    @cached_property
    def quantity_joints(self) -> dict[str, Binding]:
        return dict(self.binding)

    @cached_property
    def quantity_sensors(self) -> dict[str, tuple[str, ...]]:
        return {f.force: f.sensors for f in self.feet}

    @property
    def foot_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.feet)

    def foot(self, name: str) -> Foot:
        for f in self.feet:
            if f.name == name:
                return f
        raise KeyError(f"no foot {name!r} on {self.name}; feet: {', '.join(self.foot_names)}")


# ---- reading --------------------------------------------------------------------------------------------------
_TOP = ("name", "scene", "mjcf", "domain", "keyframe", "torso", "joints", "servos", "binding", "feet", "fall", "trial")
_FOOT = ("force", "sensors", "labels", "body")
_QUANTITY = re.compile(r"[A-Za-z_]\w*(\([^()]*\))?")  # a domain term as the domain prints it: theta(Hip.x, Left)


def load_robot_spec(path: str | Path) -> RobotSpec:
    """Read and check a robot description file (TOML)."""
    where = SourceLocation(str(path))
    try:
        text = read_capped(path, 1_000_000).decode("utf-8")  # a robot's description is a page of TOML
    except FileNotFoundError:
        raise InputError(where, "no such robot description file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(where, f"cannot read the robot description: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # "… (at line 3, column 7)": the location goes first, as elsewhere
        found = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        line, col = (int(found[1]), int(found[2])) if found else (0, 0)
        message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(exc))
        raise InputError(SourceLocation(str(path), line, col), f"not valid TOML: {message}") from None
    return _spec(TomlTable(where, data, _TOP))


def _spec(top: TomlTable) -> RobotSpec:
    joints = top.names("joints")
    servos, fall, trial = (top.table(k, ks) for k, ks in _SECTIONS)
    slope = servos.number_in("compliance_slope", 32, 1, 254)
    if slope != int(slope):
        raise servos.error("compliance_slope", f"expected a whole number of position units, got {slope:g}")
    progress = trial.text("progress", "com-and-feet")
    if progress not in PROGRESS_MEASURES:
        raise trial.error("progress", f"expected one of {', '.join(PROGRESS_MEASURES)}, got {progress!r}")
    return RobotSpec(
        name=top.text("name"),
        path=top.where.path,
        scene=top.path("scene"),
        mjcf=top.path("mjcf"),
        domain=top.path("domain"),
        joints=joints,
        binding=_binding(top.table("binding", None), joints),
        feet=_feet(top.table("feet", None)),
        torso=top.text("torso"),
        keyframe=top.text("keyframe"),
        compliance_slope=int(slope),
        fall_height_m=fall.number_in("height_m", lo=0.0, hi=10.0),
        fall_tilt_rad=fall.number_in("tilt_rad", lo=0.0, hi=math.pi),
        zero_force_n=trial.number_in("zero_force_n", 0.05, lo=0.0, hi=100.0),
        target_m=trial.number_in("target_m", lo=1e-3, hi=100.0),
        time_limit_s=trial.number_in("time_limit_s", lo=0.1, hi=3600.0),
        default_speed_rad_s=trial.number_in("default_speed_rad_s", 0.5, lo=0.01, hi=10.0),
        progress=progress,
    )


_SECTIONS = (
    ("servos", ("compliance_slope",)),
    ("fall", ("height_m", "tilt_rad")),
    ("trial", ("target_m", "time_limit_s", "default_speed_rad_s", "progress", "zero_force_n")),
)


def _binding(t: TomlTable, joints: tuple[str, ...]) -> tuple[tuple[str, Binding], ...]:
    out: list[tuple[str, Binding]] = []
    for quantity in t.data:
        if not _QUANTITY.fullmatch(quantity.replace(" ", "")):
            raise t.error(quantity, "expected a domain quantity such as theta(Knee.x, Left)")
        pairs = t.table(quantity, None)
        signed: list[tuple[str, float]] = []
        for joint, sign in pairs.data.items():
            if joint not in joints:
                raise pairs.error(joint, f"not one of the servo joints listed in 'joints' ({', '.join(joints)})")
            if isinstance(sign, bool) or sign not in (1, -1):
                raise pairs.error(joint, f"expected the sign 1 or -1, got {sign!r}")
            signed.append((joint, float(sign)))
        name = _canonical(quantity)
        if name in dict(out):
            raise t.error(quantity, f"binds {name} a second time")
        out.append((name, tuple(signed)))
    return tuple(out)


def _canonical(term: str) -> str:
    """``theta(Knee.x,FL)`` as the domain prints it: ``theta(Knee.x, FL)``."""
    head, _, args = term.partition("(")
    return f"{head.strip()}({', '.join(a.strip() for a in args.rstrip(')').split(','))})" if args else head.strip()


def _feet(t: TomlTable) -> tuple[Foot, ...]:
    feet: list[Foot] = []
    for name in t.data:
        f = t.table(name, _FOOT)
        sensors = f.names("sensors")
        labels = f.names("labels") if "labels" in f.data else sensors
        if len(labels) != len(sensors):
            raise f.error("labels", f"expected one label per sensor ({len(sensors)}), got {len(labels)}")
        force = _canonical(f.text("force"))
        if not _QUANTITY.fullmatch(force.replace(" ", "")):
            raise f.error("force", f"expected a sensor quantity of the domain such as Force({name}), got {force!r}")
        other = next((g.name for g in feet if g.force == force), None)
        if other is not None:
            raise f.error("force", f"{force} is already the reading of feet.{other}")
        feet.append(Foot(name, force, sensors, labels, f.text("body")))
    return tuple(feet)


def joint_goals(binding: Mapping[str, Binding], values: Mapping[str, float]) -> dict[str, float]:
    """Joint goals that realise domain quantities through a binding (each quantity a signed set of joints); two
    quantities may not disagree on one joint. The simulated robot and the hardware backend both command this way."""
    out: dict[str, float] = {}
    for quantity, value in values.items():
        if quantity not in binding:
            raise KeyError(f"no joint binding for quantity {quantity!r}; known: {sorted(binding)}")
        for joint, sign in binding[quantity]:
            goal = sign * float(value)
            if joint in out and abs(out[joint] - goal) > 1e-12:
                raise ValueError(f"quantities disagree on joint {joint!r}: {out[joint]} vs {goal}")
            out[joint] = goal
    return out
