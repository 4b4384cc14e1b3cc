"""The second robot: every robot's MJCF compiles and steps, the quadruped stands, leans and crawls its target.

The test that learns the crawl end to end (its plan, a hand-found crawl, the command line) is ``slow``; a one-trial
attempt from the front door is not."""

from __future__ import annotations

import dataclasses
import json

import mujoco
import numpy as np
import pytest

from planlearn.gait.learning.attempt import build_runner
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.controller import PlanController
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.robots.registry import ROBOTS, robot_spec
from planlearn.gait.robots.robot import Biped, Robot, RobotConfig
from planlearn.sim import load_model, step_clean

QUAD = robot_spec("quadruped")
# A crawl found by hand: lean 0.2 rad, swing to hip 0.57 / knee 1.0, place at knee 0.54 (so the push ends at hip
# 0.54 - 0.57 = -0.03: feet 0.3 rad ahead of and behind the hips, at equal depth). Keys: substrings of the free
# parameters' names.
HAND_CRAWL = {"Lean": 0.2, "SwingHind(HL).theta(Hip.x": 0.57, "SwingHind(HL).theta(Knee.x": 1.0, "Place": 0.54}


@pytest.mark.parametrize("robot, part", [(r, p) for r in ROBOTS for p in ("scene", "mjcf")])
def test_every_robot_model_compiles_and_steps_cleanly(robot: str, part: str) -> None:
    spec = robot_spec(robot)
    model = load_model(getattr(spec, part))
    assert model.nu == len(spec.joints) and model.nsensor == sum(len(f.sensors) for f in spec.feet)
    step_clean(model, 1.0)


@pytest.fixture(scope="module")
def quadruped() -> Robot:
    return Robot(RobotConfig(robot=QUAD))


def test_the_quadruped_stands_on_four_loaded_feet(quadruped: Robot) -> None:
    q = quadruped
    q.reset()
    q.run(2.0)
    assert q.total_mass == pytest.approx(1.10) and not q.fallen() and q.torso_tilt() < 0.01
    assert q.torso_height() == pytest.approx(0.122, abs=0.002)
    forces = q.foot_forces()
    assert len(forces) == 4 and sum(forces) == pytest.approx(q.weight, rel=0.01)
    assert all(f > 0.2 * q.weight for f in forces), forces  # each foot near its quarter
    assert q.sensor_values() == dict(zip(("Force(FL)", "Force(FR)", "Force(HL)", "Force(HR)"), forces, strict=True))
    assert abs(q.progress()) < 0.002


def test_leaning_away_from_the_left_legs_unloads_them(quadruped: Robot) -> None:
    q = quadruped
    q.reset()
    goals = q.quantity_targets({"theta(Hip.y, HL)": 0.2})
    assert set(goals) == {"fl_hip_roll", "fr_hip_roll", "hl_hip_roll", "hr_hip_roll"}
    q.command(goals, dict.fromkeys(goals, 0.5))
    q.run(1.5)
    total = sum(q.foot_forces())
    assert q.com()[1] < -0.015  # the body moved right, over the right feet
    for leg in ("FL", "HL"):  # the crawl's stability gate: the leg carries less than its quarter share
        assert 4 * q.quantity(f"Force({leg})") + 1.0 < total
    assert q.quantity("theta(Hip.y, FL)") == pytest.approx(0.2, abs=0.02)
    assert q.quantity("theta(Hip.y, FR)") == pytest.approx(-q.quantity("theta(Hip.y, HL)"))


def test_leg_sign_conventions_put_the_foot_below_the_hip_at_half_the_knee(quadruped: Robot) -> None:
    m = quadruped.model
    d = mujoco.MjData(m)
    d.qpos[3] = 1.0
    for joint, value in (("fl_hip_pitch", 0.5), ("fl_knee", 1.0), ("hr_hip_pitch", 0.6), ("hr_knee", 0.8)):
        d.qpos[m.joint(joint).qposadr[0]] = value
    mujoco.mj_kinematics(m, d)
    hip, foot = d.xpos[m.body("fl_thigh").id], d.xpos[m.body("fl_foot").id]
    assert foot[0] == pytest.approx(hip[0], abs=1e-9) and foot[2] < hip[2] - 0.1  # hip = knee / 2: straight below
    assert d.xpos[m.body("hr_foot").id, 0] > d.xpos[m.body("hr_thigh").id, 0] + 0.01  # hip > knee / 2: ahead


def test_progress_is_measured_as_the_description_says() -> None:
    com = Robot(RobotConfig(robot=dataclasses.replace(QUAD, progress="com")))
    com.reset()
    com.data.qpos[0] += 0.05  # the whole robot moved 5 cm: COM and feet both
    mujoco.mj_kinematics(com.model, com.data)
    mujoco.mj_comPos(com.model, com.data)
    assert com.progress() == pytest.approx(com.forward_distance()) == pytest.approx(0.05, abs=1e-6)
    with pytest.raises(ValueError, match="quadruped has 4 feet, not two: use Robot"):
        Biped(RobotConfig(robot=QUAD))


def test_the_experiments_robot_is_the_biped_trial_for_trial(gait_problem) -> None:
    # gait experiment builds a Robot from the cycloid's description: the same trial, bit for bit, as Biped gives
    # (tests/gait/learning/test_trial_pinned.py pins Biped's: seed 0 falls after 7 actions)
    space, runner = build_runner(GaitConfig(), 0, gait_problem)
    assert type(runner.biped) is Robot and runner.config.default_speed == 0.5
    point = space.to_assignment(space.sample_feasible(np.random.default_rng(0)))
    outcome = runner.run(point)
    biped = PlanController(Biped(), gait_problem.plan, gait_problem.constraints, runner.config)
    assert outcome == biped.run(point) and runner.log == biped.log
    assert (outcome.reason, len(runner.log)) == ("fall", 7)


# ---- the crawl (a plan 22 actions deep) ----------------------------------------------------------------------------
def _hand_crawl_walks(crawl: GaitProblem) -> None:
    space = crawl.constraints.space
    keys = {name: next(k for k in HAND_CRAWL if k in name) for name in space.free}
    x = np.array([HAND_CRAWL[keys[n]] for n in space.free])
    assert space.is_feasible(x)
    _, runner = build_runner(GaitConfig.for_robot("quadruped"), 0, crawl)
    outcome = runner.run(space.to_assignment(x))
    assert outcome.success and outcome.distance_m >= QUAD.target_m and outcome.sim_time_s < 45.0, outcome
    swings = [entry for entry in runner.log if "Swing" in entry[0]]
    assert len(swings) >= 16
    for label, _, _, *forces in swings:  # each lift waited for its gate: the leg under its quarter share
        leg = ("FL", "FR", "HL", "HR").index(label.split("(")[1][:2])
        assert 4 * forces[leg] + 1.0 < sum(forces), label


@pytest.mark.slow
def test_the_crawl_plans_one_leg_at_a_time_walks_and_learns_end_to_end(tmp_path, capsys) -> None:
    from planlearn.cli.main import main

    crawl = problem(GaitConfig.for_robot("quadruped"))
    cycle = ["Lean(HL,FL)", "SwingHind(HL)", "Place(HL)", "SwingFront(FL,HL)", "Place(FL)"]
    cycle += ["Lean(HR,FR)", "SwingHind(HR)", "Place(HR)", "SwingFront(FR,HR)", "Place(FR)", "Push()"]
    assert [a.signature for a in crawl.plan.prefix] == [a.signature for a in crawl.plan.loop] == cycle
    space = crawl.constraints.space
    assert space.dimension == 4, space.free  # lean, swing hip and knee, place knee (the push's hip follows)
    _hand_crawl_walks(crawl)
    out = tmp_path / "attempt.json"
    argv = ["gait", "learn", "--robot", "quadruped", "--seed", "100", "--max-trials", "3", "--json", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "trial    1" in text and "seed 100:" in text
    record = json.loads(out.read_text())
    assert len(record["distances_m"]) == record["trials"] <= 3


def test_the_bench_section_is_registered_and_names_its_commands(monkeypatch, tmp_path) -> None:
    from fake_gait import NO_PROBLEM
    from planlearn.bench import gait_quadruped, registry
    from planlearn.gait.learning.analysis import RandomPoints, SpaceReport
    from planlearn.gait.learning.attempt import Attempt
    from planlearn.gait.learning.comparison import CellAttempt, Comparison
    from planlearn.gait.learning.experiment import Experiment

    assert "gait-quadruped" in registry.SECTIONS
    attempt = Attempt(seed=0, success=True, trials=3, best_distance_m=0.31, best_params={},
                      distances_m=(0.1, 0.2, 0.31), mass_scale=1.0, friction_scale=1.0, wall_time_s=2.0,
                      learner="hill-climb")  # fmt: skip
    monkeypatch.setattr(gait_quadruped, "problem", lambda config: NO_PROBLEM)
    monkeypatch.setattr(gait_quadruped, "run_experiment",
                        lambda *a, **k: Experiment(GaitConfig.for_robot("quadruped"), 0, (attempt,), 2.0))  # fmt: skip
    random = RandomPoints(samples=2, successes=1, success_rate=0.5, mean_distance_m=0.2, median_distance_m=0.2)
    space = SpaceReport(22, 4, 42, 0.1, 0.001, random, random)
    monkeypatch.setattr(gait_quadruped, "space_report", lambda *a, **k: space)
    asked = []

    def comparison(attempts, seed, config, workers, json_path, progress, gait_problem):
        asked.append((config.optimizers, config.spaces, config.gait.robot, config.max_trials))
        cell = (CellAttempt(dataclasses.replace(attempt, trials=2, learner="tpe"), "constrained", 4, 0),)
        return Comparison(config.shared(), config.max_trials, {f"{o}/constrained": cell for o in config.optimizers})

    monkeypatch.setattr(gait_quadruped, "run_comparison", comparison)
    monkeypatch.setattr(gait_quadruped, "compared_optimizers", lambda: ("random", "tpe"))
    text = gait_quadruped.bench_gait_quadruped(tmp_path, workers=1, attempts=1, samples=2)
    assert asked == [(("random", "tpe"), ("constrained",), "quadruped", 300)]
    assert "gait compare --robot quadruped --optimizers random tpe --spaces constrained" in text
    assert "| tpe | constrained | 4 | 1/1 |" in text
    assert text.startswith("## Gait: the quadruped's crawl (1 attempts, target 0.3 m in 60 s)")
    assert "`.venv/bin/planlearn gait experiment --robot quadruped --optimizer hill-climb --attempts 1 --seed 0" in text
    assert "learned parameters (free)               4" in text and "every attempt succeeded" in text


def test_the_front_door_learns_the_crawl_in_one_trial_from_the_centroid(tmp_path) -> None:
    """tpe-centred's first trial is the constrained space's centroid, and on the quadruped it walks the target."""
    import planlearn.gait.learning.api as g

    robot = g.load_robot("quadruped")
    seen = []
    attempt = g.learn(robot, seed=0, max_trials=3, on_trial=seen.append)
    assert attempt.success and attempt.trials == 1 and attempt.learner == "tpe-centred"
    assert attempt.distances_m[0] >= robot.target_m and [t.index for t in seen] == [1]
    assert "seed 0: reached the target after 1 trials" in attempt.table()
    assert g.Attempt.load(attempt.save(tmp_path / "a.json")) == attempt
