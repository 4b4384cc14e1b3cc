"""``--only gait-compare``: what the plan's constraints are worth against real optimisers.

Every optimiser (the paper's hill climber, uniform random search, CMA-ES, TPE, and optuna's GP sampler when torch is
installed) on every search space (the plan-constrained one, the tie-only ablation, the full joint box), 15 attempts
each on the same seeds, the budget of the paper's experiment. Resumable: the attempts are kept in
``runs/gait-compare/compare.json``, so an interrupted ``make bench`` goes on where it stopped.

The GP sampler searches the constrained space in its unit cube (``gait.cube_map``: every proposal feasible). On the
boxes each proposal refits the GP in 13 or 43 dimensions, so an attempt that has not succeeded early slows down trial
after trial (a failing attempt of 150 trials costs it 2.5–6 minutes, 30× the other learners'): its two box cells are
most of this section's cost, about 1.6 hours of one core.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from planlearn.gait.learning.compare import run_comparison
from planlearn.gait.learning.comparison import CompareConfig
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.planning.search_spaces import SPACES
from planlearn.viz.gait_compare_plots import write_comparison_plot

OPTIMIZERS = ("hill-climb", "random", "cma-es", "tpe", "tpe-centred")


def compared_optimizers() -> tuple[str, ...]:
    """The five, and gp where its torch is installed (its absence is said in the section)."""
    return (*OPTIMIZERS, "gp") if importlib.util.find_spec("torch") is not None else OPTIMIZERS


def bench_gait_compare(
    work: Path, workers: int = 2, attempts: int = 15, seed: int = 0, max_trials: int = 150
) -> str:  # fmt: skip
    optimizers = compared_optimizers()
    spaces = tuple(SPACES)
    config = CompareConfig(optimizers=optimizers, spaces=spaces, max_trials=max_trials, gait=GaitConfig())
    work.mkdir(parents=True, exist_ok=True)
    json_path = work / "compare.json"
    out = run_comparison(attempts, seed, config, workers=workers, json_path=json_path, progress=False)
    command = _command(optimizers, spaces, attempts, seed, max_trials, json_path, workers)
    figure = write_comparison_plot(json_path, out)
    gp_note = (
        " optuna's GP sampler (`gp`) is left out: it needs torch (`pip install torch`)."
        if "gp" not in optimizers
        else " On the constrained space `gp` searches the space's unit cube, every proposal feasible; on the boxes"
        " its failing attempts cost 2.5–6 minutes of GP fitting each."
    )
    return (
        f"## Gait: the learners compared on the plan-constrained space and its ablations ({attempts} attempts)\n\n"
        f"Command: {command} (or `.venv/bin/python -m planlearn.bench --only gait-compare`;"
        " resumable).\n\n"
        f"{out.table()}\n\n"
        f"Attempt i of every cell runs on seed {seed}+i, so `hill-climb/constrained` is `gait experiment"
        " --optimizer hill-climb`'s own attempts. Trials statistics are over the successes; failures are counted at"
        f" the budget of {max_trials} in the column that says so; wall time is the attempts' own, summed (they run"
        f" in parallel).{gp_note} Figure: `{figure}`. This run: {out.wall_time_s or 0.0:.0f} s on {workers} processes"
        f" for {out.attempts_run} attempts, the others resumed from the file.\n"
    )


def _command(optimizers: tuple[str, ...], spaces: tuple[str, ...], attempts: int, seed: int, max_trials: int,
             json_path: Path, workers: int) -> str:  # fmt: skip
    return (
        f"`.venv/bin/planlearn gait compare --optimizers {' '.join(optimizers)} --spaces {' '.join(spaces)}"
        f" --attempts {attempts} --seed {seed} --max-trials {max_trials} --json {json_path} --workers {workers}`"
    )
