"""How well the rover maps a field from its own sensors: seen share, heights within half a unit, cost.

``python -m planlearn.bench --only terrain-mapping`` prints a Markdown section. On held-out fields (seeds from
7000, which the project never developed on) the rover drives the A* instructor's path (the instructor searches the
true field for its path; the map never does), its range imager's range-dependent noise switched on (1 cm per metre
of range: the SR-3000's ~1 cm at 1 m). A frame is taken at the start and after every action; for the "frames per
action" rows, also within each action, from a shadow rover that replays the action from the snapshot before it
(the rover applies a whole action in one call; the replay is bit-exact, as filming checks). The frames are placed
in the world with the tracked pose once and fed to every map configuration, so the rows differ only by the map.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from planlearn.terrain.control.instructor import Instructor
from planlearn.terrain.control.policies import ActionSequence, drive_run
from planlearn.terrain.world.map_accuracy import fill_accuracy, map_accuracy
from planlearn.terrain.world.mapping import (
    Footprint,
    MapConfig,
    PoseNoise,
    TerrainMap,
    tracked_chassis_pose,
)
from planlearn.terrain.world.rover import Outcome, Rover, RoverConfig, RoverSnapshot
from planlearn.terrain.world.sensors import RangeImagerConfig
from planlearn.terrain.world.stepfield import FieldConfig, generate

PATTERNS = ("random", "rubble")
SEEDS = tuple(range(7000, 7010))
IMAGER = RangeImagerConfig(noise_sd_per_m=0.01)
SUBFRAMES = 4  # frames per action in the "more often" rows (every 0.25 s)


@dataclass(frozen=True)
class Variant:
    label: str
    config: MapConfig
    frames_per_action: int = 1
    pose_noise: bool = False


def _variants(unit_m: float) -> tuple[Variant, ...]:
    base = MapConfig(unit_m=unit_m)
    return (
        Variant("median, margin 2 cm, ≥ 2 returns (default)", base),
        Variant("median, no margin", replace(base, edge_margin_m=0.0)),
        Variant("median, margin 1 cm", replace(base, edge_margin_m=0.01)),
        Variant("max (> 3 cm from the median dropped), margin 2 cm", replace(base, estimator="max")),
        Variant("max, no margin", replace(base, estimator="max", edge_margin_m=0.0)),
        Variant("median, margin 2 cm, ≥ 1 return", replace(base, min_returns=1)),
        Variant("median, margin 2 cm, ≥ 3 returns", replace(base, min_returns=3)),
        Variant(f"default, {SUBFRAMES} frames per action", base, SUBFRAMES),
        Variant("default, pose noise (5 mm, 0.5°, 0.5° sd)", base, 1, True),
        Variant("default, no ceilings (rays do not cap unseen cells)", replace(base, carve=False)),
    )


POSE_NOISE = PoseNoise(position_m=0.005, yaw_rad=np.radians(0.5), tilt_rad=np.radians(0.5))


@dataclass(frozen=True)
class Frames:
    """One run's frames in the world frame: (points, points with pose noise, whether at the end of an action)."""

    exact: tuple[np.ndarray, ...]
    noisy_pose: tuple[np.ndarray, ...]
    origins: tuple[np.ndarray, ...]  # the imager's world position per frame (exact; the noisy pose's beside it)
    noisy_origins: tuple[np.ndarray, ...]
    at_action_end: tuple[bool, ...]
    sense_ms: tuple[float, ...]  # capture + placement of each end-of-action frame
    actions: int
    success: bool


def _world(rover: Rover, rng: np.random.Generator, pose_rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """The frame's points and the imager's position in the world: with the tracked pose, then with pose noise."""
    frame = rover.range_image(rng)
    if frame.origin_m is None:
        raise ValueError("the rover's imager gave a frame without its origin: its rays cannot be placed")
    pos, rot = tracked_chassis_pose(rover)
    npos, nrot = tracked_chassis_pose(rover, pose_rng, POSE_NOISE)
    points, origin = frame.points_m, frame.origin_m
    return points @ rot.T + pos, points @ nrot.T + npos, rot @ origin + pos, nrot @ origin + npos


def record_frames(pattern: str, seed: int, subframes: int = SUBFRAMES) -> Frames:
    """Drive the instructor's path on the field and keep every frame (start, within and after each action)."""
    field = generate(pattern, seed, FieldConfig())
    config = RoverConfig(imager=IMAGER)
    rover = Rover(field, config)
    found = Instructor().search(rover)
    actions = found.actions if found.found else ("forward",) * 12  # no path: drive straight until the run ends
    shadow = Rover(field, config)
    rng = np.random.default_rng([seed, 1])
    pose_rng = np.random.default_rng([seed, 2])
    exact: list[np.ndarray] = []
    noisy: list[np.ndarray] = []
    origins: list[np.ndarray] = []
    noisy_origins: list[np.ndarray] = []
    ends: list[bool] = []
    sense_ms: list[float] = []

    def keep(r: Rover, end: bool) -> None:
        t0 = time.perf_counter()
        a, b, o, no = _world(r, rng, pose_rng)
        if end:
            sense_ms.append(1e3 * (time.perf_counter() - t0))
        exact.append(a)
        noisy.append(b)
        origins.append(o)
        noisy_origins.append(no)
        ends.append(end)

    def on_action(before: RoverSnapshot, action: str, outcome: Outcome) -> None:
        del action
        shadow.restore(before)
        shadow.sim.data.ctrl[:] = rover.sim.data.ctrl  # the action's wheel speeds (the snapshot held the previous)
        steps = round((rover.sim.time - before.sim.time) / rover.sim.timestep)
        for k in range(1, subframes):
            shadow.sim.step(steps * k // subframes - steps * (k - 1) // subframes)
            mujoco.mj_forward(shadow.sim.model, shadow.sim.data)
            keep(shadow, False)
        keep(rover, True)
        del outcome

    start = rover.reset()
    keep(rover, True)
    run = drive_run(rover, ActionSequence(actions), start, on_action=on_action)
    return Frames(tuple(exact), tuple(noisy), tuple(origins), tuple(noisy_origins), tuple(ends), tuple(sense_ms),
                  len(run.actions), run.final.success)  # fmt: skip


@dataclass(frozen=True)
class Row:
    label: str
    pattern: str
    seen_share: float  # mean over fields
    within_share: float  # pooled: within / seen over all fields
    worst_within_share: float
    too_high: int  # seen posts estimated more than half a unit too high, over all fields
    too_low: int
    update_ms_mean: float
    update_ms_p95: float
    # the posts never seen, as the envisaging rover's model fills them (tallest known neighbour, capped by the
    # ceilings when the map has them), against the truth: within half a unit, too high, too low (over all fields)
    unseen_within: int = 0
    unseen_high: int = 0
    unseen_low: int = 0


def _row(variant: Variant, pattern: str, records: Sequence[tuple[int, Frames]], unit_m: float) -> Row:
    """One map configuration fed every run's frames: its accuracy over the seen posts and the unseen ones."""
    seen, within, high, low, worst, times, shares = 0, 0, 0, 0, 1.0, [], []
    unseen = np.zeros(3, dtype=np.int64)
    for seed, frames in records:
        field = generate(pattern, seed, FieldConfig())
        tmap = TerrainMap(Footprint.of(field), variant.config)
        points = frames.noisy_pose if variant.pose_noise else frames.exact
        origins = frames.noisy_origins if variant.pose_noise else frames.origins
        for pts, origin, end in zip(points, origins, frames.at_action_end, strict=True):
            if not end and variant.frames_per_action == 1:
                continue
            t0 = time.perf_counter()
            tmap.integrate(pts, origin)
            times.append(1e3 * (time.perf_counter() - t0))
        acc = map_accuracy(tmap, field, unit_m)
        seen, within, high, low = seen + acc.seen, within + acc.within, high + acc.too_high, low + acc.too_low
        shares.append(acc.seen_share)
        if acc.seen:
            worst = min(worst, acc.within_share)
        fill = fill_accuracy(tmap, field, unit_m)
        unseen += (fill.within, fill.too_high, fill.too_low)
    return Row(
        variant.label, pattern, float(np.mean(shares)), within / seen if seen else float("nan"), worst, high, low,
        float(np.mean(times)), float(np.percentile(times, 95)), *(int(v) for v in unseen),
    )  # fmt: skip


def measure(
    patterns: Sequence[str] = PATTERNS, seeds: Sequence[int] = SEEDS, subframes: int = SUBFRAMES
) -> tuple[list[Row], dict[str, float], dict[str, str]]:
    """The rows of the table, the mean sensing time per frame (ms) and the runs' summary per pattern."""
    unit_m = FieldConfig().unit_m
    variants = _variants(unit_m)
    rows: list[Row] = []
    sense: dict[str, float] = {}
    runs: dict[str, str] = {}
    for pattern in patterns:
        records = [(seed, record_frames(pattern, seed, subframes)) for seed in seeds]
        sense[pattern] = float(np.mean([ms for _, f in records for ms in f.sense_ms]))
        crossed = sum(f.success for _, f in records)
        actions = sum(f.actions for _, f in records)
        runs[pattern] = f"{crossed}/{len(records)} crossed, {actions} actions"
        rows += [_row(variant, pattern, records, unit_m) for variant in variants]
    return rows, sense, runs


def _share(count: int, row: Row) -> str:
    total = count + row.unseen_high + row.unseen_low
    return f"{100 * count / total:.1f} %" if total else "—"


def report(patterns: Sequence[str] = PATTERNS, seeds: Sequence[int] = SEEDS) -> str:
    t0 = time.perf_counter()
    rows, sense, runs = measure(patterns, seeds)
    wall = time.perf_counter() - t0
    table = "\n".join(
        f"| {r.pattern} | {r.label} | {100 * r.seen_share:.1f} % | {100 * r.within_share:.1f} % | "
        f"{100 * r.worst_within_share:.1f} % | {r.too_high} / {r.too_low} | {r.update_ms_mean:.2f} | "
        f"{r.update_ms_p95:.2f} | {_share(r.unseen_within, r)} | {r.unseen_high} / {r.unseen_low} |"
        for r in rows
    )
    seeds_text = f"{seeds[0]}–{seeds[-1]}" if len(seeds) > 1 else f"{seeds[0]}"
    runs_text = "; ".join(f"{p}: {runs[p]}" for p in patterns)
    sense_text = ", ".join(f"{sense[p]:.2f} ms ({p})" for p in patterns)
    return (
        "### Terrain: the rover's own map\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only terrain-mapping`\n\n"
        f"{len(seeds)} held-out fields of each pattern (seeds {seeds_text}; 12 × 12 posts of 10 cm, half-cubic "
        "unit 5 cm, up to 4 units), the instructor's path driven, the range imager's noise 1 cm per metre of range "
        f"(SR-3000-like), a frame at the start and after each action ({runs_text}). Seen: known posts / all posts "
        "(mean over fields). Within ½ unit: of the seen posts, those whose height (snapped to 5 cm) is the true one, "
        "pooled over the fields, and the worst field; too high / low: seen posts off by more than half a unit, "
        "over all fields. Unseen: the posts never seen, filled as envisage's model fills them (the tallest known "
        "neighbour, capped by the map's ceilings where it has them), against the truth. "
        "Update: one `TerrainMap.integrate` of one frame (its ceilings included); taking the "
        f"frame and placing it with the tracked pose cost {sense_text} more per frame.\n\n"
        "| pattern | map | seen | within ½ unit | worst field | too high / low | update ms (mean) | update ms (p95) | "
        "unseen, filled within ½ unit | unseen too high / low |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n"
        f"{table}\n\n"
        f"Wall time {wall:.0f} s on one process."
    )
