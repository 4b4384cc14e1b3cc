"""``--only sim``'s baseline is raw ``mj_step`` of the same trial: the recorded controls, replayed from the trial's
start, end in the trial's own state bit for bit (timings themselves are not tested)."""

from __future__ import annotations

import numpy as np

from planlearn.bench.sim import record_trial, replay
from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.robots.robot import Biped
from planlearn.sim import Sim


def test_the_raw_replay_steps_the_same_trial(gait_problem) -> None:
    space = gait_problem.constraints.space
    trial = record_trial(space.to_assignment(reference_point(space.free)), time_limit_s=3.0)
    assert trial.outcome.reason == "time limit"
    assert len(trial.controls) == round(trial.outcome.sim_time_s / 0.01)
    assert len({row.tobytes() for row in trial.controls}) > 10, "the controls change: the robot is walking"
    sim = Sim(Biped().sim.model)
    replay(sim, trial)
    assert np.array_equal(sim.snapshot().state, trial.end.state)
    assert sim.time == trial.outcome.sim_time_s
