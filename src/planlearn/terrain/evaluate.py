"""Closed-loop evaluation: the tree drives from its own simulated sensors on unseen fields, beside the instructor,
always-forward and a seeded random controller.

``evaluate(sources, model, ...)`` runs every controller on every field (fields in parallel processes) and returns
the JSON-able record ``planlearn terrain evaluate --json`` writes: per field its ``source`` (enough to rebuild it)
and per controller the outcome, the reason (the final status, or ``no-path`` when the instructor's search found
none), the detail, the actions, the distance driven (x gained from the start), the ``action_sequence`` and the
``path`` (tracked [x, y, yaw] at the start and after each action, so figures need not re-run anything); and per
controller a summary with success rate, failures by reason and mean actions. ``format_table`` prints the summary.

Format ``/2`` added ``source``, ``path`` and ``action_sequence``; readers accept ``/1`` too (``FORMATS``).
"""

from __future__ import annotations

import dataclasses
import time
import zlib
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planlearn.errors import InputError
from planlearn.parallel import make_executor
from planlearn.terrain.dataset import FieldSource, sense
from planlearn.terrain.features import FeatureConfig, FeatureExtractor
from planlearn.terrain.instructor import Instructor, InstructorConfig
from planlearn.terrain.rover import ACTION_NAMES, Outcome, Pose, Rover, RoverConfig
from planlearn.terrain.stepfield import FieldConfig
from planlearn.terrain.tree import TreeModel, model_from_json, model_to_json

FORMAT = "planlearn.terrain.evaluation/2"
FORMATS = ("planlearn.terrain.evaluation/1", FORMAT)  # what readers accept: /1 lacks source, path, action_sequence
POSE_DECIMALS = 4  # 0.1 mm and 0.1 mrad: far below what a figure shows, and the JSON stays small
Policy = Callable[[Rover], str]


@dataclass(frozen=True)
class DrivenRun:
    """A closed-loop run: the outcome at the start, each action taken and the outcome after it."""

    start: Outcome
    actions: tuple[str, ...]
    outcomes: tuple[Outcome, ...]

    @property
    def final(self) -> Outcome:
        return self.outcomes[-1] if self.outcomes else self.start


def drive_run(rover: Rover, policy: Policy, start: Outcome | None = None) -> DrivenRun:
    """Apply the policy's action until the run ends (success, failure or the time limit), recording each step."""
    first = outcome = start or rover.reset()
    actions: list[str] = []
    outcomes: list[Outcome] = []
    while not outcome.done:
        actions.append(policy(rover))
        outcome = rover.apply(actions[-1])
        outcomes.append(outcome)
    return DrivenRun(first, tuple(actions), tuple(outcomes))


def drive(rover: Rover, policy: Policy, start: Outcome | None = None) -> Outcome:
    """Apply the policy's action until the run ends; the final outcome."""
    return drive_run(rover, policy, start).final


def path_json(start: Outcome, outcomes: Sequence[Outcome]) -> list[list[float]]:
    """The tracked poses, [x_m, y_m, yaw_rad] at the start and after each action, rounded for the JSON."""
    return [
        [round(o.pose.x_m, POSE_DECIMALS), round(o.pose.y_m, POSE_DECIMALS), round(o.pose.yaw_rad, POSE_DECIMALS)]
        for o in (start, *outcomes)
    ]


def source_json(source: FieldSource) -> dict[str, Any]:
    """Where a field came from, enough to rebuild it: the CSV (path as given), or the pattern, seed and options."""
    if source.path is not None:
        return {"csv": source.path, "post_width_m": source.post_width_m}
    return {"pattern": source.pattern, "seed": source.seed, "config": dataclasses.asdict(source.config)}


def source_from_json(field_id: str, obj: Any, where: str = "evaluation JSON") -> FieldSource:
    """The inverse of :func:`source_json`; a malformed entry is an ``InputError`` naming ``where`` and the field."""
    what = f"field {field_id!r}: source"
    if not isinstance(obj, dict):
        raise InputError(where, f"{what} must be an object, got {type(obj).__name__}")
    try:
        if "csv" in obj:
            return FieldSource(field_id, path=str(obj["csv"]), post_width_m=float(obj["post_width_m"]))
        return FieldSource(field_id, pattern=str(obj["pattern"]), seed=int(obj["seed"]),
                           config=FieldConfig(**obj.get("config", {})))  # fmt: skip
    except KeyError as exc:
        expected = "csv + post_width_m, or pattern + seed"
        raise InputError(where, f"{what} has no {exc.args[0]!r} (expected {expected})") from exc
    except (TypeError, ValueError) as exc:
        raise InputError(where, f"{what}: {exc}") from exc


class TreePolicy:
    """The learned controller: range image + attitude → features → tree → action. Times every decision."""

    def __init__(self, model: TreeModel, features: FeatureConfig | None = None) -> None:
        self.model = model
        self.extractor = FeatureExtractor(features or FeatureConfig())
        if tuple(self.extractor.names) != model.feature_names:
            raise ValueError("the model was trained on other features than this feature configuration extracts")
        self.decision_s: list[float] = []
        self.previous: Pose | None = None  # the pose before the last action (the tracker's advance feature)

    def reset(self) -> None:
        self.previous = None

    def __call__(self, rover: Rover) -> str:
        t0 = time.perf_counter()
        action = self.model.predict_one(sense(rover, self.extractor, self.previous))
        self.decision_s.append(time.perf_counter() - t0)
        self.previous = rover.pose()
        return action


@dataclass(frozen=True)
class EvalJob:
    source: FieldSource
    controllers: tuple[str, ...]
    model: dict[str, Any] | None = None  # the model as JSON (plain data to the worker, never a pickle of it)
    instructor: InstructorConfig = field(default_factory=InstructorConfig)
    rover: RoverConfig = field(default_factory=RoverConfig)
    features: FeatureConfig = field(default_factory=FeatureConfig)
    seed: int = 0  # the random controller's, combined with the field id


def _result(run: DrivenRun, wall_s: float, **extra: Any) -> dict[str, Any]:
    outcome = run.final
    return {
        "outcome": "success" if outcome.success else "failure",
        "reason": outcome.status.value,
        "detail": outcome.detail,
        "actions": outcome.actions,
        "distance_m": round(outcome.progress_m, 4),
        "wall_s": round(wall_s, 3),
        **extra,
        "action_sequence": list(run.actions),
        "path": path_json(run.start, run.outcomes),
    }


def _timed(rover: Rover, policy: Policy) -> tuple[DrivenRun, float]:
    t0 = time.perf_counter()
    run = drive_run(rover, policy)
    return run, time.perf_counter() - t0


def _run_tree(job: EvalJob, rover: Rover) -> dict[str, Any]:
    if job.model is None:
        raise ValueError("the tree controller needs a model")
    policy = TreePolicy(model_from_json(job.model), job.features)
    run, wall_s = _timed(rover, policy)
    return _result(run, wall_s, decision_ms=round(1e3 * float(np.mean(policy.decision_s)), 4))


def _run_instructor(job: EvalJob, rover: Rover) -> dict[str, Any]:
    found = Instructor(job.instructor).search(rover)
    extra = {"expanded": found.expanded, "simulated_steps": found.simulated_steps}
    # the search's own outcomes along its path: a replay of the actions gives the same, bit for bit
    run = DrivenRun(found.start, found.actions, found.outcomes)
    out = _result(run, found.wall_s, **extra)
    if not found.found:  # nothing driven: the path is the start pose alone
        return out | {"reason": "no-path", "detail": f"search {found.status} after {found.expanded} expansions"}
    return out


def _run_forward(job: EvalJob, rover: Rover) -> dict[str, Any]:
    return _result(*_timed(rover, lambda _: "forward"))


def _run_random(job: EvalJob, rover: Rover) -> dict[str, Any]:
    rng = np.random.default_rng([job.seed, zlib.crc32(job.source.field_id.encode())])
    return _result(*_timed(rover, lambda _: ACTION_NAMES[int(rng.integers(len(ACTION_NAMES)))]))


CONTROLLERS: dict[str, Callable[[EvalJob, Rover], dict[str, Any]]] = {
    "tree": _run_tree,
    "instructor": _run_instructor,
    "always-forward": _run_forward,
    "random": _run_random,
}


def run_eval_job(job: EvalJob) -> dict[str, Any]:
    rover = Rover(job.source.load(), job.rover)
    return {
        "field": job.source.field_id,
        # the fingerprint lets a later plot tell if the terrain behind this source has changed since
        "source": source_json(job.source) | {"field_sha256": rover.field.fingerprint()},
        "controllers": {name: CONTROLLERS[name](job, rover) for name in job.controllers},
    }


def summarize(fields: Sequence[dict[str, Any]], controllers: Sequence[str]) -> dict[str, dict[str, Any]]:
    summary = {}
    for name in controllers:
        runs = [f["controllers"][name] for f in fields]
        wins = [r for r in runs if r["outcome"] == "success"]
        summary[name] = {
            "fields": len(runs),
            "successes": len(wins),
            "success_rate": round(len(wins) / len(runs), 4) if runs else 0.0,
            "failures": dict(Counter(r["reason"] for r in runs if r["outcome"] != "success").most_common()),
            "mean_actions": round(float(np.mean([r["actions"] for r in runs])), 2) if runs else 0.0,
            "mean_actions_success": round(float(np.mean([r["actions"] for r in wins])), 2) if wins else None,
            "mean_distance_m": round(float(np.mean([r["distance_m"] for r in runs])), 3) if runs else 0.0,
        }
    return summary


def evaluate(
    sources: Sequence[FieldSource],
    model: TreeModel | None,
    controllers: Sequence[str] = tuple(CONTROLLERS),
    instructor: InstructorConfig | None = None,
    rover: RoverConfig | None = None,
    features: FeatureConfig | None = None,
    workers: int = 2,
    seed: int = 0,
    progress: bool = False,
) -> dict[str, Any]:
    """Every controller on every field; the JSON-able record (fields in the order given)."""
    from tqdm import tqdm

    for name in controllers:
        if name not in CONTROLLERS:
            raise ValueError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
    model_json = model_to_json(model) if model is not None else None
    configs = (instructor or InstructorConfig(), rover or RoverConfig(), features or FeatureConfig())
    jobs = [EvalJob(s, tuple(controllers), model_json, *configs, seed=seed) for s in sources]
    t0 = time.perf_counter()
    by_id: dict[str, dict[str, Any]] = {}
    with tqdm(total=len(jobs), desc="evaluate", unit="field", disable=not progress, dynamic_ncols=True) as bar:
        for job, result in make_executor(workers).map_unordered(run_eval_job, jobs):
            by_id[job.source.field_id] = result
            bar.update(1)
    fields = [by_id[s.field_id] for s in sources]
    return {
        "format": FORMAT,
        "controllers": list(controllers),
        "fields": fields,
        "summary": summarize(fields, controllers),
        "wall_time_s": round(time.perf_counter() - t0, 1),
    }


def format_table(summary: dict[str, dict[str, Any]]) -> str:
    """Success rate, failure reasons and mean actions per controller, as a Markdown table."""
    lines = ["| controller | success | failures | mean actions (successes) |", "|---|---|---|---|"]
    for name, s in summary.items():
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "—"
        ok = "—" if s["mean_actions_success"] is None else f"{s['mean_actions_success']:.1f}"
        lines.append(
            f"| {name} | {s['successes']}/{s['fields']} = {s['success_rate']:.0%} | {fails} | "
            f"{s['mean_actions']:.1f} ({ok}) |"
        )
    return "\n".join(lines)
