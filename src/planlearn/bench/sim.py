"""The simulation layer's cost: ``Sim.step`` against raw ``mujoco.mj_step``, and a whole plan-controller trial
against raw stepping of the same number of physics steps (``--only sim``)."""

from __future__ import annotations

import statistics

import mujoco

from planlearn.bench.timing import best_of
from planlearn.gait.analysis import reference_point
from planlearn.gait.controller import PlanController
from planlearn.gait.experiment import GaitConfig, problem
from planlearn.gait.robot import Biped, BipedConfig
from planlearn.sim import Sim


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


def controller_overhead(repeats: int = 3) -> dict[str, float]:
    """A whole reference-gait trial against raw ``mj_step`` for the same number of physics steps."""
    gait = problem(GaitConfig())
    plan, constraints = gait.plan, gait.constraints
    biped = Biped()
    runner = PlanController(biped, plan, constraints)
    assignment = constraints.space.to_assignment(reference_point(constraints.space.free))
    outcome = runner.run(assignment)
    steps = round(outcome.sim_time_s / biped.sim.timestep)
    model, data = biped.sim.model, mujoco.MjData(biped.sim.model)

    def raw() -> None:
        mujoco.mj_step(model, data, steps)

    trial_t, raw_t = [], []
    for _ in range(repeats):
        trial_t.append(best_of(lambda: runner.run(assignment), 1))
        raw_t.append(best_of(raw, 1))
    t, r = min(trial_t), min(raw_t)
    return {"sim_s": outcome.sim_time_s, "steps": steps, "trial_s": t, "raw_s": r, "ratio": t / r}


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
        f" | {e['trial_s']:.3f} s (raw stepping {e['raw_s']:.3f} s) | {e['ratio']:.2f} |\n\n"
        "The plan controller's extra cost is the controller in Python at 100 Hz (servo ramps, force gates, fall checks)"
        " between the C physics steps.\n"
    )
