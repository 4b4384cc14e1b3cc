"""``gait compare``: every learner on every search space, the same trials, the same seeds.

A cell is (optimiser, space); its attempt i runs on seed ``S + i``, the seed ``gait experiment`` gives its attempt i,
so every cell meets the same robots (the same perturbations) and the hill climber's constrained cell is the
experiment itself. An attempt is :func:`run_cell_attempt`: the plan controller on the simulated robot, one trial per
parameter vector, success = walking the target distance, at most ``max_trials`` trials. The configuration's problem
is solved once and sent to every attempt.

The result and its resumable file are :class:`~planlearn.gait.learning.comparison.Comparison`'s.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planlearn.gait.learning.attempt import Attempt, attempt_perturbation, build_runner
from planlearn.gait.learning.comparison import (
    CellAttempt,
    CompareConfig,
    Comparison,
    cell_name,
    finished_cells,
    library_versions,
)
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.learning.optimizers import SearchSettings, run_optimizer
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.learning.results import domain_sha256
from planlearn.gait.planning.parameter_space import ParameterSpace
from planlearn.gait.planning.search_spaces import search_space
from planlearn.locks import exclusive
from planlearn.parallel import make_executor


# ---- one attempt --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TrialSetup:
    """What an attempt's learner is given: its space and the trial (one run of the plan controller)."""

    space: ParameterSpace
    evaluate: Callable[[np.ndarray], TrialOutcome]
    scales: tuple[float, float]  # the robot's (mass, friction) scales on this seed


def trial_setup(space_name: str, seed: int, gait: GaitConfig, gait_problem: GaitProblem) -> TrialSetup:
    """What a cell's attempt is given: the same plan controller and robot as ``gait experiment``'s attempt.

    Args:
        space_name: the cell's search space.
        seed: the attempt's seed.
        gait: the gait configuration.
        gait_problem: its solved problem.

    Returns:
        The space, the trial and the robot's scales.
    """
    _, runner = build_runner(gait, seed, gait_problem)
    space = search_space(space_name, gait_problem.constraints)

    def evaluate(x: np.ndarray) -> TrialOutcome:
        return runner.run(space.to_assignment(x))

    return TrialSetup(space, evaluate, attempt_perturbation(seed, gait))


def run_cell_attempt(
    optimizer: str, space_name: str, seed: int, config: CompareConfig, gait_problem: GaitProblem
) -> CellAttempt:
    """One attempt of one cell: the experiment's attempt of ``seed`` with this learner on this space.

    Args:
        optimizer: the cell's learner.
        space_name: the cell's space (:data:`~planlearn.gait.planning.search_spaces.SPACES`).
        seed: the attempt's seed.
        config: the comparison.
        gait_problem: the configuration's solved problem.

    Returns:
        The attempt, its space, the parameters searched and the proposals re-drawn.
    """
    t0 = time.perf_counter()
    setup = trial_setup(space_name, seed, config.gait, gait_problem)
    result = run_optimizer(
        optimizer, setup.space, setup.evaluate, seed, SearchSettings(config.max_trials, config.gait.hill)
    )
    best = setup.space.to_assignment(np.asarray(result.best_params)) if result.best_params else {}
    attempt = Attempt(
        seed=seed, success=result.success, trials=result.trials, best_distance_m=result.best_distance_m,
        best_params=best, distances_m=tuple(t.outcome.distance_m for t in result.history),
        mass_scale=setup.scales[0], friction_scale=setup.scales[1], wall_time_s=time.perf_counter() - t0,
        restarts=result.restarts, learner=optimizer,
    )  # fmt: skip
    return CellAttempt(attempt, space_name, len(setup.space.lower), sum(t.redraws for t in result.history))


def _attempt_job(job: tuple[str, str, int, CompareConfig, GaitProblem]) -> CellAttempt:
    return run_cell_attempt(*job)


# ---- the comparison -----------------------------------------------------------------------------------------
def run_comparison(
    attempts: int,
    seed: int,
    config: CompareConfig,
    workers: int = 2,
    json_path: str | Path | None = None,
    progress: bool = True,
    *,
    gait_problem: GaitProblem | None = None,
) -> Comparison:
    """Every cell's attempts (seed ``seed + i``) on one executor, kept in ``json_path`` and resumed from it.

    The unfinished attempts run in seed order, so that an interruption leaves every cell with the same seeds done.

    Args:
        attempts: attempts per cell.
        seed: the first attempt's seed in every cell.
        config: the comparison.
        workers: parallel processes (or Ray CPUs, under ``use_executor``).
        json_path: the comparison file; an existing one with the same settings is resumed.
        progress: show a progress bar.
        gait_problem: the gait configuration's solved problem; None: solved here.

    Returns:
        The cells and attempts asked for, this run's wall time and how many attempts it ran.

    Raises:
        InputError: the file is not a comparison file, or holds attempts of other settings.
    """
    from tqdm import tqdm

    path = Path(json_path) if json_path else None
    with exclusive(path) if path else contextlib.nullcontext():  # one writer per file
        done = finished_cells(path, config) if path else {}
        seeds = [seed + i for i in range(attempts)]
        todo = [(o, s, k) for k in seeds for o in config.optimizers for s in config.spaces
                if k not in done.get(cell_name(o, s), {})]  # fmt: skip
        total = attempts * len(config.cells)
        t0 = time.perf_counter()
        sha, libraries, gait = domain_sha256(config.gait.domain_path), library_versions(), config.shared()
        solved = (gait_problem or problem(config.gait)) if todo else None
        jobs = [(o, s, k, config, solved) for o, s, k in todo if solved is not None]
        with tqdm(
            total=total, initial=total - len(todo), desc="attempts", disable=None if progress else True, unit="att"
        ) as bar:
            for (o, s, k, _, _), record in make_executor(workers).map_unordered(_attempt_job, jobs):
                done.setdefault(cell_name(o, s), {})[k] = record
                if path:  # after each attempt: an interruption keeps it
                    kept = {cell: tuple(rs[k] for k in sorted(rs)) for cell, rs in sorted(done.items())}
                    Comparison(gait, config.max_trials, kept, libraries, sha).save(path)
                bar.update(1)
    cells = {cell: tuple(done[cell][k] for k in seeds) for cell in config.cells}
    return Comparison(gait, config.max_trials, cells, libraries, sha, seed, attempts, time.perf_counter() - t0,
                      len(todo))  # fmt: skip
