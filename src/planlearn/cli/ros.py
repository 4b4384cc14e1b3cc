"""``planlearn ros sim|drive|run|replay``: the terrain rover over ROS 2 (docs/ros2.md)."""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from planlearn.cli.argtypes import Number, output_file, seed
from planlearn.cli.config_options import ConfigOptions, Scaled, add_config_options, config_from_args
from planlearn.cli.options import (
    MODEL_HELP,
    add_envisage_options,
    add_field_options,
    add_instructor_options,
    add_source_options,
    add_world_options,
    controller_settings,
    named_controllers,
    seeded_sources,
    sources,
    world_config,
)
from planlearn.config import Bounds
from planlearn.errors import OptionError
from planlearn.ros.depth import CameraMount
from planlearn.ros.drive_node import DriveConfig
from planlearn.ros.kinematics import SkidSteer
from planlearn.ros.safety import INPUTS, SafetyLimits
from planlearn.ros.sim_node import SimConfig
from planlearn.ros.topics import Topics
from planlearn.terrain.control.controllers import CONTROLLERS, EnvisageController
from planlearn.terrain.world.sources import FieldSource, sources_from_files

if TYPE_CHECKING:
    from planlearn.terrain.control.controllers import Controller
    from planlearn.terrain.control.envisage import EnvisageConfig
    from planlearn.terrain.control.evaluation import Evaluation, Run
    from planlearn.terrain.world.physics import WorldPhysics

SIM_OPTIONS = ConfigOptions(
    SimConfig, omit=frozenset({"field_id", "imager", "seed", "topics"}), title="the simulated rover behind its topics"
)
DRIVE_OPTIONS = ConfigOptions(
    DriveConfig,
    omit=frozenset({"field_id", "limits", "topics", "drive", "camera", "odom_in_field"}),
    title="the controller's node",
)
SAFETY_OPTIONS = ConfigOptions(
    SafetyLimits, omit=frozenset({"inputs"}),
    scaled={"flip_limit_rad": Scaled("flip-limit-deg", math.radians(1.0), "degrees")},
    title="the deadman: when the rover must stand still",
)  # fmt: skip
KINEMATICS_OPTIONS = ConfigOptions(SkidSteer, title="the rover's drive: what an action's cmd_vel is (set yours)")
TOPIC_OPTIONS = ConfigOptions(Topics, prefix="topic-", title="the topics (relative names move with --namespace)")
FRAMES = ("envisage", "rover")
MOUNT_M = Number("float", Bounds(low=-10.0, high=10.0))
ANGLE_DEG = Number("float", Bounds(low=-180.0, high=180.0))
ODOM_IN_FIELD = Number("float", Bounds(low=-1000.0, high=1000.0))
DOMAIN = Number("int", Bounds(low=0, high=232))


def _one_field(args: argparse.Namespace) -> FieldSource:
    """``--field CSV``, or the field generated from ``--seed`` and the field options."""
    if args.field:
        (source,) = sources_from_files([args.field], args.post_width_m)
        source.load()  # a bad file is refused here, in one line, before any node starts
        return source
    (source,) = seeded_sources(args, 1, args.seed)
    return source


def _add_one_field(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--field", default=None, metavar="CSV", help=f"step-field CSV ({what}; else generated: --seed, "
                   "--pattern and the field options)")  # fmt: skip
    p.add_argument("--seed", type=seed, default=0, help="seed of the generated field")
    add_field_options(p)


def _add_controller(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller", default="envisage", choices=list(CONTROLLERS), help="the controller (default "
                   "envisage)")  # fmt: skip
    p.add_argument("--model", default=None, help=MODEL_HELP + "; the envisaging rover's prior")
    p.add_argument("--random-seed", type=seed, default=0, help="seed of the random controller and of the imager "
                   "noise (as terrain evaluate's)")  # fmt: skip
    add_instructor_options(p)
    add_envisage_options(p)


def _domain(args: argparse.Namespace) -> int | None:
    from planlearn.ros.topics import domain_from_environment

    try:
        return args.domain_id if args.domain_id is not None else domain_from_environment()
    except ValueError as exc:
        raise OptionError(str(exc)) from None


def _sim_config(args: argparse.Namespace, source: FieldSource, controller: str) -> SimConfig:
    from planlearn.ros.sim_node import sim_config_for

    config: SimConfig = config_from_args(args, SIM_OPTIONS)
    base = sim_config_for(controller, source.field_id, args.random_seed)
    return replace(config, field_id=base.field_id, imager=base.imager, seed=base.seed,
                   topics=config_from_args(args, TOPIC_OPTIONS))  # fmt: skip


# ---- the commands -------------------------------------------------------------------------------------------------
def cmd_sim(args: argparse.Namespace) -> int:
    from planlearn.ros.run import spin_sim

    source = _one_field(args)
    config = _sim_config(args, source, "envisage" if args.frames == "envisage" else "tree")
    print(f"the simulated rover on {source.field_id}, {'lockstep' if config.lockstep else 'real time'}: "
          f"Ctrl-C stops it")  # fmt: skip
    node = spin_sim(source, config, world_config(args), domain_id=_domain(args), namespace=args.namespace,
                    until=lambda n: args.exit_when_over and n.outcome.done)  # fmt: skip
    o = node.outcome
    print(f"{source.field_id}: {o.status.value} after {o.actions} actions, {o.progress_m:.2f} m")
    return 0


def _drive_config(args: argparse.Namespace, field_id: str) -> DriveConfig:
    config: DriveConfig = config_from_args(args, DRIVE_OPTIONS)
    limits: SafetyLimits = config_from_args(args, SAFETY_OPTIONS)
    inputs = tuple(n for n in INPUTS if not (n == "imu" and args.no_imu))
    drive: SkidSteer = config_from_args(args, KINEMATICS_OPTIONS)
    roll, pitch, yaw = (math.radians(a) for a in args.camera_rpy_deg)
    x, y, z = args.camera_position_m
    camera = CameraMount((x, y, z), roll, pitch, yaw, optical=not args.camera_body_frame)
    ox, oy, oyaw = args.odom_in_field
    topics: Topics = config_from_args(args, TOPIC_OPTIONS)
    return replace(config, field_id=field_id, limits=replace(limits, inputs=inputs), drive=drive, camera=camera,
                   odom_in_field=(ox, oy, math.radians(oyaw)), topics=topics)  # fmt: skip


def cmd_drive(args: argparse.Namespace) -> int:
    from planlearn.ros.run import footprint_field, spin_drive

    source = _one_field(args)
    (controller,) = named_controllers([args.controller], controller_settings(args))
    field = source.load() if args.controller == "instructor" else footprint_field(source.load())
    config = _drive_config(args, source.field_id)
    print(f"{controller.name} drives on cmd_vel ({field.rows} × {field.cols} posts of {field.post_width_m:g} m): "
          f"Ctrl-C stops it, standing still")  # fmt: skip
    node = spin_drive(controller, field, config, domain_id=_domain(args), namespace=args.namespace,
                      use_sim_time=args.use_sim_time,
                      until=lambda n: args.exit_when_over and n.ended is not None)  # fmt: skip
    print(f"{node.decisions} decisions; the run as sensed: {node.ended or 'not over'}")
    return 0


def _bag_for(bag: str | None, source: FieldSource, many: bool) -> Path | None:
    if bag is None:
        return None
    path = Path(bag)
    return path.with_name(f"{path.stem}.{source.field_id}{path.suffix}") if many else path


def cmd_run(args: argparse.Namespace) -> int:
    from planlearn.ros.run import latency_summary, run_over_ros
    from planlearn.ros.sim_node import sim_config_for

    todo = sources(args)
    settings = controller_settings(args)
    (controller,) = named_controllers([args.controller], settings)
    world = world_config(args)
    runs: list[tuple[FieldSource, Run]] = []
    latency: list[float] = []
    t0 = time.perf_counter()
    for source in todo:
        sim = sim_config_for(args.controller, source.field_id, args.random_seed, lockstep=not args.real_time,
                             carry_state=args.carry_state, listeners=1 + (args.bag is not None))  # fmt: skip
        drive = replace(_drive_config(args, source.field_id), stamped=True, lockstep=not args.real_time,
                        use_sim_state=sim.carry_state and not args.real_time)  # fmt: skip
        sim = replace(sim, topics=drive.topics)
        bag = _bag_for(args.bag, source, len(todo) > 1)
        result = run_over_ros(source, controller, world=world, sim=sim, drive=drive, bag=bag,
                              domain_id=_domain(args), timeout_s=args.timeout_s)  # fmt: skip
        runs.append((source, result.run))
        latency.extend(result.added_latency_ms)
        print(f"{source.field_id}: {result.run.reason} after {result.run.actions} actions"
              + (f"; bag {bag}" if bag else ""), flush=True)  # fmt: skip
    evaluation = _evaluation(controller, runs, world, settings.envisage, time.perf_counter() - t0)
    print(evaluation.table())
    if latency:
        median, p95, _ = latency_summary(latency)
        print(f"added by the ROS path per decision: median {median:.1f} ms, p95 {p95:.1f} ms "
              f"({len(latency)} decisions)")  # fmt: skip
    if args.json:
        evaluation.save(args.json)
        print(f"per-field results in {args.json}")
    return 0


def _evaluation(controller: Controller, runs: list[tuple[FieldSource, Run]], world: WorldPhysics,
                envisage: EnvisageConfig, wall_s: float) -> Evaluation:  # fmt: skip
    from planlearn.terrain.control.envisage import envisage_json
    from planlearn.terrain.control.evaluation import Evaluation, FieldResult

    fields = tuple(FieldResult(s, s.load().fingerprint(), {controller.name: run}) for s, run in runs)
    return Evaluation(controllers=(controller.name,), fields=fields, world=world,
                      envisage=envisage_json(envisage) if isinstance(controller, EnvisageController) else None,
                      wall_time_s=round(wall_s, 1))  # fmt: skip


def cmd_replay(args: argparse.Namespace) -> int:
    from planlearn.ros.bag import replay

    print(replay(args.bag).table())
    return 0


# ---- the parser --------------------------------------------------------------------------------------------------
def _add_node_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--namespace", default="", help="the node's namespace (its topics move under it)")
    p.add_argument("--domain-id", type=DOMAIN, default=None, help="ROS domain (default: ROS_DOMAIN_ID, else 0)")
    p.add_argument("--exit-when-over", action="store_true", help="stop when the run is over (else at Ctrl-C)")


def _add_drive_options(p: argparse.ArgumentParser) -> None:
    add_config_options(p, DRIVE_OPTIONS)
    add_config_options(p, SAFETY_OPTIONS)
    p.add_argument("--no-imu", action="store_true", help="the rover has no IMU: decide from points and odometry")
    add_config_options(p, KINEMATICS_OPTIONS)
    camera = p.add_argument_group("the depth camera's mount on the chassis (for a cloud not in planlearn's layout)")
    mount = CameraMount()
    camera.add_argument("--camera-position-m", nargs=3, type=MOUNT_M, metavar=("X", "Y", "Z"),
                        default=mount.position_m, help="its origin in base_link (default: the simulated imager's, "
                        f"{' '.join(f'{v:g}' for v in mount.position_m)})")  # fmt: skip
    camera.add_argument("--camera-rpy-deg", nargs=3, type=ANGLE_DEG, metavar=("ROLL", "PITCH", "YAW"),
                        default=(0.0, math.degrees(mount.pitch_rad), 0.0), help="its roll, pitch (positive looks "
                        "down) and yaw in base_link (default: 0 45 0)")  # fmt: skip
    p.add_argument("--odom-in-field", nargs=3, type=ODOM_IN_FIELD, metavar=("X_M", "Y_M", "YAW_DEG"),
                   default=(0.0, 0.0, 0.0), help="where the odometry's origin is on the field (x from row 0's near "
                   "edge, y from the centre line, its heading in degrees): the pose the robot was switched on at, "
                   "e.g. -0.6 0 0 at the start line (default: the odometry is the field's frame)")  # fmt: skip
    camera.add_argument("--camera-body-frame", action="store_true", help="the cloud is in the camera's body frame "
                        "(x forward), not its optical frame (z forward, x right, y down)")  # fmt: skip
    add_config_options(p, TOPIC_OPTIONS)


def add_ros_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``ros`` and its commands to the top-level sub-parsers."""
    ros = sub.add_parser("ros", help="the terrain rover over ROS 2: its controllers as a node, MuJoCo as a robot")
    commands = ros.add_subparsers(dest="ros_command", required=True, metavar="COMMAND")

    p = commands.add_parser("sim", help="the MuJoCo rover as a ROS 2 robot (points, odom, imu, /clock; cmd_vel)")
    _add_one_field(p, "the field the rover drives on")
    p.add_argument("--frames", choices=FRAMES, default="envisage", help="whose imager the frames are: the "
                   "envisaging rover's (noise on) or the rover's own (what the tree senses)")  # fmt: skip
    p.add_argument("--random-seed", type=seed, default=0, help="seed of the imager noise (as terrain evaluate's)")
    add_config_options(p, SIM_OPTIONS)
    add_config_options(p, TOPIC_OPTIONS)
    add_world_options(p)
    _add_node_options(p)
    p.set_defaults(handler=cmd_sim)

    p = commands.add_parser("drive", help="a planlearn controller as a ROS 2 node: points, odom, imu in; cmd_vel out")
    _add_one_field(p, "its footprint: rows, columns, post width; the instructor plans on its heights")
    _add_controller(p)
    _add_drive_options(p)
    p.add_argument("--use-sim-time", action="store_true", help="take time from /clock (a simulator's)")
    _add_node_options(p)
    p.set_defaults(handler=cmd_drive)

    p = commands.add_parser("run", help="both over DDS in two processes (like a launch file); the outcome, a bag")
    add_source_options(p)
    p.add_argument("--field", dest="fields", nargs="+", metavar="CSV", help="the same as --fields")
    _add_controller(p)
    p.add_argument("--real-time", action="store_true", help="the simulation at wall-clock rate (else lockstep)")
    p.add_argument("--no-sim-state", dest="carry_state", action="store_false", help="lockstep without the "
                   "simulator's own state: the controller's model starts from what the messages say")  # fmt: skip
    add_world_options(p)
    _add_drive_options(p)
    p.add_argument("--bag", type=output_file, default=None, help="record every topic to this MCAP file (with many "
                   "fields, one per field: run.<field>.mcap)")  # fmt: skip
    p.add_argument("--json", type=output_file, help="the outcome in terrain evaluate's format")
    p.add_argument("--timeout-s", type=Number("float", Bounds(above=0.0, high=86400.0)), default=900.0,
                   help="give up on a field after this long (wall seconds)")  # fmt: skip
    p.add_argument("--domain-id", type=DOMAIN, default=None, help="ROS domain (default: ROS_DOMAIN_ID, else one "
                   "from the process id)")  # fmt: skip
    p.set_defaults(handler=cmd_run)

    p = commands.add_parser("replay", help="print the decisions and the outcome recorded in a run's MCAP bag")
    p.add_argument("bag", help="the bag (.mcap)")
    p.set_defaults(handler=cmd_replay)
