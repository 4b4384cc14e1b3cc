"""``--only gait-compare``: what the plan's constraints are worth against real optimisers (issue 11 §1).

Every optimiser (the paper's hill climber, uniform random search, CMA-ES, TPE, and optuna's GP sampler when torch is
installed) on every search space (the plan-constrained one, the tie-only ablation, the full joint box), 15 attempts
each on the same seeds, the budget of the paper's experiment. Resumable: the attempts are kept in
``runs/gait-compare/compare.json``, so an interrupted ``make bench`` goes on where it stopped.

The GP sampler searches the constrained space in its unit cube (``gait.cube_map``: every proposal feasible), so its
constrained row is a full run like the others'. On the boxes its rows are the attempts it finished in this file, not
a full run: each proposal refits the GP in 13 or 43 dimensions, so an attempt that has not succeeded early slows down
trial after trial (a failing attempt of 150 trials cost it 2.5–6 minutes, 30× the other learners'). The command to
run them is in the section.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from pathlib import Path
from typing import Any

from planlearn.gait.compare import CompareConfig, format_markdown, run_comparison
from planlearn.gait.experiment import GaitConfig
from planlearn.gait.search_spaces import SPACES
from planlearn.io import read_json
from planlearn.viz.gait_compare_plots import write_comparison_plot

OPTIMIZERS = ("hill-climb", "random", "cma-es", "tpe", "tpe-centred")


def compared_optimizers() -> tuple[str, ...]:
    """The four, and gp where its torch is installed (its absence is said in the section)."""
    return (*OPTIMIZERS, "gp") if importlib.util.find_spec("torch") is not None else OPTIMIZERS


def _gp_cells(json_path: Path) -> dict[str, Any]:
    """The GP sampler's cells as far as the file has them (the summaries it records)."""
    if not json_path.exists():
        return {}
    summary = read_json(json_path, allow_nan=True).get("summary", {})
    return {cell: s for cell, s in summary.items() if cell.startswith("gp/")}


def bench_gait_compare(
    work: Path, workers: int = 2, attempts: int = 15, seed: int = 0, max_trials: int = 150
) -> str:  # fmt: skip
    optimizers = compared_optimizers()
    plain = tuple(o for o in optimizers if o != "gp")
    spaces = tuple(SPACES)
    config = CompareConfig(optimizers=plain, spaces=spaces, max_trials=max_trials, gait=GaitConfig())
    work.mkdir(parents=True, exist_ok=True)
    json_path = work / "compare.json"
    out = run_comparison(attempts, seed, config, workers=workers, json_path=json_path, progress=False)
    summary, wall = dict(out["summary"]), out["wall_time_s"]
    commands = [_command(plain, spaces, attempts, seed, max_trials, json_path, workers)]
    if "gp" in optimizers:  # a full run on the constrained space; on the boxes as far as the file has them
        gp_config = dataclasses.replace(config, optimizers=("gp",), spaces=("constrained",))
        run_comparison(attempts, seed, gp_config, workers=workers, json_path=json_path, progress=False)
        summary |= _gp_cells(json_path)
        commands.append(_command(("gp",), ("constrained",), attempts, seed, max_trials, json_path, workers))
        boxes = tuple(s for s in spaces if s != "constrained")
        commands.append(_command(("gp",), boxes, attempts, seed, max_trials, json_path, workers))
    figure = write_comparison_plot(json_path, out)
    gp_note = (
        " optuna's GP sampler (`gp`) is left out: it needs torch (`pip install torch`)."
        if "gp" not in optimizers
        else " The `gp` rows of the two boxes are the attempts it finished, not a full run (the first seven seeds;"
        " 2.5–6 minutes of GP fitting per failing attempt); on the constrained space it searches the space's unit"
        " cube, every proposal feasible, and its row is a full run."
    )
    return (
        f"## Gait: the learners compared on the plan-constrained space and its ablations ({attempts} attempts)\n\n"
        f"Commands: {'; '.join(commands)} (or `.venv/bin/python -m planlearn.bench --only gait-compare`;"
        " resumable).\n\n"
        f"{format_markdown(summary, max_trials)}\n\n"
        f"Attempt i of every cell runs on seed {seed}+i, so `hill-climb/constrained` is `gait experiment"
        " --optimizer hill-climb`'s own attempts. Trials statistics are over the successes; failures are counted at"
        f" the budget of {max_trials} in the column that says so; wall time is the attempts' own, summed (they run"
        f" in parallel).{gp_note} Figure: `{figure}`. This run: {wall:.0f} s on {workers} processes for"
        f" {out['attempts_run']} attempts, the others resumed from the file.\n"
    )


def _command(optimizers: tuple[str, ...], spaces: tuple[str, ...], attempts: int, seed: int, max_trials: int,
             json_path: Path, workers: int) -> str:  # fmt: skip
    return (
        f"`.venv/bin/planlearn gait compare --optimizers {' '.join(optimizers)} --spaces {' '.join(spaces)}"
        f" --attempts {attempts} --seed {seed} --max-trials {max_trials} --json {json_path} --workers {workers}`"
    )
