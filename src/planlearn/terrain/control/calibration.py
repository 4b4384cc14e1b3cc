"""Honest difficulty: how often driving straight forward fails, and whether a search can cross the same fields.

``planlearn terrain calibrate --count 30 --budget 300`` prints both figures for the default random fields.
The search here is a plain best-first search over the eight actions, from a snapshot per node, with the
simulator's outcomes as its only knowledge — a crossability check, not the paper's instructor (which adds an
admissible heuristic, duplicate merging and the replay that records sensor features).
"""

from __future__ import annotations

import heapq
import math
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from planlearn.parallel import make_executor
from planlearn.terrain.control.policies import always_forward, drive
from planlearn.terrain.learning.sensing import FieldSetup
from planlearn.terrain.world.rover import ACTION_NAMES, Outcome, Rover, RoverSnapshot
from planlearn.terrain.world.sources import PatternSpec, sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig

# Cells of the duplicate filter: two nodes whose poses fall in one cell are treated as the same place.
_CELL_M = 0.05
_CELL_YAW_RAD = math.radians(15)


@dataclass(frozen=True)
class SearchResult:
    actions: tuple[str, ...]  # the path found (empty when none)
    outcome: Outcome  # of the best node reached (the success node when found)
    expanded: int
    simulated_actions: int
    wall_s: float

    @property
    def success(self) -> bool:
        return self.outcome.success


def _cell(o: Outcome) -> tuple[int, int, int]:
    p = o.pose
    return round(p.x_m / _CELL_M), round(p.y_m / _CELL_M), round(p.yaw_rad / _CELL_YAW_RAD)


def search_crossing(rover: Rover, budget: int = 300, weight: float = 2.0) -> SearchResult:
    """Best-first search on ``actions + weight · remaining / forward-speed``; ``budget`` caps expansions."""
    t0 = time.perf_counter()
    step_m = rover.config.wheel_speed_rad_s * 0.1 * rover.config.action_s  # ~ distance of one forward action
    start = rover.reset()

    def priority(o: Outcome) -> float:
        return o.actions + weight * max(0.0, rover.goal_x_m - o.pose.x_m) / step_m

    counter = 0  # tie-breaker: heapq must never compare snapshots
    frontier: list[tuple[float, int, RoverSnapshot, tuple[str, ...]]] = [(priority(start), 0, rover.snapshot(), ())]
    seen = {_cell(start)}
    best: tuple[Outcome, tuple[str, ...]] = (start, ())
    expanded = simulated = 0
    while frontier and expanded < budget:
        _, _, snap, path = heapq.heappop(frontier)
        expanded += 1
        for name in ACTION_NAMES:
            rover.restore(snap)
            o = rover.apply(name)
            simulated += 1
            if o.success:
                return SearchResult((*path, name), o, expanded, simulated, time.perf_counter() - t0)
            if o.done or _cell(o) in seen:
                continue
            seen.add(_cell(o))
            if o.pose.x_m > best[0].pose.x_m:
                best = (o, (*path, name))
            counter += 1
            heapq.heappush(frontier, (priority(o), counter, rover.snapshot(), (*path, name)))
    return SearchResult(best[1], best[0], expanded, simulated, time.perf_counter() - t0)


def drive_forward(rover: Rover) -> Outcome:
    """The always-forward controller: ``forward`` until the run ends."""
    return drive(rover, always_forward)


@dataclass(frozen=True)
class FieldRecord:
    seed: int
    forward: str  # forward's status
    forward_detail: str
    search: str | None  # the search's status on the same field (None when not run)
    search_actions: int | None
    search_expanded: int | None


@dataclass(frozen=True)
class Job:
    setup: FieldSetup
    search_budget: int = 0  # 0: forward only


def jobs_from_seeds(count: int, seed: int, pattern: PatternSpec = "random", config: FieldConfig | None = None,
                    search_budget: int = 0) -> list[Job]:  # fmt: skip
    """Calibration jobs on generated fields, seeds ``seed … seed+count-1``."""
    return [Job(FieldSetup(s), search_budget) for s in sources_from_seeds(count, seed, pattern, config)]


def run_job(job: Job) -> FieldRecord:
    rover = job.setup.make_rover()
    seed = job.setup.source.seed
    fwd = drive_forward(rover)
    if job.search_budget <= 0:
        return FieldRecord(seed, fwd.status.value, fwd.detail, None, None, None)
    found = search_crossing(rover, job.search_budget)
    return FieldRecord(seed, fwd.status.value, fwd.detail, found.outcome.status.value, len(found.actions),
                       found.expanded)  # fmt: skip


def calibrate(jobs: Sequence[Job], workers: int = 1) -> list[FieldRecord]:
    records = [rec for _, rec in make_executor(workers).map_unordered(run_job, jobs)]
    return sorted(records, key=lambda r: r.seed)


def summarize(records: Sequence[FieldRecord]) -> str:
    n = len(records)
    fails = [r for r in records if r.forward != "success"]
    lines = [
        f"fields: {n}",
        f"always-forward fails: {len(fails)}/{n} = {len(fails) / n:.0%}  "
        f"({', '.join(f'{k} {v}' for k, v in Counter(r.forward for r in fails).most_common())})",
    ]
    searched = [r for r in records if r.search is not None]
    if searched:
        crossed = [r for r in searched if r.search == "success"]
        rescued = [r for r in crossed if r.forward != "success"]
        lines.append(f"search crosses: {len(crossed)}/{len(searched)} = {len(crossed) / len(searched):.0%}")
        lines.append(f"search crosses where forward fails: {len(rescued)}/{len(fails)}")
    return "\n".join(lines)
