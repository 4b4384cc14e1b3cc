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
T = TypeVar("T")


@dataclass(frozen=True)
class SceneBuild:
    posts: int  # rows × cols
    boxes: int  # after merging
    merge_s: float
    xml_s: float  # MJCF text of the whole scene (merging included)
    compile_s: float  # MuJoCo's compile of that text with the rover
    step_ms: float  # one mj_step of the compiled scene


def _timed(fn: Callable[[], T]) -> tuple[T, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def build(n: int, seed: int = 0) -> SceneBuild:
    limits = FieldLimits(max_rows=max(n, 1000), max_cols=max(n, 1000))
    field = generate("random", seed, FieldConfig(rows_per_pallet=n, cols=n), limits)
    boxes, merge_s = _timed(lambda: merge_posts(field.heights_m))
    xml, xml_s = _timed(lambda: scene_xml(field, SceneConfig()))
    model, compile_s = _timed(lambda: compose_scene(rover_xml(), xml, robot_file=ROVER_FILE))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data)  # the first step allocates; time the next
    _, step_s = _timed(lambda: mujoco.mj_step(model, data))
    return SceneBuild(n * n, len(boxes), merge_s, xml_s, compile_s, 1e3 * step_s)


def report(sizes: tuple[int, ...] = SIZES) -> str:
    builds = [build(n) for n in sizes]
    rows = "\n".join(
        f"| {round(math.sqrt(b.posts))}² | {b.boxes:,} | {b.merge_s:.2f} | {b.xml_s:.2f} | {b.compile_s:.2f} | "
        f"{b.step_ms:.1f} |"
        for b in builds
    )
    first, last = builds[0], builds[-1]
    total = [b.xml_s + b.compile_s for b in (first, last)]
    exponent = math.log(total[1] / total[0]) / math.log(last.posts / first.posts)
    return (
        "## Terrain: building the scene of a large field\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only terrain-scene-size`\n\n"
        "| random field | merged boxes | merge s | MJCF s (with merge) | MuJoCo compile s | one mj_step ms |\n"
        f"|---|---|---|---|---|---|\n{rows}\n\n"
        f"MJCF plus compile grows as posts^{exponent:.2f} from {first.posts:,} to {last.posts:,} posts (1 = linear). "
        "The default field limit is 1000 × 1000 posts; a larger field is refused with a message naming "
        "`FieldLimits`, and the last row raises the limit to measure it.\n"
    )
