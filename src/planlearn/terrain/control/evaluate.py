"""Closed-loop evaluation: the tree drives from its own simulated sensors on unseen fields, beside the instructor,
always-forward and a seeded random controller (the controllers of :mod:`planlearn.terrain.control.policies`).

``evaluate(sources, model, ...)`` runs every controller on every field (fields in parallel processes) and returns
the JSON-able record ``planlearn terrain evaluate --json`` writes: per field its ``source`` (enough to rebuild it)
and per controller the outcome, the reason (the final status, or ``no-path`` when the instructor's search found
none), the detail, the actions, the distance driven (x gained from the start), the ``action_sequence`` and the
``path`` (tracked [x, y, yaw] at the start and after each action, so figures need not re-run anything); and per
controller a summary with success rate, failures by reason and mean actions. ``format_table`` prints the summary.

``world`` (a ``WorldPhysics``) puts a reality gap between the world the rover drives in and the nominal model the
planners search; the record keeps it as ``"world"`` (a file without it was nominal). A planned path used up in such
a world before the run ended is a failure with reason ``path-ended``.

Format ``/2`` added ``source``, ``path`` and ``action_sequence``; readers accept ``/1`` too (``FORMATS``).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planlearn.parallel import make_executor
from planlearn.terrain.control.envisage import EnvisageConfig, envisage_json
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.control.policies import (
    CONTROLLERS,
    DEFAULT_CONTROLLERS,
    DrivenRun,
    NoPathError,
    PolicyOptions,
    drive_run,
    make_controller,
)
from planlearn.terrain.learning.features import FeatureConfig
from planlearn.terrain.learning.sensing import FieldSetup
from planlearn.terrain.learning.trees import TreeModel, model_from_json, model_to_json
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics
from planlearn.terrain.world.rover import Outcome, Rover, RoverConfig
from planlearn.terrain.world.sources import FieldSource, source_json

FORMAT = "planlearn.terrain.evaluation/2"
FORMATS = ("planlearn.terrain.evaluation/1", FORMAT)  # what readers accept: /1 lacks source, path, action_sequence
POSE_DECIMALS = 4  # 0.1 mm and 0.1 mrad: far below what a figure shows, and the JSON stays small


def path_json(start: Outcome, outcomes: Sequence[Outcome]) -> list[list[float]]:
    """The tracked poses, [x_m, y_m, yaw_rad] at the start and after each action, rounded for the JSON."""
    return [
        [round(o.pose.x_m, POSE_DECIMALS), round(o.pose.y_m, POSE_DECIMALS), round(o.pose.yaw_rad, POSE_DECIMALS)]
        for o in (start, *outcomes)
    ]


@dataclass(frozen=True)
class EvalJob:
    setup: FieldSetup
    controllers: tuple[str, ...]
    model: dict[str, Any] | None = None  # the model as JSON (plain data to the worker, never a pickle of it)
    instructor: InstructorConfig = field(default_factory=InstructorConfig)
    seed: int = 0  # the random controller's, combined with the field id
    world: WorldPhysics = NOMINAL_WORLD  # the world's physics (each field draws its own noise from its seed)
    envisage: EnvisageConfig = field(default_factory=EnvisageConfig)  # the envisaging rover's settings


def _result(run: DrivenRun, wall_s: float, figures: dict[str, Any]) -> dict[str, Any]:
    outcome = run.final
    ended = not outcome.done  # a planned path used up in a world that did not follow the plan
    return {
        "outcome": "success" if outcome.success else "failure",
        "reason": "path-ended" if ended else outcome.status.value,
        "detail": f"{outcome.actions} planned actions driven, the run not over" if ended else outcome.detail,
        "actions": outcome.actions,
        "distance_m": round(outcome.progress_m, 4),
        "wall_s": round(wall_s, 3),
        **figures,
        "action_sequence": list(run.actions),
        "path": path_json(run.start, run.outcomes),
    }


def run_controller(name: str, rover: Rover, options: PolicyOptions) -> dict[str, Any]:
    """One controller's run on the rover's field, as evaluate's JSON records it (the instructor's search
    included in its wall time)."""
    t0 = time.perf_counter()
    try:
        controller = make_controller(name, rover, options)
    except NoPathError as exc:  # nothing driven: the path is the start pose alone
        found = exc.found
        figures = {"expanded": found.expanded, "simulated_steps": found.simulated_steps}
        # the start in the world (the search may have run in the nominal model, ``planning_rover``)
        out = _result(DrivenRun(rover.reset(), (), ()), time.perf_counter() - t0, figures)
        return out | {"reason": "no-path", "detail": f"search {found.status} after {found.expanded} expansions"}
    run = drive_run(rover, controller)
    return _result(run, time.perf_counter() - t0, controller.figures())


def run_eval_job(job: EvalJob) -> dict[str, Any]:
    rover = Rover(job.setup.source.load(), job.setup.rover, job.world.for_field(job.setup.field_id))
    model = model_from_json(job.model) if job.model is not None else None
    options = PolicyOptions(model, job.instructor, job.setup.features, job.seed, job.setup.field_id, job.envisage)
    return {
        "field": job.setup.field_id,
        # the fingerprint lets a later plot tell if the terrain behind this source has changed since
        "source": source_json(job.setup.source) | {"field_sha256": rover.field.fingerprint()},
        "controllers": {name: run_controller(name, rover, options) for name in job.controllers},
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
    controllers: Sequence[str] = DEFAULT_CONTROLLERS,
    instructor: InstructorConfig | None = None,
    rover: RoverConfig | None = None,
    features: FeatureConfig | None = None,
    workers: int = 2,
    seed: int = 0,
    progress: bool = False,
    world: WorldPhysics = NOMINAL_WORLD,
    envisage: EnvisageConfig | None = None,
) -> dict[str, Any]:
    """Every controller on every field, driving in ``world`` (the planners keep the nominal physics); the JSON-able
    record (fields in the order given). ``envisage``: the envisaging rover's settings (recorded when it drove)."""
    from tqdm import tqdm

    for name in controllers:
        if name not in CONTROLLERS:
            raise ValueError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
    model_json = model_to_json(model) if model is not None else None
    rover, features = rover or RoverConfig(), features or FeatureConfig()
    search, envisage = instructor or InstructorConfig(), envisage or EnvisageConfig()
    jobs = [
        EvalJob(FieldSetup(s, rover, features), tuple(controllers), model_json, search, seed, world, envisage)
        for s in sources
    ]
    t0 = time.perf_counter()
    by_id: dict[str, dict[str, Any]] = {}
    with tqdm(total=len(jobs), desc="evaluate", unit="field", disable=not progress, dynamic_ncols=True) as bar:
        for job, result in make_executor(workers).map_unordered(run_eval_job, jobs):
            by_id[job.setup.field_id] = result
            bar.update(1)
    fields = [by_id[s.field_id] for s in sources]
    return {
        "format": FORMAT,
        "controllers": list(controllers),
        "fields": fields,
        "summary": summarize(fields, controllers),
        "world": world.to_json(),
        **({"envisage": envisage_json(envisage)} if "envisage" in controllers else {}),
        "wall_time_s": round(time.perf_counter() - t0, 1),
    }


def world_of(result: dict[str, Any]) -> WorldPhysics:
    """The world an evaluation record was driven in (nominal for records from before the reality gap)."""
    return WorldPhysics(**result.get("world", {}))


def format_table(summary: dict[str, dict[str, Any]], world: WorldPhysics = NOMINAL_WORLD) -> str:
    """Success rate, failure reasons and mean actions per controller, as a Markdown table; below it, a line naming
    the reality gap when the world was not nominal."""
    lines = ["| controller | success | failures | mean actions (successes) |", "|---|---|---|---|"]
    for name, s in summary.items():
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "—"
        ok = "—" if s["mean_actions_success"] is None else f"{s['mean_actions_success']:.1f}"
        lines.append(
            f"| {name} | {s['successes']}/{s['fields']} = {s['success_rate']:.0%} | {fails} | "
            f"{s['mean_actions']:.1f} ({ok}) |"
        )
    if not world.nominal:
        lines += ["", f"Reality gap: {world.describe()}; the planners' model is nominal."]
    return "\n".join(lines)
