"""Why the cloned tree falls short of the instructor: measurements that bound what cloning can reach here.

Each section returns Markdown naming its command (``python -m planlearn.bench --only terrain-diagnostics-…``). They are
about the ``rubble`` fields (the first calibration of random fields, with pillars), on which cloning failed, and
share the instructor's paths on the 400 training fields of the learning recipe, instructed once into a work
directory (``make bench`` uses ``runs/terrain-rubble``; resumable; about 15 minutes on 2 processes):

* ``privileged`` — clone the same paths from *privileged* features the robot cannot sense: the true post heights
  ahead in the robot's frame, or, per candidate heading, the distance to the first edge the rover cannot climb.
  If even perfect terrain knowledge does not help the tree, the sensors are not what limits it.
* ``curve`` — the same with a quarter, half and all of the paths: does more data help?
* ``fragility`` — replay the instructor's paths open loop from the start shifted by millimetres or turned by a
  degree, beside always-forward from the same shifted starts: are the instructor's paths robust to the small
  deviations a learned controller makes?
* ``imager`` — re-record the same paths with the imager tilted up (it then sees the whole field from the start
  line) and regions reaching farther.
* ``receding`` — a receding-horizon instructor whose search ends ``lookahead_m`` ahead (it knows the terrain only
  about as far as the imager sees): its own success, and a tree cloned from its runs.
"""

from __future__ import annotations

import json
import math
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from planlearn.formats import JsonObject
from planlearn.parallel import make_executor
from planlearn.terrain.cloning.collect import log_path
from planlearn.terrain.cloning.experiment import Recipe
from planlearn.terrain.cloning.instruct import instruct, rerecord
from planlearn.terrain.control.controllers import TreeController
from planlearn.terrain.control.evaluate import evaluate
from planlearn.terrain.control.instructor import Instructor, InstructorConfig
from planlearn.terrain.control.policies import drive
from planlearn.terrain.learning.examples import read_examples
from planlearn.terrain.learning.features import (
    REGIONS,
    FeatureConfig,
    FeatureExtractor,
    Region,
    feature_names,
    tracker_features,
)
from planlearn.terrain.learning.learners import SklearnTreeLearner
from planlearn.terrain.learning.sensing import record
from planlearn.terrain.learning.trees import TreeModel, model_from_json, model_to_json
from planlearn.terrain.world.rover import Outcome, Pose, Rover, RoverConfig
from planlearn.terrain.world.sensors import RangeImagerConfig
from planlearn.terrain.world.sources import FieldSource, sources_from_seeds
from planlearn.terrain.world.stepfield import StepField

PY = ".venv/bin/python -m planlearn.bench --only terrain-diagnostics-"
RUBBLE = Recipe(pattern="rubble")
CLIMB_LIMIT_M = 0.075  # a step up this high stops the rover (it climbs 7.5 cm and not 10: docs/terrain.md)


# ---- privileged features ----------------------------------------------------------------------------------------
def heights_at(field: StepField, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Surface heights under world points (vectorised ``StepField.height_at``; the floor, 0, off the field)."""
    w = field.post_width_m
    row = np.floor(x_m / w).astype(int)
    col = np.floor((y_m + field.width_m / 2) / w).astype(int)
    inside = (row >= 0) & (row < field.rows) & (col >= 0) & (col < field.cols)
    out = np.zeros(np.shape(x_m))
    out[inside] = field.heights_m[row[inside], col[inside]]
    return out


def _to_world(pose: Pose, ahead: np.ndarray, left: np.ndarray, turn_rad: float = 0.0) -> tuple[np.ndarray, ...]:
    c, s = math.cos(pose.yaw_rad + turn_rad), math.sin(pose.yaw_rad + turn_rad)
    return pose.x_m + c * ahead - s * left, pose.y_m + s * ahead + c * left


GRID_AHEAD_M = np.arange(-0.3, 2.01, 0.1)
GRID_LEFT_M = np.arange(-0.6, 0.61, 0.1)


def height_grid(field: StepField, pose: Pose) -> np.ndarray:
    """True heights on a 0.1 m grid from 0.3 m behind to 2 m ahead and ±0.6 m across, relative to under the robot."""
    ahead, left = np.meshgrid(GRID_AHEAD_M, GRID_LEFT_M, indexing="ij")
    h = heights_at(field, *_to_world(pose, ahead, left))
    return (h - heights_at(field, np.array([pose.x_m]), np.array([pose.y_m]))[0]).ravel()


CORRIDOR_TURNS_RAD = np.radians(np.arange(-40, 41, 10))
CORRIDOR_S_M = np.arange(0.15, 2.4, 0.05)
TRACK_OFFSETS_M = np.array([-0.24, -0.20, -0.16, 0.16, 0.20, 0.24])  # the tyres' width, right then left


def corridor_clearances(field: StepField, pose: Pose) -> np.ndarray:
    """Per candidate heading: distance to the first step up the rover cannot climb under its left and its right
    tyres, and to the nearer of those and the field's side (3 m: none within the 2.4 m looked at)."""
    along, across = np.meshgrid(CORRIDOR_S_M, TRACK_OFFSETS_M, indexing="ij")
    out = []
    for turn in CORRIDOR_TURNS_RAD:
        h = heights_at(field, *_to_world(pose, along, across, turn))
        dists = []
        for profile in (h[:, 3:].max(axis=1), h[:, :3].max(axis=1)):
            blocked = np.nonzero(np.diff(profile) >= CLIMB_LIMIT_M)[0]
            dists.append(CORRIDOR_S_M[blocked[0] + 1] if len(blocked) else 3.0)
        lateral = pose.y_m + math.sin(pose.yaw_rad + turn) * CORRIDOR_S_M
        off = np.nonzero(np.abs(lateral) > field.width_m / 2 - 0.1)[0]
        out += [*dists, min(*dists, CORRIDOR_S_M[off[0]] if len(off) else 3.0)]
    return np.array(out)


PRIVILEGED: dict[str, Callable[[StepField, Pose], np.ndarray]] = {
    "true heights ahead (23 × 13 grid)": height_grid,
    "corridor clearances (9 headings)": corridor_clearances,
}


def privileged_features(kind: str, field: StepField, rover: Rover, previous: Pose | None) -> np.ndarray:
    pose, attitude = rover.pose(), rover.attitude()
    extra = [attitude.pitch_rad, attitude.roll_rad, *tracker_features(pose, previous)]
    return np.concatenate([PRIVILEGED[kind](field, pose), extra])


@dataclass(frozen=True)
class _PathJob:
    source: FieldSource
    actions: tuple[str, ...]
    kind: str


def _record_privileged(job: _PathJob) -> np.ndarray:
    field = job.source.load()
    rover, rows, previous = Rover(field), [], None
    rover.reset()
    for action in job.actions:
        rows.append(privileged_features(job.kind, field, rover, previous))
        previous = rover.pose()
        rover.apply(action)
    return np.array(rows)


@dataclass(frozen=True)
class _DriveJob:
    source: FieldSource
    model: JsonObject  # JSON form
    kind: str


def _drive_privileged(job: _DriveJob) -> str:
    model, field = model_from_json(job.model), job.source.load()
    rover = Rover(field)
    previous: list[Pose | None] = [None]  # the tracker's pose before the last action

    def policy(r: Rover) -> str:
        x = privileged_features(job.kind, field, r, previous[0])
        previous[0] = r.pose()
        return model.predict_one(x)

    return drive(rover, policy).status.value


def logged_paths(workdir: Path, recipe: Recipe = RUBBLE) -> list[tuple[FieldSource, tuple[str, ...]]]:
    """The instructor's paths on the recipe's training fields, in the log's order (instructed first if need be)."""
    sources = sources_from_seeds(recipe.train_fields, recipe.train_seed, recipe.pattern)
    instruct(sources, workdir / "examples.csv", recipe.instructor, progress=True)  # resumes; nothing to do if done
    by_id = {s.field_id: s for s in sources}
    log = log_path(workdir / "examples.csv").read_text(encoding="utf-8")
    entries = [json.loads(line) for line in log.splitlines() if line.strip()]
    return [(by_id[e["field"]], tuple(e.get("actions", ()))) for e in entries
            if e.get("examples") and e.get("field") in by_id]  # fmt: skip


def clone_and_drive(paths: Sequence[tuple[FieldSource, tuple[str, ...]]], kind: str, tests: Sequence[FieldSource],
                    min_samples_leaf: int = 5, workers: int = 2) -> tuple[TreeModel, Counter[str]]:  # fmt: skip
    """Fit a tree to the paths' privileged features and drive it on ``tests``: the model and outcomes."""
    pool = make_executor(workers)
    recorded = dict(pool.map_unordered(_record_privileged, [_PathJob(s, a, kind) for s, a in paths]))
    X = np.vstack([recorded[_PathJob(s, a, kind)] for s, a in paths])
    y = np.array([action for _, actions in paths for action in actions])
    names = [f"f{i}" for i in range(X.shape[1])]
    model = SklearnTreeLearner(min_samples_leaf=min_samples_leaf).fit(X, y, names).model_
    jobs = [_DriveJob(s, model_to_json(model), kind) for s in tests]
    return model, Counter(status for _, status in pool.map_unordered(_drive_privileged, jobs))


def _rate(outcomes: Counter[str]) -> str:
    n = sum(outcomes.values())
    if n == 0:
        return "no runs"
    fails = ", ".join(f"{k} {v}" for k, v in outcomes.most_common() if k != "success")
    return f"{outcomes['success']}/{n} = {outcomes['success'] / n:.0%} ({fails or 'no failures'})"


def section_privileged(workdir: Path, n_tests: int = 50, workers: int = 2) -> str:
    paths, tests = logged_paths(workdir), sources_from_seeds(n_tests, RUBBLE.test_seed, RUBBLE.pattern)
    rows = []
    for kind in PRIVILEGED:
        for leaf in (3, 10):
            model, outcomes = clone_and_drive(paths, kind, tests, leaf, workers)
            rows.append(f"| {kind} | {leaf} | {model.n_leaves} | {_rate(outcomes)} |")
    return (
        f"## Terrain diagnostics: cloning the instructor from privileged features\n\nCommand: `{PY}privileged`"
        f"\n\nThe instructor's {len(paths)} logged training paths, recorded with features the robot "
        f"cannot sense (plus pitch, roll and the tracker's three), tree driven closed loop on {n_tests} held-out "
        "fields:\n\n| privileged features | min samples per leaf | leaves | tree crosses |\n"
        "|---|---|---|---|\n" + "\n".join(rows) + "\n"
    )


def section_curve(workdir: Path, n_tests: int = 50, workers: int = 2) -> str:
    paths, tests = logged_paths(workdir), sources_from_seeds(n_tests, RUBBLE.test_seed, RUBBLE.pattern)
    kind = "corridor clearances (9 headings)"
    rows = []
    for share in (0.25, 0.5, 1.0):
        part = paths[: max(1, round(share * len(paths)))]
        model, outcomes = clone_and_drive(part, kind, tests, 5, workers)
        rows.append(f"| {len(part)} | {sum(len(a) for _, a in part)} | {model.n_leaves} | {_rate(outcomes)} |")
    return (
        f"## Terrain diagnostics: does more data help?\n\nCommand: `{PY}curve`\n\nPrivileged corridor "
        f"features, min samples per leaf 5, {n_tests} held-out fields:\n\n"
        "| paths | examples | leaves | tree crosses |\n|---|---|---|---|\n" + "\n".join(rows) + "\n"
    )


# ---- fragility -------------------------------------------------------------------------------------------------
PERTURBATIONS: tuple[tuple[float, float], ...] = ((0.0, 0.0), (0.002, 0.0), (0.005, 0.0), (0.02, 0.0), (0.0, 0.02),
                                                  (0.0, 0.05))  # fmt: skip


def perturb_start(rover: Rover, dy_m: float, dyaw_rad: float) -> Outcome:
    """Reset, then shift the rover sideways and turn it about z in place (it is at rest on the start area)."""
    rover.reset()
    data, q = rover.sim.data, rover.root_qpos_address
    data.qpos[q + 1] += dy_m
    turn = np.array([math.cos(dyaw_rad / 2), 0.0, 0.0, math.sin(dyaw_rad / 2)])
    quat = np.empty(4)
    mujoco.mju_mulQuat(quat, turn, data.qpos[q + 3 : q + 7].copy())
    data.qpos[q + 3 : q + 7] = quat
    mujoco.mj_forward(rover.sim.model, data)
    return rover.observe()


@dataclass(frozen=True)
class _FragileJob:
    source: FieldSource
    actions: tuple[str, ...]  # empty: always-forward
    dy_m: float
    dyaw_rad: float


def _replay_perturbed(job: _FragileJob) -> str:
    rover = Rover(job.source.load())
    outcome = perturb_start(rover, job.dy_m, job.dyaw_rad)
    if not job.actions:
        while not outcome.done:
            outcome = rover.apply("forward")
        return outcome.status.value
    for action in job.actions:
        outcome = rover.apply(action)
    return outcome.status.value if outcome.done else "short"  # the path ran out before the goal


def section_fragility(workdir: Path, n_paths: int = 100, workers: int = 2) -> str:
    paths = logged_paths(workdir)[:n_paths]
    pool = make_executor(workers)
    rows = []
    for dy, dyaw in PERTURBATIONS:
        inst = Counter(r for _, r in pool.map_unordered(_replay_perturbed, [_FragileJob(s, a, dy, dyaw)
                                                                              for s, a in paths]))  # fmt: skip
        fwd = Counter(r for _, r in pool.map_unordered(_replay_perturbed, [_FragileJob(s, (), dy, dyaw)
                                                                             for s, _ in paths]))  # fmt: skip
        rows.append(f"| {1000 * dy:.0f} mm, {math.degrees(dyaw):.1f}° | {_rate(inst)} | {_rate(fwd)} |")
    return (
        f"## Terrain diagnostics: how fragile are the instructor's paths?\n\nCommand: `{PY}fragility`\n\n"
        f"The first {len(paths)} logged training paths replayed open loop from a start shifted sideways or turned "
        '("short": the path ended before the goal), and always-forward from the same starts on the same fields:'
        "\n\n| start perturbation | instructor's path | always-forward |\n|---|---|---|\n" + "\n".join(rows) + "\n"
    )


# ---- seeing farther --------------------------------------------------------------------------------------------
FAR_REGIONS: tuple[Region, ...] = (
    Region("far_left", (0.95, 1.50), (0.10, 0.32), "left track, three actions ahead"),
    Region("far_centre", (0.95, 1.50), (-0.10, 0.10), "between the tracks, three actions ahead"),
    Region("far_right", (0.95, 1.50), (-0.32, -0.10), "right track, three actions ahead"),
    Region("farther_left", (1.50, 2.20), (0.0, 0.60), "the left half, to the end of the tilted view"),
    Region("farther_right", (1.50, 2.20), (-0.60, 0.0), "the right half, to the end of the tilted view"),
    Region("far_left_flank", (0.95, 2.00), (0.32, 0.80), "far outside the left track"),
    Region("far_right_flank", (0.95, 2.00), (-0.80, -0.32), "far outside the right track"),
)


def section_imager(workdir: Path, n_tests: int = 50, workers: int = 2) -> str:
    """Re-record the logged paths with the imager tilted up and regions reaching farther; clone; drive."""
    import tempfile

    recipe = RUBBLE
    logged_paths(workdir, recipe)  # instructed first if need be
    sources = sources_from_seeds(recipe.train_fields, recipe.train_seed, recipe.pattern)
    tests = sources_from_seeds(n_tests, recipe.test_seed, recipe.pattern)
    rows = []
    for tilt in (0.0, 10.0):
        for far in (False, True):
            rover = RoverConfig(imager=RangeImagerConfig(tilt_up_deg=tilt))
            features = FeatureConfig(regions=tuple(REGIONS.values()) + (FAR_REGIONS if far else ()))
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "examples.csv"
                rerecord(log_path(workdir / "examples.csv"), sources, out, features, rover, workers)
                data = read_examples(out)
            model = SklearnTreeLearner(min_samples_leaf=5).fit(data.X, data.y, data.feature_names).model_
            s = evaluate(tests, [TreeController(model, features)], rover=rover, workers=workers).summary()["tree"]
            rows.append(f"| {tilt:.0f}° up | {'+ 7 far regions' if far else 'default 10'} | {len(data)} | "
                        f"{model.n_leaves} | {s.successes}/{n_tests} = {s.success_rate:.0%} |")  # fmt: skip
    return (
        f"## Terrain diagnostics: seeing farther\n\nCommand: `{PY}imager`\n\nThe logged training paths "
        "re-recorded (no search: the physics are unchanged) with the imager tilted up and regions reaching "
        f"farther, cloned (min samples per leaf 5) and driven on {n_tests} held-out fields:\n\n"
        "| imager | regions | examples | leaves | tree crosses |\n|---|---|---|---|---|\n" + "\n".join(rows) + "\n"
    )


# ---- a receding-horizon instructor -------------------------------------------------------------------------------
@dataclass(frozen=True)
class _RecedingJob:
    source: FieldSource
    lookahead_m: float
    budget: int
    record: bool = False


def drive_receding(rover: Rover, lookahead_m: float, budget: int) -> tuple[Outcome, list[str]]:
    """Search to ``lookahead_m`` ahead, take the first action, repeat (forward when no path is found)."""
    instructor = Instructor(InstructorConfig(budget=budget))
    outcome, actions = rover.reset(), []
    while not outcome.done:
        snap = rover.snapshot()
        found = instructor.search(rover, start=snap, goal_x_m=outcome.pose.x_m + lookahead_m)
        rover.restore(snap)
        actions.append(found.actions[0] if found.found and found.actions else "forward")
        outcome = rover.apply(actions[-1])
    return outcome, actions


def _run_receding(job: _RecedingJob) -> tuple[str, np.ndarray | None, tuple[str, ...]]:
    rover = Rover(job.source.load())
    outcome, actions = drive_receding(rover, job.lookahead_m, job.budget)
    if not (job.record and outcome.success):
        return outcome.status.value, None, tuple(actions)
    return outcome.status.value, record(rover, actions, FeatureExtractor()).features, tuple(actions)


def section_receding(lookahead_m: float = 0.7, budget: int = 60, n_train: int = 150, n_tests: int = 50,
                     workers: int = 2) -> str:  # fmt: skip
    recipe, pool, t0 = RUBBLE, make_executor(workers), time.perf_counter()
    tests = sources_from_seeds(n_tests, recipe.test_seed, recipe.pattern)
    own = Counter(r[0] for _, r in pool.map_unordered(_run_receding, [_RecedingJob(s, lookahead_m, budget)
                                                                        for s in tests]))  # fmt: skip
    train = sources_from_seeds(n_train, recipe.train_seed, recipe.pattern)
    runs = [r for _, r in pool.map_unordered(_run_receding, [_RecedingJob(s, lookahead_m, budget, True)
                                                               for s in train])]  # fmt: skip
    kept = [(X, a) for _, X, a in runs if X is not None]
    if not kept:
        return f"## Terrain diagnostics: a receding-horizon instructor\n\nIt crossed none of {n_train} fields.\n"
    X, y = np.vstack([x for x, _ in kept]), np.array([a for _, acts in kept for a in acts])
    model = SklearnTreeLearner(min_samples_leaf=5).fit(X, y, feature_names()).model_
    tree = evaluate(tests, [TreeController(model)], workers=workers).summary()["tree"]
    return (
        f"## Terrain diagnostics: a receding-horizon instructor\n\nCommand: `{PY}receding`\n\n"
        f"A* (weight 2, budget {budget}) to a goal {lookahead_m} m ahead of the rover, first action taken, "
        f"repeated: it knows the terrain about as far as the imager sees. On {n_tests} held-out fields it crosses "
        f"{_rate(own)}. Its runs on {n_train} training fields ({len(kept)} crossed, {len(y)} examples, the "
        f"default sensed features) cloned into a tree of {model.n_leaves} leaves: the tree crosses "
        f"{tree.successes}/{n_tests} = {tree.success_rate:.0%} ({time.perf_counter() - t0:.0f} s).\n"
    )


SECTIONS: dict[str, Callable[..., str]] = {  # the ones that read logged paths take the work directory first
    "privileged": section_privileged,
    "curve": section_curve,
    "fragility": section_fragility,
    "receding": section_receding,
    "imager": section_imager,
}
NEEDS_WORKDIR = frozenset({"privileged", "curve", "fragility", "imager"})
