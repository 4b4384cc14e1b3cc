"""Terrain speed figures: merged vs one-box-per-post scenes, and the cost of one simulated one-second action.

``python -m planlearn.bench --only terrain-scene`` prints a Markdown section (docs/terrain.md quotes it). Timings
are the best of interleaved repeats on the same machine in the same run (the least disturbed by other load on a
shared machine), and the comparisons are ratios within one run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import mujoco

from planlearn.bench.timing import best_of
from planlearn.terrain.control.calibration import drive_forward
from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.scene import SceneConfig, post_boxes
from planlearn.terrain.world.stepfield import FieldConfig, StepField, generate


@dataclass(frozen=True)
class MergeComparison:
    posts: int  # posts above the floor
    geoms_merged: int  # terrain boxes after merging
    geoms_per_post: int
    model_geoms_merged: int  # all geoms of the compiled scene (floor and rover included)
    model_geoms_per_post: int
    us_per_step_merged: float
    us_per_step_per_post: float
    contacts_merged: float  # mean contacts per step on the same drive
    contacts_per_post: float

    @property
    def speedup(self) -> float:
        return self.us_per_step_per_post / self.us_per_step_merged


DRIVE = ("forward", "forward-left", "forward", "forward-right", "forward", "forward") * 2


def _time_drive(rover: Rover, actions: Sequence[str]) -> tuple[float, int, float]:
    """Wall time, physics steps and mean contacts of a fixed action sequence from the start."""
    rover.reset()
    steps = contacts = 0
    t0 = time.perf_counter()
    for name in actions:
        before = rover.sim.time
        rover.apply(name)
        n = round((rover.sim.time - before) / rover.sim.timestep)
        steps += n
        contacts += rover.sim.data.ncon * n
    return time.perf_counter() - t0, steps, contacts / max(steps, 1)


def compare_merging(field: StepField, config: RoverConfig | None = None, repeats: int = 5) -> MergeComparison:
    """Drive the same actions on the merged and the one-box-per-post scene of ``field``, interleaved."""
    config = config or RoverConfig()
    per_post = replace(config, scene=replace(config.scene, merge_posts=False))
    merged_rover, per_post_rover = Rover(field, config), Rover(field, per_post)
    actions = DRIVE
    timings: dict[str, list[float]] = {"merged": [], "per_post": []}
    contacts = {}
    for _ in range(repeats):
        for key, rover in (("merged", merged_rover), ("per_post", per_post_rover)):
            wall, steps, mean_contacts = _time_drive(rover, actions)
            timings[key].append(1e6 * wall / max(steps, 1))  # µs per step
            contacts[key] = mean_contacts
    return MergeComparison(
        posts=int((field.heights_m > 0).sum()),
        geoms_merged=len(post_boxes(field, merge=True)),
        geoms_per_post=len(post_boxes(field, merge=False)),
        model_geoms_merged=merged_rover.sim.model.ngeom,
        model_geoms_per_post=per_post_rover.sim.model.ngeom,
        us_per_step_merged=min(timings["merged"]),
        us_per_step_per_post=min(timings["per_post"]),
        contacts_merged=contacts["merged"],
        contacts_per_post=contacts["per_post"],
    )


@dataclass(frozen=True)
class ActionTiming:
    actions: int
    steps: int
    ms_per_action: float  # Rover.apply: one simulated second with its outcome checks
    steps_per_s: float
    raw_us_per_step: float  # bare mj_step on the same model and states, for the overhead ratio
    rover_us_per_step: float

    @property
    def overhead(self) -> float:
        return self.rover_us_per_step / self.raw_us_per_step - 1


def time_actions(fields: Sequence[StepField], config: RoverConfig | None = None, repeats: int = 3) -> ActionTiming:
    """Always-forward runs on ``fields``: wall time per action, and raw ``mj_step`` over the same steps."""
    config = config or RoverConfig()
    rovers = [Rover(f, config) for f in fields]
    counts = [drive_forward(r).actions for r in rovers]

    def through_rover() -> None:
        for rover in rovers:
            drive_forward(rover)

    def raw() -> None:
        for rover, n in zip(rovers, counts, strict=True):
            rover.reset()
            rover.sim.data.ctrl[:] = config.wheel_speed_rad_s
            mujoco.mj_step(rover.sim.model, rover.sim.data, n * round(config.action_s / rover.sim.timestep))

    steps = sum(n * round(config.action_s / r.sim.timestep) for r, n in zip(rovers, counts, strict=True))
    rover_s, raw_s = math.inf, math.inf
    for _ in range(repeats):  # interleaved, so that both see the same background load
        rover_s = min(rover_s, best_of(through_rover, 1))
        raw_s = min(raw_s, best_of(raw, 1))
    return ActionTiming(
        actions=sum(counts),
        steps=steps,
        ms_per_action=1e3 * rover_s / sum(counts),
        steps_per_s=steps / rover_s,
        raw_us_per_step=1e6 * raw_s / steps,
        rover_us_per_step=1e6 * rover_s / steps,
    )


def report(n_fields: int = 10, seed: int = 0, pattern: str = "rubble") -> str:
    # Rubble by default: its pillars split the runs of equal posts, the harder case for merging, and the figures in
    # docs/terrain.md were measured on it (it was the default random field then).
    scene = SceneConfig()
    fields = [generate(pattern, seed + i) for i in range(n_fields)]
    course = generate(pattern, seed, FieldConfig(pallets=3))
    merge_one, merge_three = compare_merging(fields[0]), compare_merging(course)
    timing = time_actions(fields)
    rows = "\n".join(
        f"| {name} | {m.posts} | {m.geoms_per_post} → {m.geoms_merged} | {m.us_per_step_per_post:.1f} → "
        f"{m.us_per_step_merged:.1f} ({m.speedup:.2f}×) | {m.contacts_per_post:.1f} → {m.contacts_merged:.1f} |"
        for name, m in ((f"1 pallet (seed {seed})", merge_one), (f"3 pallets (seed {seed})", merge_three))
    )
    return (
        "## Terrain: merged posts and the cost of an action\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only terrain-scene`\n\n"
        f"| {pattern} field | posts | boxes per post → merged | µs per step | contacts per step |\n"
        f"|---|---|---|---|---|\n{rows}\n\n"
        f"Timestep {scene.timestep_s * 1e3:g} ms, so one action = {round(1 / scene.timestep_s)} steps. "
        f"Always-forward on {n_fields} {pattern} fields ({timing.actions} actions, {timing.steps} steps): "
        f"**{timing.ms_per_action:.2f} ms per one-second action**, {timing.steps_per_s:,.0f} steps/s "
        f"({timing.rover_us_per_step:.1f} µs per step through `Rover.apply` against {timing.raw_us_per_step:.1f} µs "
        f"for bare `mj_step`: {timing.overhead:+.0%} for the outcome checks).\n"
    )


def drive_once(merge: bool, pallets: int, seed: int = 0) -> None:
    """The fixed drive of ``compare_merging`` once, for an instruction count that load cannot disturb:
    ``valgrind --tool=callgrind --toggle-collect=mj_step python -m planlearn.bench --drive merged``."""
    config = RoverConfig(scene=SceneConfig(merge_posts=merge))
    rover = Rover(generate("rubble", seed, FieldConfig(pallets=pallets)), config)
    for name in DRIVE:
        rover.apply(name)
