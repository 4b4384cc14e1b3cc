"""How scene building grows with the field: merging posts, writing MJCF, compiling it in MuJoCo, one physics step.

``python -m planlearn.bench --only terrain-scene-size`` prints a Markdown section. Fields of n × n random posts
(n = 400, 1000, 2000); the default :class:`~planlearn.terrain.world.stepfield.FieldLimits` stop at 1000 × 1000, so
the 2000 × 2000 row raises them, as a caller who needs such a field would. Each figure is one run (they take seconds
to a minute); the exponent is the slope of log time against log posts between the first and last size.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import mujoco

from planlearn.sim.model import compose_scene
from planlearn.terrain.world.scene import ROVER_FILE, SceneConfig, merge_posts, rover_xml, scene_xml
from planlearn.terrain.world.stepfield import FieldConfig, FieldLimits, generate

SIZES = (400, 1000, 2000)
COMPILED = (400, 1000)  # MuJoCo's compile of 2000² would take the better part of an hour (its exponent is ~2)
T = TypeVar("T")


@dataclass(frozen=True)
class SceneBuild:
    posts: int  # rows × cols
    boxes: int  # after merging
    merge_s: float
    xml_s: float  # MJCF text of the whole scene (merging included)
    compile_s: float | None  # MuJoCo's compile of that text with the rover (None: not run)
    step_ms: float | None  # one mj_step of the compiled scene


def _timed(fn: Callable[[], T]) -> tuple[T, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def build(n: int, seed: int = 0, compile_scene: bool = True) -> SceneBuild:
    limits = FieldLimits(max_rows=max(n, 1000), max_cols=max(n, 1000))
    field = generate("random", seed, FieldConfig(rows_per_pallet=n, cols=n), limits)
    boxes, merge_s = _timed(lambda: merge_posts(field.heights_m))
    xml, xml_s = _timed(lambda: scene_xml(field, SceneConfig()))
    if not compile_scene:
        return SceneBuild(n * n, len(boxes), merge_s, xml_s, None, None)
    model, compile_s = _timed(lambda: compose_scene(rover_xml(), xml, robot_file=ROVER_FILE))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data)  # the first step allocates; time the next
    _, step_s = _timed(lambda: mujoco.mj_step(model, data))
    return SceneBuild(n * n, len(boxes), merge_s, xml_s, compile_s, 1e3 * step_s)


def _exponent(a: SceneBuild, b: SceneBuild, seconds: Callable[[SceneBuild], float | None]) -> str:
    ta, tb = seconds(a), seconds(b)
    if ta is None or tb is None or ta <= 0 or tb <= 0:
        return "—"
    return f"{math.log(tb / ta) / math.log(b.boxes / a.boxes):.2f}"


def _cell(value: float | None, digits: int) -> str:
    return "not run" if value is None else f"{value:.{digits}f}"


def report(sizes: tuple[int, ...] = SIZES, compiled: tuple[int, ...] = COMPILED) -> str:
    builds = [build(n, compile_scene=n in compiled) for n in sizes]
    rows = "\n".join(
        f"| {round(math.sqrt(b.posts))}² | {b.boxes:,} | {b.merge_s:.2f} | {b.xml_s:.2f} | "
        f"{_cell(b.compile_s, 2)} | {_cell(b.step_ms, 1)} |"
        for b in builds
    )
    first, last = builds[0], builds[-1]
    done = [b for b in builds if b.compile_s is not None]
    ours = _exponent(first, last, lambda b: b.xml_s)
    theirs = _exponent(done[0], done[-1], lambda b: b.compile_s) if len(done) > 1 else "—"
    return (
        "## Terrain: building the scene of a large field\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only terrain-scene-size`\n\n"
        "| random field | merged boxes | merge s | MJCF s (with merge) | MuJoCo compile s | one mj_step ms |\n"
        f"|---|---|---|---|---|---|\n{rows}\n\n"
        f"planlearn's part (merging and MJCF) grows as boxes^{ours} from {first.boxes:,} to {last.boxes:,} boxes "
        f"(1 = linear); MuJoCo's compile of the scene as boxes^{theirs}, so it is not run past "
        f"{max(compiled)}². A scene of more than `SceneConfig.max_boxes` (50,000) boxes is refused before "
        "compiling, with a message; the field limits (`FieldLimits`, 1000 × 1000 posts by default) bound what "
        "can be read or generated at all, and the last row raises them to measure it.\n"
    )
