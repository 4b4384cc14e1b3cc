"""The checks that tie a robot description to its MJCF and to an action domain, each failure one line.

:func:`check_model`: every joint, actuator, sensor, body and keyframe the description names is in the compiled
MJCF. :func:`check_domain`: every joint quantity of the domain is bound to joints and every sensor quantity to a
foot. :func:`check_ranges`: the constraint solver's bounds on every commanded joint quantity lie inside the MJCF
ranges of the joints it drives (else the domain asks for angles the robot cannot reach, and the servos would clip
them silently). docs/own-robot.md lists the messages.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import mujoco

from planlearn.errors import InputError, SourceLocation
from planlearn.gait.robots.spec import RobotSpec

if TYPE_CHECKING:
    from planlearn.gait.language.domain import Domain
    from planlearn.gait.planning.constraints import PlanConstraints

_TOL = 1e-9  # rad: the solver's bounds are exact up to its own rounding


def _names(model: mujoco.MjModel, kind: mujoco.mjtObj, count: int) -> list[str]:
    return [mujoco.mj_id2name(model, kind, i) or "" for i in range(count)]


def _listed(names: list[str], limit: int = 8) -> str:
    shown = [n for n in names if n][:limit]
    return ", ".join(shown) + (" …" if len([n for n in names if n]) > limit else "") if shown else "none"


def check_model(spec: RobotSpec, model: mujoco.MjModel, scene: str) -> None:
    """Refuse a description that names what the compiled ``scene`` does not have (one line naming both)."""
    err = SourceLocation(spec.path)
    where = Path(scene).name
    joints = _names(model, mujoco.mjtObj.mjOBJ_JOINT, model.njnt)
    actuators = _names(model, mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu)
    for j in spec.joints:
        if j not in joints:
            raise InputError(err, f"joints: {j!r} is not a joint of {where} (its joints: {_listed(joints)})")
        if model.jnt_type[joints.index(j)] != mujoco.mjtJoint.mjJNT_HINGE:
            raise InputError(err, f"joints: {j!r} in {where} is not a hinge joint; a servo joint turns")
        if j not in actuators:
            raise InputError(err, f"joints: {j!r} has no actuator of that name in {where} (a position servo)")
    sensors = _names(model, mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor)
    bodies = _names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody)
    for foot in spec.feet:
        for s in foot.sensors:
            if s not in sensors:
                raise InputError(err, f"feet.{foot.name}.sensors: {s!r} is not a sensor of {where} "
                                      f"(its sensors: {_listed(sensors)})")  # fmt: skip
            if model.sensor_type[sensors.index(s)] != mujoco.mjtSensor.mjSENS_TOUCH:
                raise InputError(err, f"feet.{foot.name}.sensors: {s!r} in {where} is not a touch sensor")
        if foot.body not in bodies:
            raise InputError(err, f"feet.{foot.name}.body: {foot.body!r} is not a body of {where}")
    if spec.torso not in bodies:
        raise InputError(err, f"torso: {spec.torso!r} is not a body of {where} (its bodies: {_listed(bodies)})")
    keys = _names(model, mujoco.mjtObj.mjOBJ_KEY, model.nkey)
    if spec.keyframe not in keys:
        raise InputError(err, f"keyframe: {spec.keyframe!r} is not a keyframe of {where} (its keys: {_listed(keys)})")


def check_domain(spec: RobotSpec, domain: Domain) -> None:
    """Refuse a domain whose joint or sensor quantities the robot does not bind (aliases are their targets')."""
    err = SourceLocation(spec.path)
    for term in domain.canonical_terms:
        kind, name = domain.kind_of(term), str(term)
        decl = domain.decl_of(term).location
        if kind == "quantity" and name not in spec.quantity_joints:
            raise InputError(
                err, f'binding: {name} (declared at {decl}) is bound to no joint; add binding."{name}" = '
                "{ joint = 1 } (or -1) naming the joints that realise it",
            )  # fmt: skip
        if kind == "sensor" and name not in spec.quantity_sensors:
            raise InputError(
                err, f"feet: {name} (declared at {decl}) is read by no foot; add a [feet.NAME] table with "
                f'force = "{name}" and its touch sensors',
            )  # fmt: skip


def check_ranges(spec: RobotSpec, model: mujoco.MjModel, constraints: PlanConstraints, domain: Domain) -> None:
    """Refuse a plan whose solved bounds let a commanded joint leave its MJCF range (one line: where, which joint)."""
    where = Path(spec.mjcf).name
    for action in constraints.plan.actions:
        for cmd in action.sets:
            bound = constraints.final_bounds[cmd.variable]
            coef = float(cmd.value.terms[0][1]) if cmd.value.terms else 0.0  # value = coef * parameter + constant
            ends = sorted(coef * v + float(cmd.value.constant) for v in (bound.lower, bound.upper))
            for joint, sign in spec.quantity_joints.get(str(cmd.target), ()):
                jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
                if jid < 0 or not model.jnt_limited[jid]:
                    continue
                lo, hi = sorted(sign * v for v in ends)
                jlo, jhi = (float(x) for x in model.jnt_range[jid])
                if lo < jlo - _TOL or hi > jhi + _TOL:
                    decl = domain.decl_of(cmd.target).location
                    raise InputError(
                        decl, f"the plan's constraints let {action.label} command {cmd.target} in "
                        f"[{ends[0]:.4g}, {ends[1]:.4g}] rad, which drives joint {joint} to [{lo:.4g}, {hi:.4g}] "
                        f"outside its range [{jlo:.4g}, {jhi:.4g}] in {where} ({Path(spec.path).name}); narrow "
                        "the quantity's bounds here or widen the joint's range",
                    )  # fmt: skip
