"""The parameterised plan as a controller on the robot (paper §5, "the plan runs as a controller").

Each action instance becomes joint goals (its ``set`` commands through the robot's quantity binding)
moved at speed-limited rates: a ``rate`` parameter gives a joint its speed, so ordering constraints such
as ``rate theta(Hip.x, x) > rate theta(Knee.x, x)`` are honoured; the action's other joints are
coordinated to finish with its slowest rated joint (so a derived ankle keeps the foot level on the
way), or move at ``default_speed`` when the action has no rate. Before an action starts, the controller
waits for the force-sensor part of its precondition (``Force(y) > Force(x) + eps``, each sensor quantity
read from the robot's feet) — that is how the plan responds to the foot sensors — with a time-out after
which it goes on regardless. The prefix runs once, then the loop repeats until the target, a fall, a
physics failure or the time limit. The robot's binding (its description) maps quantities onto joints.

The controller drives any :class:`~planlearn.gait.robots.interface.RobotInterface`: the simulated robot, or the
Dynamixel robot of ``planlearn.hardware`` (``PlanController[Biped]``, ``PlanController[DynamixelRobot]``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Generic, TypeVar

from planlearn.gait.language.expr import Literal
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.planning.constraints import PlanConstraints, StepInfo
from planlearn.gait.planning.planner import LoopPlan
from planlearn.gait.robots.interface import RobotInterface

R = TypeVar("R", bound=RobotInterface)  # the robot a controller drives: its own type, so callers keep its extras


@dataclass(frozen=True)
class ControllerConfig:
    """How the plan controller runs a trial: its target and time limit, its waits and tolerances."""

    target_m: float = 0.5
    """The distance that ends a trial in success (metres)."""
    time_limit_s: float = 60.0
    """A trial that takes longer is walking on the spot: a failure (simulated seconds)."""
    gate_timeout_s: float = 2.0
    """The longest wait for an action's force precondition (seconds); then the action starts anyway."""
    move_timeout_s: float = 3.0
    """The longest wait for an action's joints to reach their goals (seconds)."""
    default_speed: float = 0.5
    """The moving speed of the joints of an action with no rate parameter (rad/s; quasi-static)."""
    joint_tol: float = 0.05
    """How near a goal counts as reached (rad), for a loaded P servo that rests a little off its goal."""
    force_tol: float = 0.05
    """The pad sensors' noise floor (N), for "> 0" and "= 0"."""
    settle_s: float = 0.3
    """A target reached must still be standing this long later, not falling (seconds)."""


class _TrialEnd(Exception):
    def __init__(self, reason: str) -> None:
        self.reason = reason


def _literal_holds(lit: Literal, values: Mapping[str, float], tol: float) -> bool:
    # Sensor literals are judged against the noise floor: "> 0" must clear it, "= 0" may sit within it.
    v = lit.expr.evaluate({t: values[str(t)] for t in lit.symbols})
    if lit.op == ">":
        return v > tol
    if lit.op == ">=":
        return v >= -tol
    return abs(v) <= tol


class PlanController(Generic[R]):
    """Runs a solved loop plan on one robot; ``run(assignment)`` is one trial.

    Each action's joint goals go out at speed-limited rates once the force-sensor part of its precondition holds
    (or ``gate_timeout_s`` passes): the prefix once, then the loop until the target, a fall or the time limit.

    Args:
        biped: the robot (the simulated one or the real one: any ``RobotInterface``).
        plan: the looping plan.
        constraints: the plan's solved constraints (the steps and their preconditions).
        config: the waits, tolerances, target and time limit; None: the defaults.
        target_m: the target distance, replacing the config's (metres).
        time_limit_s: the time limit, replacing the config's (seconds).

    Raises:
        KeyError: the robot's binding has no joints for a quantity the plan sets.

    Attributes:
        log: when each action of the last trial started: its label, the time (s), the progress (m) and each
            foot's force (N).
    """

    def __init__(
        self,
        biped: R,
        plan: LoopPlan,
        constraints: PlanConstraints,
        config: ControllerConfig | None = None,
        *,
        target_m: float | None = None,
        time_limit_s: float | None = None,
    ) -> None:
        cfg = config or ControllerConfig()
        if target_m is not None:
            cfg = replace(cfg, target_m=target_m)
        if time_limit_s is not None:
            cfg = replace(cfg, time_limit_s=time_limit_s)
        self.biped, self.plan, self.config = biped, plan, cfg
        self.prefix = constraints.steps_for("prefix")
        self.first_loop = constraints.steps_for("loop")
        self.repeat = constraints.steps_for("repeat") or self.first_loop
        for step in (*self.prefix, *self.first_loop):
            for s in step.action.sets:
                if not biped.binds(str(s.target)):
                    raise KeyError(f"{step.action.label}: the robot has no joints for quantity {s.target}")
        # (action label, start time s, progress m, each foot's force N: Force(Left), Force(Right) on the biped)
        # when each action of the last run started, i.e. once its force precondition held or timed out
        self.log: list[tuple[str, float, float, *tuple[float, ...]]] = []

    # ---- one trial ------------------------------------------------------------------------------------
    def run(self, assignment: Mapping[str, float]) -> TrialOutcome:
        """One trial: reset the robot and drive the plan with these parameters.

        Args:
            assignment: every plan parameter's value by name (``ParameterSpace.to_assignment``).

        Returns:
            The distance walked (m), whether it reached the target, why it ended (``target``, ``fall``,
            ``time limit`` or ``physics: …``) and the time it took.
        """
        b, _cfg = self.biped, self.config
        b.reset()
        self.log = []
        self._target_time: float | None = None
        try:
            for step in self.prefix:
                self._do(step, assignment)
            for step in self.first_loop:
                self._do(step, assignment)
            while True:
                for step in self.repeat:
                    self._do(step, assignment)
        except _TrialEnd as end:
            reason = end.reason
        return TrialOutcome(
            distance_m=max(0.0, b.progress()),
            success=reason == "target",
            reason=reason,
            sim_time_s=b.time,
        )

    def _do(self, step: StepInfo, assignment: Mapping[str, float]) -> None:
        b, cfg = self.biped, self.config
        gates = step.sensor_gates
        if gates:
            self._wait(lambda: self._gates_hold(gates, assignment), cfg.gate_timeout_s)
        self.log.append((step.action.label, b.time, b.progress(), *b.foot_forces()))
        targets, speeds = self._joint_commands(step, assignment)
        b.command(targets, speeds)
        joints = tuple(targets)
        self._wait(lambda: b.at_targets(cfg.joint_tol, joints), cfg.move_timeout_s, joints)

    def _gates_hold(self, gates: tuple[Literal, ...], assignment: Mapping[str, float]) -> bool:
        values = {**assignment, **self.biped.sensor_values()}
        return all(_literal_holds(lit, values, self.config.force_tol) for lit in gates)

    def _joint_commands(
        self, step: StepInfo, assignment: Mapping[str, float]
    ) -> tuple[dict[str, float], dict[str, float]]:
        b, cfg = self.biped, self.config
        targets: dict[str, float] = {}
        rated: dict[str, float] = {}
        for s in step.action.sets:
            joints = b.quantity_targets({str(s.target): s.target_value(assignment)})
            targets.update(joints)
            if s.rate_variable is not None:
                rated.update(dict.fromkeys(joints, float(assignment[s.rate_variable])))
        now = b.setpoints()
        if rated:
            duration = max(abs(targets[j] - now[j]) / v for j, v in rated.items())
        else:
            duration = max(abs(targets[j] - now[j]) for j in targets) / cfg.default_speed
        speeds = {}
        for j in targets:
            if j in rated:
                speeds[j] = rated[j]
            else:
                # coordinated: finish together with the slowest rated joint
                speeds[j] = abs(targets[j] - now[j]) / duration if duration > 0 else b.config.max_speed
                speeds[j] = min(max(speeds[j], 1e-3), b.config.max_speed)
        return targets, speeds

    def _wait(self, done: Callable[[], bool], timeout_s: float, ramping: tuple[str, ...] = ()) -> None:
        """Tick until ``done()`` or ``timeout_s``, checking the trial's end before each test.

        ``done()`` must imply that the ``ramping`` joints' setpoints have reached their goals; it is then
        not asked before the tick at which they can first have (:meth:`Biped.ramp_ticks`). Asking earlier
        would only ever answer no, so the trial is the same tick for tick, with less Python per tick.
        """
        b = self.biped
        ready = b.ramp_ticks(ramping) if ramping else 0
        start, k = b.time, 0
        while True:
            now = self._check()
            if (k >= ready and done()) or now - start >= timeout_s:
                return
            b.tick()
            k += 1

    def _check(self) -> float:
        """End the trial (raise) on a physics failure, a fall, the target held or the time limit; else the time."""
        b, cfg = self.biped, self.config
        why = b.failure()
        if why is not None:
            raise _TrialEnd(f"physics: {why}")
        if b.fallen():
            raise _TrialEnd("fall")
        now = b.time
        if self._target_time is None and b.progress() >= cfg.target_m:
            self._target_time = now
        if self._target_time is not None and now - self._target_time >= cfg.settle_s:
            raise _TrialEnd("target")
        if now >= cfg.time_limit_s:
            raise _TrialEnd("time limit")
        return now
