"""``gait compare``: every learner on every search space, the same trials, the same seeds (issue 11 §1).

A cell is (optimiser, space); its attempt i runs on seed ``S + i``, the seed ``gait experiment`` gives its attempt i,
so every cell meets the same robots (the same perturbations) and the hill climber's constrained cell is the
experiment itself. An attempt is :func:`run_cell_attempt`: the plan controller on the simulated biped, one trial per
parameter vector, success = walking the target distance, at most ``max_trials`` trials.

The file (``--json``) keeps every finished attempt of every cell, rewritten atomically after each; a rerun resumes
them and may add cells or attempts. Its settings (the gait configuration with the budget, the domain's contents and
the versions of the optimisation libraries) are compared on resume and a mismatch is refused naming each setting.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib.metadata
import statistics
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planlearn.errors import InputError, SourceLocation
from planlearn.gait.learning.experiment import GaitConfig, attempt_perturbation, build_runner, problem
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.optimizers import SearchSettings, check_optimizers, run_optimizer
from planlearn.gait.learning.results import domain_sha256, setting_differences
from planlearn.gait.planning.parameter_space import ParameterSpace
from planlearn.gait.planning.search_spaces import check_space_names, search_space
from planlearn.io import atomic_write_json, read_json
from planlearn.locks import exclusive
from planlearn.parallel import make_executor
from planlearn.records import differences, listed

LIBRARIES = ("cma", "optuna")


@dataclass(frozen=True)
class CompareConfig:
    optimizers: tuple[str, ...] = ("hill-climb", "random", "cma-es", "tpe", "tpe-centred")
    spaces: tuple[str, ...] = ("constrained", "symmetric", "box")
    max_trials: int = 150
    gait: GaitConfig = field(default_factory=GaitConfig)  # the robot, the trial and the hill climber's settings

    def __post_init__(self) -> None:
        check_optimizers(self.optimizers)
        check_space_names(self.spaces)

    @property
    def cells(self) -> list[str]:
        return [cell_name(o, s) for o in self.optimizers for s in self.spaces]

    def settings(self) -> dict[str, Any]:
        """What every attempt depends on: the gait configuration, with the budget as the hill climber's."""
        hill = dataclasses.replace(self.gait.hill, max_trials=self.max_trials)
        out = dataclasses.replace(self.gait, hill=hill).to_json()
        out.pop("optimizer", None)  # each cell names its own learner; the configuration's is not used
        return out


def cell_name(optimizer: str, space: str) -> str:
    return f"{optimizer}/{space}"


def library_versions() -> dict[str, str]:
    out = {}
    for name in LIBRARIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


# ---- one attempt --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TrialSetup:
    """What an attempt's learner is given: its space and the trial (one run of the plan controller)."""

    space: ParameterSpace
    evaluate: Callable[[np.ndarray], TrialOutcome]
    scales: tuple[float, float]  # the robot's (mass, friction) scales on this seed


def trial_setup(space_name: str, seed: int, gait: GaitConfig) -> TrialSetup:
    """The attempt's space and trial: the same plan controller and robot as ``gait experiment``'s attempt."""
    _, runner = build_runner(gait, seed)
    space = search_space(space_name, problem(gait).constraints)

    def evaluate(x: np.ndarray) -> TrialOutcome:
        return runner.run(space.to_assignment(x))

    return TrialSetup(space, evaluate, attempt_perturbation(seed, gait))


def run_cell_attempt(optimizer: str, space_name: str, seed: int, config: CompareConfig) -> dict[str, Any]:
    """One attempt of one cell, as a JSON record (an experiment's attempt record, plus its cell and redraws)."""
    t0 = time.perf_counter()
    setup = trial_setup(space_name, seed, config.gait)
    result = run_optimizer(
        optimizer, setup.space, setup.evaluate, seed, SearchSettings(config.max_trials, config.gait.hill)
    )
    best = setup.space.to_assignment(np.asarray(result.best_params)) if result.best_params else {}
    return {
        "optimizer": optimizer,
        "space": space_name,
        "parameters": len(setup.space.lower),
        "seed": seed,
        "success": result.success,
        "trials": result.trials,
        "best_distance_m": result.best_distance_m,
        "best_params": best,
        "distances_m": [t.outcome.distance_m for t in result.history],
        "redraws": sum(t.redraws for t in result.history),
        "restarts": result.restarts,
        "mass_scale": setup.scales[0],
        "friction_scale": setup.scales[1],
        "wall_time_s": time.perf_counter() - t0,
    }


def _attempt_job(job: tuple[str, str, int, CompareConfig]) -> dict[str, Any]:
    return run_cell_attempt(*job)


# ---- the file -----------------------------------------------------------------------------------------------
def load_cells(path: Path, config: CompareConfig) -> dict[str, dict[int, dict[str, Any]]]:
    """The finished attempts of a comparison file, by cell and seed ({} if there is none); a file of other
    settings, or not a comparison file, is refused."""
    if not path.exists():
        return {}
    saved = read_json(path, allow_nan=True)  # best_distance_m is -Infinity when an attempt ran no trials
    where = SourceLocation(str(path))
    if not isinstance(saved, dict) or not isinstance(saved.get("cells"), dict):
        raise InputError(where, "is not a gait comparison file (expected an object with 'config' and 'cells')")
    diffs = setting_differences(saved, config.settings(), GaitConfig.defaults_json())
    diffs += differences({"libraries": saved.get("libraries", {})}, {"libraries": library_versions()})
    if diffs:
        raise InputError(where, f"holds attempts of other settings ({listed(diffs)}); use another --json or delete it")
    done: dict[str, dict[int, dict[str, Any]]] = {}
    for cell, records in saved["cells"].items():
        if not isinstance(records, list):
            raise InputError(where, f"cells[{cell!r}]: expected a list of attempt records")
        for i, rec in enumerate(records):
            if not isinstance(rec, dict) or not isinstance(rec.get("seed"), int) or isinstance(rec.get("seed"), bool):
                raise InputError(where, f"cells[{cell!r}][{i}]: expected an attempt record with an integer 'seed'")
            done.setdefault(cell, {})[rec["seed"]] = rec
    return done


def save_cells(path: Path, config: CompareConfig, done: Mapping[str, Mapping[int, dict[str, Any]]]) -> None:
    """Rewrite the file (atomically) with every finished attempt of every cell, in seed order, and the summaries."""
    cells = {cell: [recs[s] for s in sorted(recs)] for cell, recs in sorted(done.items())}
    settings = config.settings()
    atomic_write_json(
        path,
        {
            "config": settings,
            "domain_sha256": domain_sha256(str(settings["domain_path"])),
            "libraries": library_versions(),
            "max_trials": config.max_trials,
            "cells": cells,
            "summary": {cell: cell_summary(recs, config.max_trials) for cell, recs in cells.items()},
        },
    )


# ---- the comparison -----------------------------------------------------------------------------------------
def cell_summary(records: Iterable[Mapping[str, Any]], max_trials: int) -> dict[str, Any]:
    """Successes within the budget; mean, median, min and max trials of the successes; the mean with each failure
    counted at the budget (a lower bound of what the learner would need); the attempts' wall time (summed)."""
    records = list(records)
    trials = [int(r["trials"]) for r in records if r["success"]]
    charged = [int(r["trials"]) if r["success"] else max_trials for r in records]
    return {
        "attempts": len(records),
        "successes": len(trials),
        "mean": statistics.fmean(trials) if trials else None,
        "median": statistics.median(trials) if trials else None,
        "min": min(trials) if trials else None,
        "max": max(trials) if trials else None,
        "mean_at_budget": statistics.fmean(charged) if charged else None,
        "wall_time_s": sum(float(r["wall_time_s"]) for r in records),
        "parameters": records[0].get("parameters") if records else None,
    }


def run_comparison(
    attempts: int,
    seed: int,
    config: CompareConfig,
    workers: int = 2,
    json_path: str | Path | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Every cell's attempts (seed ``seed + i``) on one executor, the unfinished ones in seed order so that an
    interruption leaves every cell with the same seeds done. The result holds the cells and attempts asked for."""
    from tqdm import tqdm

    path = Path(json_path) if json_path else None
    with exclusive(path) if path else contextlib.nullcontext():  # one writer per file
        done = load_cells(path, config) if path else {}
        seeds = [seed + i for i in range(attempts)]
        todo = [
            (o, s, k, config)
            for k in seeds
            for o in config.optimizers
            for s in config.spaces
            if k not in done.get(cell_name(o, s), {})
        ]
        total = attempts * len(config.cells)
        t0 = time.perf_counter()
        with tqdm(total=total, initial=total - len(todo), desc="attempts", disable=not progress, unit="att") as bar:
            for (o, s, k, _), rec in make_executor(workers).map_unordered(_attempt_job, todo):
                done.setdefault(cell_name(o, s), {})[k] = rec
                if path:
                    save_cells(path, config, done)  # after each attempt: an interruption keeps it
                bar.update(1)
    cells = {cell: [done[cell][k] for k in seeds] for cell in config.cells}
    return {
        "config": config.settings(),
        "seed": seed,
        "attempts": attempts,
        "max_trials": config.max_trials,
        "cells": cells,
        "summary": {cell: cell_summary(recs, config.max_trials) for cell, recs in cells.items()},
        "wall_time_s": time.perf_counter() - t0,  # this invocation's: a resumed run's is the new attempts' only
        "attempts_run": len(todo),  # the rest came from the file
    }


def format_markdown(summary: Mapping[str, Mapping[str, Any]], max_trials: int) -> str:
    """One row per cell: successes within the budget, trials of the successes, the mean with failures at the
    budget, wall time (the attempts' own, summed)."""

    def num(v: Any) -> str:
        return "–" if v is None else f"{v:.1f}" if isinstance(v, float) else str(v)

    head = (
        "| optimiser | space | parameters | successes | mean trials | median trials"
        f" | mean, failures at {max_trials} | wall time (s) |"
    )
    lines = [head, "|---|---|---:|---:|---:|---:|---:|---:|"]
    for cell, r in summary.items():
        optimizer, space = cell.split("/", 1)
        lines.append(
            f"| {optimizer} | {space} | {num(r['parameters'])} | {r['successes']}/{r['attempts']} | {num(r['mean'])}"
            f" | {num(r['median'])} | {num(r['mean_at_budget'])} | {r['wall_time_s']:.0f} |"
        )
    return "\n".join(lines)
