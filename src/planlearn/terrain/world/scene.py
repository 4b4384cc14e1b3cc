"""The MuJoCo scene of a step field: floor, merged post boxes and the rover, in Menagerie layout.

The scene file is generated and ``<include>``s ``models/rover.xml``, so the robot stays one hand-written file.
Posts of equal height that touch are merged into one box (greedy maximal rectangles): fewer geoms means a cheaper
broad phase and fewer contacts, and no seams between coplanar boxes for a wheel to catch on. ``merge_posts=False``
builds one box per post, the baseline that ``planlearn.bench.terrain_scene`` compares against.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from planlearn.errors import PlanlearnError
from planlearn.sim import compose_scene
from planlearn.terrain.world.stepfield import StepField

ROVER_XML_PATH = Path(__file__).resolve().parent / "models" / "rover.xml"
ROVER_FILE = "rover.xml"
TERRAIN_GROUP = 0  # geom group of everything the range imager can see (the rover is in group 1)


@dataclass(frozen=True)
class SceneConfig:
    """Physics options and the floor around the field."""

    timestep_s: float = 0.005
    """The physics step (seconds): the contact time constant of 20 ms is 4 steps (10 ms would be MuJoCo's limit)."""
    solver_iterations: int = 20
    """The cap on Newton iterations (it converges in a few on this small model; the cap bounds the worst case)."""
    ls_iterations: int = 8
    """The cap on line-search iterations per solver iteration."""
    cone: str = "elliptic"
    """The friction cone. Skid steering drags every tyre sideways as it rolls; the pyramidal cone (condim 3) is the
    diamond inscribed in the friction circle and under-grips diagonally. Elliptic costs ~15 % more per step."""
    impratio: float = 1.0
    """MuJoCo's ratio of frictional to normal constraint impedance."""
    start_area_m: float = 1.5
    """Flat floor shown before row 0 (metres)."""
    runout_m: float = 1.5
    """Flat floor shown after the last row (metres)."""
    terrain_friction: float = 0.5
    """The posts' and floor's sliding friction (wood); the tyres' 1.0 wins in a wheel contact (MuJoCo takes the
    larger)."""
    merge_posts: bool = True
    """Merge touching posts of equal height into one box (False: one box per post)."""
    max_boxes: int = 50_000
    """The most boxes a scene may have; a larger one is refused (``SceneTooLargeError``) before compiling. MuJoCo's
    compile time grows about with the square of the geoms (400² random posts: 35k boxes, 4 s; 1000²: 219k boxes,
    over 3 minutes); a pallet is under 100 boxes."""


@dataclass(frozen=True)
class PostBox:
    """A block of posts of one height: rows ``[row, row+rows)``, columns ``[col, col+cols)``."""

    row: int
    col: int
    rows: int
    cols: int
    height_m: float


# The marker of a covered post: a plain object equals nothing but itself, so never a height.
_COVERED = object()


def merge_posts(heights_m: np.ndarray) -> list[PostBox]:
    """Cover every post taller than the floor with rectangles of equal height, greedily taking the larger of
    the across-first and along-first maximal rectangle at each uncovered post (row-major order; a tie goes to
    across-first).

    The scene, and so every simulation, depends on this exact list of boxes (``tests/terrain/world/test_merge.py``
    holds the first, mask-based implementation and compares). Cells are checked as a rectangle grows, so a box
    costs about its own area: linear in the posts, where a mask of the whole grid per box was quadratic.
    """
    n_rows, n_cols = heights_m.shape
    # The heights as Python lists, by row and by column: slices of them compare in C without numpy's per-call
    # cost, which dominates for the many small boxes of a rough field. A covered post holds _COVERED, so
    # "uncovered and of height h" is one comparison. astype(object) keeps the values, so == is numpy's ==.
    cells = heights_m.astype(object)
    cells[heights_m <= 0] = _COVERED  # floor-level posts need no box (NaN is not <= 0: it gets a box, as before)
    by_row: list[list[object]] = cells.tolist()
    by_col: list[list[object]] = cells.T.tolist()
    boxes = []
    for r in range(n_rows):
        row = by_row[r]
        c = 0
        while c < n_cols:
            h = row[c]
            if h is _COVERED:
                c += 1
                continue
            rows, cols = _largest_rectangle(by_row, by_col, r, c, h)
            if rows == 1:
                row[c : c + cols] = [_COVERED] * cols
                for j in range(c, c + cols):
                    by_col[j][r] = _COVERED
            else:
                for i in range(r, r + rows):
                    by_row[i][c : c + cols] = [_COVERED] * cols
                for j in range(c, c + cols):
                    by_col[j][r : r + rows] = [_COVERED] * rows
            boxes.append(PostBox(r, c, rows, cols, float(h)))  # type: ignore[arg-type]  # a number: not _COVERED
            c += cols
    return boxes


def _largest_rectangle(
    by_row: list[list[object]], by_col: list[list[object]], r: int, c: int, h: object
) -> tuple[int, int]:
    """(rows, cols) of the larger rectangle of uncovered posts of height ``h`` at (r, c), across first on a tie:
    across first is the run along row r, then as many rows below as keep all of it; along first is the run down
    column c, then as many columns to the right as keep all of it."""
    if h != h:  # NaN equals no other post: a box of its own (as the mask of equal heights had it)
        return 1, 1
    row, col = by_row[r], by_col[c]
    n_rows, n_cols = len(col), len(row)
    end = c + 1
    while end < n_cols and row[end] == h:
        end += 1
    bottom = r + 1
    while bottom < n_rows and col[bottom] == h:
        bottom += 1
    across, down = end - c, bottom - r
    if across == 1 or down == 1:
        # Then both rectangles are the same run: across first cannot grow past the run down (the rows below must
        # hold column c), along first not past the run across.
        return down, across
    # A list compares equal when each pair of items is identical or ==; h is not NaN, so identity implies ==, and
    # the slice test is exactly "every post in it is uncovered and of height h".
    run = [h] * across
    deep = r + 1
    while deep < bottom and by_row[deep][c:end] == run:
        deep += 1
    run = [h] * down
    wide = c + 1
    while wide < end and by_col[wide][r:bottom] == run:
        wide += 1
    deep, wide = deep - r, wide - c
    return (deep, across) if deep * across >= down * wide else (down, wide)


def post_boxes(field: StepField, merge: bool = True) -> list[PostBox]:
    """The boxes the scene is built from: merged, or one per post."""
    if merge:
        return merge_posts(field.heights_m)
    rows, cols = np.nonzero(field.heights_m > 0)
    return [PostBox(int(r), int(c), 1, 1, float(field.heights_m[r, c])) for r, c in zip(rows, cols, strict=True)]


def _box_geom(field: StepField, box: PostBox, index: int, max_height_m: float) -> str:
    w = field.post_width_m
    x = (box.row + box.rows / 2) * w
    y = (box.col + box.cols / 2) * w - field.width_m / 2
    shade = 0.35 + 0.5 * box.height_m / max_height_m  # taller posts lighter, so the viewer shows the relief
    return (
        f'    <geom name="post{index}" class="terrain" type="box" pos="{x:.6g} {y:.6g} {box.height_m / 2:.6g}"'
        f' size="{box.rows * w / 2:.6g} {box.cols * w / 2:.6g} {box.height_m / 2:.6g}"'
        f' rgba="{shade:.3f} {shade * 0.85:.3f} {shade * 0.6:.3f} 1"/>'
    )


class SceneTooLargeError(PlanlearnError):
    """A field whose MuJoCo scene would take minutes to compile (``SceneConfig.max_boxes``)."""


def scene_xml(
    field: StepField,
    config: SceneConfig = SceneConfig(),
    robot_file: str = ROVER_FILE,
    boxes: list[PostBox] | None = None,
) -> str:
    """MJCF text of the scene; it includes the rover as ``robot_file`` (``boxes``: the field's, if computed)."""
    boxes = post_boxes(field, config.merge_posts) if boxes is None else boxes
    tallest = max((b.height_m for b in boxes), default=1.0)
    floor_x0, floor_x1 = -config.start_area_m, field.length_m + config.runout_m
    geoms = "\n".join(_box_geom(field, box, i, tallest) for i, box in enumerate(boxes))
    mu = config.terrain_friction
    return f"""<mujoco model="stepfield">
  <include file="{robot_file}"/>
  <option timestep="{config.timestep_s}" integrator="implicitfast" cone="{config.cone}" solver="Newton"
          impratio="{config.impratio}"
          iterations="{config.solver_iterations}" ls_iterations="{config.ls_iterations}"/>
  <visual><global offwidth="640" offheight="480"/></visual>
  <default>
    <default class="terrain">
      <geom group="{TERRAIN_GROUP}" contype="1" conaffinity="0" condim="3" friction="{mu} 0.005 0.0001"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="{field.length_m / 2:.3f} 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" class="terrain" type="plane" pos="{(floor_x0 + floor_x1) / 2:.6g} 0 0"
          size="{(floor_x1 - floor_x0) / 2 + 2:.6g} {field.width_m / 2 + 2:.6g} 0.05" rgba="0.45 0.5 0.45 1"/>
{geoms}
    <site name="field_end" pos="{field.length_m:.6g} 0 0.001" size="0.005 {field.width_m / 2:.6g} 0.001"
          type="box" rgba="0.9 0.1 0.1 0.6" group="2"/>
  </worldbody>
</mujoco>
"""


def rover_xml() -> str:
    return ROVER_XML_PATH.read_text(encoding="utf-8")


def build_model(field: StepField, config: SceneConfig = SceneConfig()) -> mujoco.MjModel:
    """Compile the scene of ``field`` with the rover in it.

    Args:
        field: the step field.
        config: the physics options and the floor around the field.

    Returns:
        The compiled MuJoCo model: floor, post boxes and the rover at the start.

    Raises:
        SceneTooLargeError: the scene would have more than ``config.max_boxes`` boxes.
    """
    boxes = post_boxes(field, config.merge_posts)
    if len(boxes) > config.max_boxes:
        raise SceneTooLargeError(
            f"the field's MuJoCo scene would have {len(boxes):,} boxes ({field.rows} × {field.cols} posts), over "
            f"the limit of {config.max_boxes:,} (SceneConfig.max_boxes): compiling takes about the square of the "
            "boxes (minutes past it: the terrain-scene-size benchmark); use a smaller field"
        )
    return compose_scene(rover_xml(), scene_xml(field, config, boxes=boxes), robot_file=ROVER_FILE)


def export_scene(field: StepField, directory: str | Path, config: SceneConfig = SceneConfig()) -> Path:
    """Write ``scene.xml`` and ``rover.xml`` side by side, a scene that opens in ``python -m mujoco.viewer``.

    Args:
        field: the step field.
        directory: where to write the two files (made if missing).
        config: the physics options and the floor around the field.

    Returns:
        The path of ``scene.xml``.
    """
    from planlearn.io import atomic_write_text

    directory = Path(directory)
    atomic_write_text(directory / ROVER_FILE, rover_xml())
    atomic_write_text(directory / "scene.xml", scene_xml(field, config))
    return directory / "scene.xml"
