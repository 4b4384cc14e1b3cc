"""The Ray executor against the local process pool on the same dataset-generation jobs (``--only ray``)."""

from __future__ import annotations

import platform
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from planlearn.parallel import RAY_MISSING, Executor, ProcessExecutor, RayExecutor, ray_available
from planlearn.terrain.cloning.instruct import InstructJob, run_instruct_job
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.sensing import FieldSetup
from planlearn.terrain.world.sources import sources_from_seeds

A = TypeVar("A")


@dataclass(frozen=True)
class Throughput:
    executor: str
    jobs: int
    wall_s: float

    @property
    def jobs_per_s(self) -> float:
        return self.jobs / self.wall_s


def measure_throughput(name: str, executor: Executor, fn: Callable[[A], Any], jobs: list[A]) -> Throughput:
    """Wall time of running every job to completion (results are drained and dropped)."""
    t0 = time.perf_counter()
    n = sum(1 for _ in executor.map_unordered(fn, jobs))
    return Throughput(name, n, time.perf_counter() - t0)


def bench_scale_out(fields: int = 8, workers: int = 2, budget: int = 60, repeats: int = 2, seed: int = 0) -> str:
    """Markdown: dataset-generation throughput (``terrain instruct`` jobs) on a local Ray instance of ``workers``
    CPUs against the local process pool of as many processes, interleaved so both see the same machine load."""
    jobs = [InstructJob(FieldSetup(s), InstructorConfig(budget=budget)) for s in sources_from_seeds(fields, seed)]
    cmd = "`.venv/bin/python -m planlearn.bench --only ray`"
    if not ray_available():
        return f"## Scale-out: Ray executor against the process pool\n\nCommand: {cmd}\n\nNot run: {RAY_MISSING}.\n"
    import ray

    pool, ray_runs = [], []
    t0 = time.perf_counter()
    with RayExecutor(None, workers) as rex:
        startup_s = time.perf_counter() - t0
        cold = measure_throughput("ray (cold workers)", rex, run_instruct_job, jobs)
        for _ in range(repeats):
            pool.append(measure_throughput("process pool", ProcessExecutor(workers), run_instruct_job, jobs))
            ray_runs.append(measure_throughput("ray", rex, run_instruct_job, jobs))
    p = statistics.median(t.jobs_per_s for t in pool)
    r = statistics.median(t.jobs_per_s for t in ray_runs)
    rows = [
        ("local process pool", p, 1.0, ", ".join(f"{t.wall_s:.2f}" for t in pool)),
        ("local Ray instance (warm workers)", r, r / p, ", ".join(f"{t.wall_s:.2f}" for t in ray_runs)),
        ("local Ray instance (first run, cold workers)", cold.jobs_per_s, cold.jobs_per_s / p, f"{cold.wall_s:.2f}"),
    ]
    table = "\n".join(f"| {name} | {tp:.3f} | {ratio:.3f} | {walls} |" for name, tp, ratio, walls in rows)
    return f"""## Scale-out: Ray executor against the process pool

Command: {cmd}

Dataset generation (`terrain instruct` jobs: A* search, replay and features on one generated field each;
{fields} fields, search budget {budget}, {workers} workers) on {platform.machine()}, Ray {ray.__version__}. Runs
alternate between the two executors so that both see the same machine load; the ratio is of medians over
{repeats} runs each.

| executor | fields/s | ratio to the pool | wall time per run (s) |
|---|---|---|---|
{table}

Starting the local Ray instance took {startup_s:.1f} s (once per command, not in the figures above: a long
dataset run amortises it). The first run on a fresh instance also pays each worker's imports of MuJoCo and
planlearn, which forked pool workers inherit from the parent.
"""
