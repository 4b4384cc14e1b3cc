"""The plan as a controller: force-gated transitions, rates, outcomes, determinism, robustness."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.learning.controller import ControllerConfig, PlanController
from planlearn.gait.robots.robot import Biped, BipedConfig


@pytest.fixture(scope="module")
def reference(gait_problem):
    plan, constraints = gait_problem.plan, gait_problem.constraints
    space = constraints.space
    x = reference_point(space.free)
    assert space.is_feasible(x)
    return plan, constraints, space.to_assignment(x)


def test_reference_gait_walks_half_a_metre_in_paper_sized_steps(reference) -> None:
    plan, constraints, assignment = reference
    runner = PlanController(Biped(), plan, constraints)
    outcome = runner.run(assignment)
    assert outcome.success and outcome.reason == "target", outcome
    assert outcome.distance_m >= 0.5
    placements = sum(label.split(":")[1].startswith("PlaceLeg") for label, *_ in runner.log)
    assert 12 <= placements <= 17  # the paper: 3–4 cm steps, 12–17 of them for 50 cm


@pytest.mark.parametrize("mass, friction", [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1)])
def test_reference_gait_tolerates_an_approximate_model(reference, mass: float, friction: float) -> None:
    plan, constraints, assignment = reference
    outcome = PlanController(Biped(BipedConfig(mass_scale=mass, friction_scale=friction)), plan, constraints).run(
        assignment
    )
    assert outcome.success, outcome


def test_transitions_wait_for_the_force_preconditions(reference) -> None:
    plan, constraints, assignment = reference
    runner = PlanController(Biped(), plan, constraints, time_limit_s=8.0)
    runner.run(assignment)
    eps = assignment["eps"]
    lifts = [(label, left, right) for label, _, _, left, right in runner.log if "LiftLeg" in label]
    assert lifts
    for label, left, right in lifts:
        stance, swing = (left, right) if "LiftLeg(Right,Left)" in label else (right, left)
        assert stance > swing + eps, label  # LiftLeg's precondition held when it started


def test_a_gate_that_never_holds_times_out_and_the_trial_ends(reference) -> None:
    plan, constraints, assignment = reference
    heavy = dict(assignment, eps=50.0)  # more than the robot weighs: Force(a) > Force(b) + eps never holds
    cfg = ControllerConfig(gate_timeout_s=0.5, time_limit_s=20.0)
    runner = PlanController(Biped(), plan, constraints, cfg)
    outcome = runner.run(heavy)
    assert not outcome.success
    first_lift = next(t for label, t, *_ in runner.log if "LiftLeg" in label)
    sway_end = 0.28 / cfg.default_speed  # the sway itself takes this long
    assert first_lift >= sway_end + cfg.gate_timeout_s - 0.05


def test_rates_are_the_commanded_speeds_and_other_joints_keep_pace(reference) -> None:
    plan, constraints, assignment = reference
    runner = PlanController(Biped(), plan, constraints)
    runner.biped.reset()
    lift = next(s for s in constraints.steps_for("prefix") if s.action.name == "LiftLeg")
    targets, speeds = runner._joint_commands(lift, assignment)
    hip_rate = next(v for k, v in assignment.items() if k.endswith("rate(theta(Hip.x, Right))"))
    knee_rate = next(v for k, v in assignment.items() if k.endswith("rate(theta(Knee.x, Right))"))
    assert speeds["r_hip_pitch"] == pytest.approx(hip_rate) and speeds["r_knee"] == pytest.approx(knee_rate)
    assert hip_rate > knee_rate  # Table 3: the hip turns faster than the knee
    now = runner.biped.setpoints()
    durations = {j: abs(targets[j] - now[j]) / speeds[j] for j in targets}
    assert durations["r_ankle_pitch"] == pytest.approx(max(durations["r_hip_pitch"], durations["r_knee"]))


def test_outcomes_are_deterministic_and_a_time_limit_is_a_failure(reference) -> None:
    plan, constraints, assignment = reference
    runner = PlanController(Biped(), plan, constraints, time_limit_s=5.0)
    a, b = runner.run(assignment), runner.run(assignment)
    assert a == b
    assert a.reason == "time limit" and not a.success and 0 < a.distance_m < 0.5


def test_a_physics_failure_ends_the_trial_without_raising(reference, monkeypatch) -> None:
    plan, constraints, assignment = reference
    biped = Biped()
    runner = PlanController(biped, plan, constraints)
    monkeypatch.setattr(biped, "failure", lambda: "MuJoCo warning mjWARN_BADQACC")
    outcome = runner.run(assignment)
    assert outcome.reason.startswith("physics") and not outcome.success


def test_random_unconstrained_points_fall(gait_problem) -> None:
    plan, constraints = gait_problem.plan, gait_problem.constraints
    box = constraints.space.box_space()
    runner = PlanController(Biped(), plan, constraints)
    rng = np.random.default_rng(0)
    outcomes = [runner.run(box.to_assignment(box.sample_feasible(rng))) for _ in range(5)]
    assert not any(o.success for o in outcomes)
