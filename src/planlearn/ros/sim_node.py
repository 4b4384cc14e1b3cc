"""The MuJoCo rover as a ROS 2 robot: it publishes what its sensors give and drives what ``cmd_vel`` commands.

Each state it publishes, stamped with sim time: ``/clock``, the range frame (an organised ``PointCloud2``),
``Odometry``, ``Imu``, the wheels' ``JointState``, the simulator's own state (``planlearn/sim/state``, for runs that
must equal one process) and the run's status (``planlearn/sim/status``: actions, pose, outcome; the last one adds the
whole action sequence and path).

It takes ``geometry_msgs/TwistStamped`` on ``cmd_vel``: a decision's command, stamped with the time of the state it
was decided from, drives the nearest of the eight actions for one second, once (repeats of it, and zero twists, drive
nothing). **Lockstep** (the default): the simulation stands still until the controller has decided: it republishes
its state until the command for that state arrives, drives it, and publishes the next state. A run is deterministic
and, decision for decision, the run ``terrain evaluate`` drives. **Real time**: sim time keeps up with the wall
clock; while no new command has come the wheels are held and the state is published every check, so the time a
decision takes passes on the field (towards being stuck and the time limit), as it would on a robot; an action is
driven and published a check (``check_every_s``, 0.1 s) at a time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

from planlearn.config import check_knobs, knob
from planlearn.formats import JsonObject
from planlearn.ros.kinematics import ROVER_DRIVE, SkidSteer
from planlearn.ros.messages import twist_to_action
from planlearn.ros.robot_messages import (
    clock_message,
    frame_to_cloud,
    sensed_to_imu,
    sensed_to_joints,
    sensed_to_odometry,
    status_message,
)
from planlearn.ros.sensed import sensed_from, sim_state_of
from planlearn.ros.topics import STATUS_HISTORY, Topics, reliable
from planlearn.terrain.control.envisage import REALISTIC_IMAGER, sensing_rng
from planlearn.terrain.world.outcomes import Outcome, Status
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.sensors import RangeImagerConfig


@dataclass(frozen=True)
class SimConfig:
    """How the simulated rover runs behind its topics.

    Raises:
        ValueError: a value out of its range (the message names it).
    """

    field_id: str = ""
    """The field's name (the imager noise's stream is drawn from it and ``seed``)."""
    imager: RangeImagerConfig = REALISTIC_IMAGER
    """The range imager the rover's frames come from (the envisaging rover's, noise on, by default)."""
    seed: int = 0
    """The imager noise's seed (as the envisaging rover's ``seed``: the same frames as ``terrain evaluate``)."""
    lockstep: bool = True
    """Stand still until each decision (True), or run at wall-clock rate."""
    republish_s: float = knob(1.0, above=0.0, high=10.0)
    """Lockstep: how often the state is published again while no command for it has come (seconds)."""
    listeners: int = knob(1, low=0, high=100)
    """Publish the first state once this many nodes subscribe to the frames (and a command has come), so that the
    controller, and a recorder, hear the run from its start."""
    watchers: int = knob(0, low=0, high=100)
    """Publish the first state once this many nodes also subscribe to the status (a run's own watcher)."""
    carry_state: bool = True
    """Publish the simulator's own physics state (lockstep runs equal to one process)."""
    topics: Topics = field(default_factory=Topics)
    """The topic names."""

    def __post_init__(self) -> None:
        check_knobs(self)


class SimNode:
    """The simulated rover's node; see the module's docstring.

    Args:
        context: the rclpy context (:func:`~planlearn.ros.topics.ros_context`).
        rover: the rover on its field, in the world it drives in.
        config: how it runs.
        drive: what a ``cmd_vel`` means for the wheels.
        namespace: the node's namespace.
    """

    def __init__(self, context: Any, rover: Rover, config: SimConfig = SimConfig(),
                 drive: SkidSteer = ROVER_DRIVE, namespace: str = "") -> None:  # fmt: skip
        from geometry_msgs.msg import TwistStamped
        from nav_msgs.msg import Odometry
        from rclpy.node import Node
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import Imu, JointState, PointCloud2
        from std_msgs.msg import Float64MultiArray, String

        self.rover, self.config, self.drive = rover, config, drive
        self._state_type = Float64MultiArray
        self.node = Node("planlearn_sim", context=context, namespace=namespace)
        t, qos = config.topics, reliable()
        self._pub = {
            "clock": self.node.create_publisher(Clock, t.clock, reliable(1)),
            "points": self.node.create_publisher(PointCloud2, t.points, qos),
            "odometry": self.node.create_publisher(Odometry, t.odometry, qos),
            "imu": self.node.create_publisher(Imu, t.imu, qos),
            "joints": self.node.create_publisher(JointState, t.joints, qos),
            "sim_state": self.node.create_publisher(Float64MultiArray, t.sim_state, qos),
            "status": self.node.create_publisher(String, t.sim_status, reliable(STATUS_HISTORY, latched=True)),
        }
        self._rng = sensing_rng(config.seed, config.field_id)
        self._outcome = rover.reset()
        self._actions: list[str] = []
        self._path: list[list[float]] = [self._pose_list()]
        self._messages: list[tuple[str, Any]] = []
        self._stamp: tuple[int, int] = (0, 0)
        self._published: dict[tuple[int, int], float] = {}  # each state's first publishing (perf_counter)
        self._trip_ms: float | None = None  # from publishing the state decided from to its command's coming
        self._driven: tuple[int, int] = (-1, 0)  # the stamp of the last command driven: each drives once
        self._pending: tuple[tuple[int, int], str] | None = None  # real time: a command waiting for the next step
        self._acting: tuple[str, int] | None = None  # real time: the action being driven, and its checks so far
        self._capture()
        self.node.create_subscription(TwistStamped, t.cmd_vel, self._on_stamped, reliable())
        self._started = False
        self._heard_command = False
        self._wall0, self._sim0 = time.monotonic(), rover.sim.time
        self._waiting = self.node.create_timer(0.02, self._start_when_heard)
        if config.lockstep:
            self.node.create_timer(config.republish_s, self._publish)
        else:
            self.node.create_timer(rover.config.check_every_s / 4, self._run_real_time)

    def _start_when_heard(self) -> None:
        """Start the run (its first state, the real-time clock) once the listeners have joined."""
        # a command (a controller's standing zero will do) shows its path here is open, not only discovered
        t = self.config.topics
        if (
            self.node.count_subscribers(t.points) < self.config.listeners
            or self.node.count_subscribers(t.sim_status) < self.config.watchers
            or (self.config.listeners and not self._heard_command)
        ):
            return
        self._waiting.cancel()
        self._started = True
        self._wall0, self._sim0 = time.monotonic(), self.rover.sim.time
        self._published[self._stamp] = time.perf_counter()  # the first state's round trip begins now
        self._publish()

    @property
    def outcome(self) -> Outcome:
        """The run's outcome so far."""
        return self._outcome

    # ---- the state as messages ----
    def _pose_list(self) -> list[float]:
        pose = self._outcome.pose
        return [round(pose.x_m, 4), round(pose.y_m, 4), round(pose.yaw_rad, 4)]

    def _capture(self) -> None:
        """Take the sensors' readings now and make (but do not send) the messages of this state."""
        sensed = sensed_from(self.rover, self.rover.frame(self.config.imager, self._rng))
        stamp = sensed.stamp_s
        odometry = sensed_to_odometry(sensed)
        self._stamp = (int(odometry.header.stamp.sec), int(odometry.header.stamp.nanosec))
        # the clock after the readings: a node on sim time never sees its clock ahead of the newest data
        messages: list[tuple[str, Any]] = [
            ("points", frame_to_cloud(sensed.frame, stamp)), ("odometry", odometry), ("imu", sensed_to_imu(sensed)),
            ("joints", sensed_to_joints(sensed)),
        ]  # fmt: skip
        if self.config.carry_state:
            state = self._state_type()
            state.data = sim_state_of(self.rover).tolist()
            messages.append(("sim_state", state))
        messages.append(("clock", clock_message(stamp)))
        messages.append(("status", status_message(self._status(stamp))))
        self._messages = messages
        self._published[self._stamp] = time.perf_counter()  # published at once: when the round trip begins
        if len(self._published) > 64:  # only recent states can still be answered
            del self._published[min(self._published)]

    def _status(self, stamp_s: float) -> JsonObject:
        o = self._outcome
        status: JsonObject = {
            "node": "sim", "field_id": self.config.field_id, "stamp_s": stamp_s, "actions": o.actions,
            "action": self._actions[-1] if self._actions else None, "outcome": o.status.value, "detail": o.detail,
            "pose": self._pose_list(), "progress_m": round(o.progress_m, 4),
        }  # fmt: skip
        if self._trip_ms is not None:
            status["round_trip_ms"] = self._trip_ms
        if o.done:
            status["action_sequence"] = list(self._actions)
            status["path"] = [list(p) for p in self._path]
        return status

    def _publish(self) -> None:
        if not self._started:
            return
        for name, msg in self._messages:
            self._pub[name].publish(msg)

    # ---- driving ----
    def _drive(self, action: str) -> None:
        self._outcome = self.rover.apply(action)
        self._actions.append(action)
        self._path.append(self._pose_list())
        self._capture()
        self._publish()

    def _on_stamped(self, msg: Any) -> None:
        """A decision's command: stamped with the time of the state it was decided from, it drives one action, once.
        Lockstep drives it now if it is for the state now; real time drives it at the next step if it is newer than
        the last driven. A zero twist (the controller standing) or a non-finite one drives nothing."""
        self._heard_command = True
        stamp = (int(msg.header.stamp.sec), int(msg.header.stamp.nanosec))
        if self._outcome.done or stamp <= self._driven:
            return
        try:
            action = twist_to_action(msg.twist, self.drive)
        except ValueError:
            return
        if action is None:
            return
        if stamp in self._published:
            self._trip_ms = round(1e3 * (time.perf_counter() - self._published[stamp]), 3)
        if self.config.lockstep:
            if stamp == self._stamp:
                self._driven = stamp
                self._drive(action)
        elif stamp <= self._stamp:
            self._pending = (stamp, action)

    def _run_real_time(self) -> None:
        """Real time: keep sim time up with the wall clock a check (``check_every_s``) at a time, publishing each:
        a decision's action driven check by check once it has come, the wheels held while none has."""
        rover = self.rover
        if self._outcome.done or not self._started:
            return
        step_s = rover.config.check_every_s
        if (time.monotonic() - self._wall0) - (rover.sim.time - self._sim0) < step_s:
            return
        if self._acting is None and self._pending is not None:
            self._driven, action = self._pending
            self._pending = None
            rover.start_action(action)
            self._acting = (action, 0)
        if self._acting is None:
            self._outcome = rover.hold(step_s)
        else:
            action, checks = self._acting
            status, detail = rover.advance(1, sense=True)
            self._acting = (action, checks + 1)
            if status is not Status.RUNNING or checks + 1 >= rover.checks_per_action:
                self._outcome = rover.end_action(status, detail)
                self._actions.append(action)
                self._path.append(self._pose_list())
                self._acting = None
            else:
                self._outcome = rover.observe()
        self._capture()
        self._publish()


def sim_config_for(controller: str, field_id: str, seed: int = 0, **changes: Any) -> SimConfig:
    """The simulator's settings under which a controller senses what it senses in ``terrain evaluate``: the
    envisaging rover's imager (noise on, its stream) for ``envisage``, the rover's own imager otherwise.

    Args:
        controller: the controller's registered name.
        field_id: the field's name.
        seed: the controller's seed.
        changes: other fields of :class:`SimConfig`.

    Returns:
        The settings."""
    from planlearn.terrain.world.rover import RoverConfig

    imager = REALISTIC_IMAGER if controller == "envisage" else RoverConfig().imager
    return replace(SimConfig(field_id=field_id, imager=imager, seed=seed), **changes)
