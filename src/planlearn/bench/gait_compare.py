"""``--only gait-compare``: what the plan's constraints are worth against real optimisers (issue 11 §1).

Every optimiser (the paper's hill climber, uniform random search, CMA-ES, TPE, and optuna's GP sampler when torch is
installed) on every search space (the plan-constrained one, the tie-only ablation, the full joint box), 15 attempts
each on the same seeds, the budget of the paper's experiment. Resumable: the attempts are kept in
``runs/gait-compare/compare.json``, so an interrupted ``make bench`` goes on where it stopped.

The GP sampler runs its 15 attempts on the constrained space only: on the 13- and 43-parameter boxes one attempt of
150 failing trials costs it 2.5–6 minutes of fitting (30× the other learners'), and its first seven attempts there
(0 successes, as every learner's) are reported as far as they went, from the same file.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

from planlearn.gait.compare import CompareConfig, format_markdown, run_comparison
from planlearn.gait.experiment import GaitConfig
from planlearn.gait.search_spaces import SPACES
from planlearn.io import read_json
from planlearn.viz.gait_compare_plots import write_comparison_plot

OPTIMIZERS = ("hill-climb", "random", "cma-es", "tpe")
GP_SPACES = ("constrained",)  # the spaces where the GP sampler runs every attempt (see the module's docstring)


def compared_optimizers() -> tuple[str, ...]:
    """The four, and gp where its torch is installed (its absence is said in the section)."""
    return (*OPTIMIZERS, "gp") if importlib.util.find_spec("torch") is not None else OPTIMIZERS


def _gp_partial_cells(json_path: Path, max_trials: int) -> dict[str, Any]:
    """The GP sampler's cells off ``GP_SPACES`` as far as the file has them (the summaries it records)."""
    if not json_path.exists():
        return {}
    summary = read_json(json_path, allow_nan=True).get("summary", {})
    return {c: s for c, s in summary.items() if c.startswith("gp/") and c.split("/", 1)[1] not in GP_SPACES}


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
    plotted = dict(out)
    if "gp" in optimizers:
        gp = CompareConfig(optimizers=("gp",), spaces=GP_SPACES, max_trials=max_trials, gait=GaitConfig())
        gp_out = run_comparison(attempts, seed, gp, workers=workers, json_path=json_path, progress=False)
        summary |= gp_out["summary"] | _gp_partial_cells(json_path, max_trials)
        wall += gp_out["wall_time_s"]
        plotted["cells"] = out["cells"] | gp_out["cells"]
        commands.append(_command(("gp",), GP_SPACES, attempts, seed, max_trials, json_path, workers))
    figure = write_comparison_plot(json_path, plotted)
    gp_note = (
        " optuna's GP sampler (`gp`) is left out: it needs torch (`pip install torch`)."
        if "gp" not in optimizers
        else f" `gp` ran its {attempts} attempts on the constrained space only; its box rows are the attempts it"
        " finished there before that was stopped (2.5–6 minutes of GP fitting per failing attempt)."
    )
    return (
        f"## Gait: the learners compared on the plan-constrained space and its ablations ({attempts} attempts)\n\n"
        f"Commands: {'; '.join(commands)} (or `.venv/bin/python -m planlearn.bench --only gait-compare`;"
        " resumable).\n\n"
        f"{format_markdown(summary, max_trials)}\n\n"
        f"Attempt i of every cell runs on seed {seed}+i, so `hill-climb/constrained` is `gait experiment"
        " --optimizer hill-climb`'s own attempts. Trials statistics are over the successes; failures are counted at"
        f" the budget of {max_trials} in the column that says so; wall time is the attempts' own, summed (they run"
        f" in parallel).{gp_note} Figure: `{figure}`. This run: {wall:.0f} s on {workers} processes.\n"
    )


def _command(optimizers: tuple[str, ...], spaces: tuple[str, ...], attempts: int, seed: int, max_trials: int,
             json_path: Path, workers: int) -> str:  # fmt: skip
    return (
        f"`.venv/bin/planlearn gait compare --optimizers {' '.join(optimizers)} --spaces {' '.join(spaces)}"
        f" --attempts {attempts} --seed {seed} --max-trials {max_trials} --json {json_path} --workers {workers}`"
    )
