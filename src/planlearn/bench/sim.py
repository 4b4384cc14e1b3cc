"""The simulation layer's cost: ``Sim.step`` against raw ``mujoco.mj_step``, and a whole plan-controller trial
against raw ``mj_step`` of the same trial (``--only sim``)."""

from __future__ import annotations

import statistics
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from planlearn.bench.timing import best_of
from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.controller import PlanController
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.robots.robot import Biped, BipedConfig
from planlearn.sim import Sim, Snapshot


def sim_overhead(model: mujoco.MjModel, steps: int = 20_000, repeats: int = 7) -> dict[str, float]:
    """Sim.step against raw mujoco.mj_step on the same model, interleaved so both see the same load."""
    raw_data = mujoco.MjData(model)
    sim = Sim(model)

    def raw() -> None:
        for _ in range(steps):
            mujoco.mj_step(model, raw_data)

    def layer() -> None:
        for _ in range(steps):
            sim.step()

    raw_t, layer_t = [], []
    for _ in range(repeats):
        mujoco.mj_resetData(model, raw_data)
        sim.reset()
        raw_t.append(best_of(raw, 1))
        layer_t.append(best_of(layer, 1))
    r, s = statistics.median(raw_t), statistics.median(layer_t)
    return {"raw_us_per_step": 1e6 * r / steps, "sim_us_per_step": 1e6 * s / steps, "ratio": s / r}


class _RecordingBiped(Biped):
    """A biped that keeps the actuator controls each tick of a trial stepped with (reading only, as the filming
    biped does): what raw ``mj_step`` needs to step the same trial without the controller."""

    def __init__(self, config: BipedConfig | None = None) -> None:
        self.controls: list[np.ndarray] = []  # before Biped.__init__, which calls reset()
        super().__init__(config)

    def reset(self) -> None:
        super().reset()
        self.controls.clear()  # the settling ticks are not the trial's

    def tick(self) -> None:
        super().tick()
        self.controls.append(self.data.ctrl.copy())  # mj_step leaves ctrl as it was


@dataclass(frozen=True, eq=False)
class RecordedTrial:
    outcome: TrialOutcome
    start: Snapshot  # the trial's first state (the settled stance reset() restores)
    controls: np.ndarray  # (ticks, nu): the controls of each control tick
    substeps: int  # physics steps per control tick
    end: Snapshot  # the trial's last state


def record_trial(
    assignment: Mapping[str, float],
    config: GaitConfig | None = None,
    time_limit_s: float | None = None,
    gait_problem: GaitProblem | None = None,
) -> RecordedTrial:
    """Run one trial of the plan on a recording biped.

    Args:
        assignment: the plan's parameters.
        config: the configuration; None: the default.
        time_limit_s: the trial's time limit; None: the controller's default.
        gait_problem: the configuration's solved problem; None: solved here.

    Returns:
        The trial's outcome, its start and end states and each tick's controls.
    """
    gait = gait_problem or problem(config or GaitConfig())
    biped = _RecordingBiped()
    runner = PlanController(biped, gait.plan, gait.constraints, time_limit_s=time_limit_s)
    biped.reset()
    start = biped.sim.snapshot()
    outcome = runner.run(assignment)
    substeps = round(biped.config.control_period / biped.sim.timestep)
    return RecordedTrial(outcome, start, np.array(biped.controls), substeps, biped.sim.snapshot())


def replay(sim: Sim, trial: RecordedTrial) -> None:
    """Step ``sim`` through the recorded trial with raw ``mj_step``: its controls, nothing else between steps."""
    sim.restore(trial.start)
    model, data, ctrl, n = sim.model, sim.data, sim.data.ctrl, trial.substeps
    for row in trial.controls:
        ctrl[:] = row
        mujoco.mj_step(model, data, n)


def controller_overhead(repeats: int = 5) -> dict[str, float]:
    """A whole reference-gait trial against raw ``mj_step`` of the same trial: the trial's recorded controls
    replayed from its start state (checked to end in the trial's state, bit for bit), and the same number of raw
    steps of the robot standing still (the figure this section gave before the replay)."""
    gait = problem(GaitConfig())
    space = gait.constraints.space
    assignment = space.to_assignment(reference_point(space.free))
    trial = record_trial(assignment, gait_problem=gait)
    runner = PlanController(Biped(), gait.plan, gait.constraints)
    model = runner.biped.sim.model
    steps = len(trial.controls) * trial.substeps
    same, standing = Sim(model), mujoco.MjData(model)
    replay(same, trial)
    if not np.array_equal(same.snapshot().state, trial.end.state):
        raise AssertionError("the raw replay did not step the same trial")

    def stand() -> None:
        mujoco.mj_step(model, standing, steps)

    trial_t, raw_t, stand_t = [], [], []
    for _ in range(repeats):  # interleaved, so all three see the same load
        trial_t.append(best_of(lambda: runner.run(assignment), 1))
        raw_t.append(best_of(lambda: replay(same, trial), 1))
        stand_t.append(best_of(stand, 1))
    if not np.array_equal(runner.biped.sim.snapshot().state, trial.end.state):
        raise AssertionError("the timed trial is not the recorded one")
    t, r, st = min(trial_t), min(raw_t), min(stand_t)
    return {
        "sim_s": trial.outcome.sim_time_s,
        "steps": steps,
        "trial_s": t,
        "raw_s": r,
        "ratio": t / r,
        "standing_s": st,
        "standing_ratio": t / st,
    }


def bench_sim() -> str:
    biped = Biped(BipedConfig())
    r = sim_overhead(biped.sim.model)
    e = controller_overhead()
    return (
        "## Sim layer overhead (biped scene)\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only sim`\n\n"
        "| what | µs/step or s | ratio to raw `mj_step` |\n|---|---|---|\n"
        f"| raw `mj_step` | {r['raw_us_per_step']:.2f} µs/step | 1 |\n"
        f"| `Sim.step` (the sim layer) | {r['sim_us_per_step']:.2f} µs/step | {r['ratio']:.3f} |\n"
        f"| one reference-gait trial ({e['sim_s']:.1f} s simulated, {e['steps']} steps) through the plan controller"
        f" | {e['trial_s']:.3f} s (raw `mj_step` of the same trial {e['raw_s']:.3f} s) | {e['ratio']:.2f} |\n"
        f"| the same number of raw steps of the robot standing still | {e['standing_s']:.3f} s"
        f" | trial / standing {e['standing_ratio']:.2f} |\n\n"
        "Raw `mj_step` of the same trial replays the trial's recorded servo controls from its start state, one"
        " `mj_step` call per control tick and nothing else between them; it ends in the trial's state bit for bit"
        " (checked), so the difference is the controller's Python at 100 Hz (servo ramps, force gates, fall checks)."
        " Walking costs more physics per step than standing still (changing contacts), which the last row"
        " includes.\n"
    )
