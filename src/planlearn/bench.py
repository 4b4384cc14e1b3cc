"""``make bench``: the longer measurements, written to docs/BENCHMARKS.md with the command of each.

Speed figures are ratios measured within one run (the machine is shared and noisy), never timed tests. The gait,
sim, video and Ray sections are here; the terrain ones come from ``planlearn.terrain.benchmarks`` (``terrain-*``,
one per section of its ``--only``) plus the calibration and scene figures (``planlearn.terrain.calibration``,
``planlearn.terrain.bench``). ``--only terrain-learning`` alone runs the whole terrain recipe (long; resumable).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from planlearn.timing import best_of
from planlearn.viz.video import prefer_headless_gl

prefer_headless_gl()  # before MuJoCo is imported: it picks its GL back-end then (the video section renders)

import mujoco  # noqa: E402

from planlearn.io import atomic_write_text  # noqa: E402
from planlearn.sim import Sim  # noqa: E402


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


def executor_overhead(repeats: int = 3) -> dict[str, float]:
    """A whole reference-gait trial against raw ``mj_step`` for the same number of physics steps."""
    from planlearn.gait.analysis import reference_point
    from planlearn.gait.controller import PlanController
    from planlearn.gait.experiment import GaitConfig, problem
    from planlearn.gait.robot import Biped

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
    from planlearn.gait.robot import Biped, BipedConfig

    biped = Biped(BipedConfig())
    r = sim_overhead(biped.sim.model)
    e = executor_overhead()
    return (
        "## Sim layer overhead (biped scene)\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only sim`\n\n"
        "| what | µs/step or s | ratio to raw `mj_step` |\n|---|---|---|\n"
        f"| raw `mj_step` | {r['raw_us_per_step']:.2f} µs/step | 1 |\n"
        f"| `Sim.step` (the sim layer) | {r['sim_us_per_step']:.2f} µs/step | {r['ratio']:.3f} |\n"
        f"| one reference-gait trial ({e['sim_s']:.1f} s simulated, {e['steps']} steps) through the plan controller"
        f" | {e['trial_s']:.3f} s (raw stepping {e['raw_s']:.3f} s) | {e['ratio']:.2f} |\n\n"
        "The executor's extra cost is the controller in Python at 100 Hz (servo ramps, force gates, fall checks)"
        " between the C physics steps.\n"
    )


def _trials_ratio(constrained: dict, unconstrained: dict, budget: int) -> str:
    """How many times more trials the ablation needs; a lower bound when some ablation attempts failed."""
    c_mean = constrained["mean"]
    if c_mean is None:
        return "n/a (no constrained attempt succeeded)"
    if unconstrained["successes"] == unconstrained["attempts"]:
        return f"{unconstrained['mean'] / c_mean:.1f}×"
    # failed attempts count as the whole budget: the true mean is at least this
    total = unconstrained["attempts"]
    ok = unconstrained["successes"]
    lower = ((unconstrained["mean"] or 0) * ok + budget * (total - ok)) / total
    return f"> {lower / c_mean:.1f}× ({total - ok} of {total} ablation attempts used the whole budget of {budget})"


def bench_gait(attempts: int = 15, seed: int = 0, ablation_budget: int = 1500) -> str:
    from planlearn.gait.experiment import PAPER_ROW, GaitConfig, format_table, run_experiment
    from planlearn.gait.hillclimb import HillClimbConfig

    runs = {
        "plan-constrained": GaitConfig(),
        "plan-constrained, restart after 25": GaitConfig(hill=HillClimbConfig(restart_after=25)),
        "unconstrained, budget 150": GaitConfig(constrained=False),
        f"unconstrained, budget {ablation_budget}": GaitConfig(
            constrained=False, hill=HillClimbConfig(max_trials=ablation_budget)
        ),
    }
    rows, times = {}, {}
    for name, config in runs.items():
        out = run_experiment(attempts, seed, config, workers=2, progress=False)
        rows[f"planlearn ({name})"] = out["summary"]
        times[name] = out["wall_time_s"]
    rows["paper (Cycloid II, §6)"] = PAPER_ROW
    c = rows["planlearn (plan-constrained)"]
    u = rows[f"planlearn (unconstrained, budget {ablation_budget})"]
    timing = ", ".join(f"{name} {t:.0f} s" for name, t in times.items())
    return (
        f"## Gait: the paper's experiment ({attempts} attempts)\n\n"
        f"Commands (2 processes): `.venv/bin/planlearn gait experiment --attempts {attempts} --seed {seed}`;"
        f" the ablation adds `--unconstrained` (and `--max-trials {ablation_budget}`); restarts against local"
        " maxima (beyond the paper) add `--restart-after 25`.\n\n"
        f"```\n{format_table(rows)}\n```\n\n"
        "Trial statistics are over the successful attempts, as the paper reports them.\n\n"
        f"- Wall time: {timing} (target for the 15-attempt experiment: ≤ 5 minutes).\n"
        f"- Trials the unconstrained ablation needs relative to the plan-constrained learner:"
        f" {_trials_ratio(c, u, ablation_budget)}.\n"
    )


def bench_space(samples: int = 200) -> str:
    from planlearn.gait.analysis import format_space_report, space_report
    from planlearn.gait.experiment import GaitConfig

    report = space_report(GaitConfig(), samples=samples)
    return (
        "## Gait: how much the planner does\n\n"
        f"Command: `.venv/bin/planlearn gait space --samples {samples}`\n\n"
        f"```\n{format_space_report(report)}\n```\n"
    )


def bench_video() -> str:
    from planlearn.viz.video import bench_video as run

    return run()


def bench_ray() -> str:
    from planlearn.parallel import bench_scale_out

    return bench_scale_out()


def bench_terrain_calibration(seed: int = 0, fields: int = 30, budget: int = 300, more_seed: int = 1000,
                              more_fields: int = 100, workers: int = 2) -> str:  # fmt: skip
    """How hard the default random fields are: always-forward failures, and a plain search's crossings."""
    from planlearn.terrain.calibration import Job, calibrate, summarize

    searched = summarize(calibrate([Job(seed + i, search_budget=budget) for i in range(fields)], workers))
    forward = summarize(calibrate([Job(more_seed + i) for i in range(more_fields)], workers))
    cmd = ".venv/bin/planlearn terrain calibrate"
    return (
        "## Terrain: honest difficulty of the default random fields\n\n"
        f"Commands: `{cmd} --count {fields} --seed {seed} --budget {budget}` and "
        f"`{cmd} --count {more_fields} --seed {more_seed}` (details in docs/terrain.md):\n\n"
        f"```\n{searched}\n```\n\n```\n{forward}\n```\n"
    )


def bench_terrain_scene() -> str:
    from planlearn.terrain.bench import report

    return report()


def _terrain_sections() -> dict[str, Callable[[], str]]:
    """``terrain-<name>`` for each section of ``planlearn.terrain.benchmarks`` (taken from its registry, so that a
    section added there is run here too)."""
    from planlearn.terrain import benchmarks, diagnostics

    sections = {f"terrain-{name}": fn for name, fn in benchmarks.SECTIONS.items()}
    # the diagnostics last: they are about rubble fields (runs/terrain-rubble, instructed there if need be)
    return sections | {f"terrain-diagnostics-{name}": fn for name, fn in diagnostics.SECTIONS.items()}


SECTIONS: dict[str, Callable[[], str]] = {
    "sim": bench_sim,
    "gait": bench_gait,
    "space": bench_space,
    "video": bench_video,
    "ray": bench_ray,
    "terrain-calibration": bench_terrain_calibration,
    "terrain-scene": bench_terrain_scene,
    **_terrain_sections(),
}


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default=None, help="write the Markdown here (default: print)")
    parser.add_argument("--only", default=",".join(SECTIONS), help=f"comma-separated of {', '.join(SECTIONS)}")
    args = parser.parse_args(argv)
    unknown = [name for name in args.only.split(",") if name not in SECTIONS]
    if unknown:
        parser.error(f"unknown section(s) {', '.join(unknown)}; known: {', '.join(SECTIONS)}")
    parts = [
        "# Benchmarks\n",
        f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()},"
        f" MuJoCo {mujoco.__version__}. Produced by `make bench` (= `.venv/bin/python -m planlearn.bench"
        " --out docs/BENCHMARKS.md`); each section names the command that reproduces it.\n",
    ]
    for name in args.only.split(","):
        t0 = time.perf_counter()
        parts.append(SECTIONS[name]())
        print(f"{name}: {time.perf_counter() - t0:.0f} s")
    text = "\n".join(parts)
    if args.out:
        atomic_write_text(Path(args.out), text)
    else:
        print(text)


if __name__ == "__main__":
    main()
