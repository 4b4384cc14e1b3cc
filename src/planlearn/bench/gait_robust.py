"""``--only gait-robust``: the learners on a robot nobody tuned on, on held-out seeds.

Four robots: the nominal one; every mass ×1.2 and friction ×0.7; the AX-12 servo and foot-sensor realism with a
push and a floor tilt per trial (``--robot-noise ax12``, magnitudes in docs/biped.md); and both. On each, every
learner of :func:`~planlearn.bench.gait_compare.compared_optimizers` on the plan-constrained space (one ``gait
compare`` file per robot, resumable). Then transfer, as a user going from simulator to robot: ``gait experiment``
on the nominal robot, and on the perturbed one starting from the nominal run's best (``--init-from``).

The learners are the four that need no torch and, where torch is installed, optuna's GP sampler (in the
constrained space's unit cube, so it rejects nothing; before, one of its attempts ran past 14 minutes re-proposing
rejected points).

The seeds (1000–1014) are held out: no learner was tuned on them; the paper's experiment and the comparison use
seeds 0–14. Every robot here has the default planning settings, so the problem is solved once for the section.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from planlearn.bench.gait_compare import compared_optimizers
from planlearn.gait.learning.attempt import best_attempt
from planlearn.gait.learning.compare import run_comparison
from planlearn.gait.learning.comparison import CellSummary, CompareConfig, Comparison
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Summary, run_experiment
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER
from planlearn.gait.learning.problem import GaitProblem, problem
from planlearn.gait.robots.realism import AX12_REALISM

HELD_OUT_SEED = 1000
MORE_SEED, MORE_ATTEMPTS = 5000, 30  # the default learner on seeds no learner was developed or chosen on
PERTURBED: dict[str, Any] = {"mass_scale": 1.2, "friction_scale": 0.7}
# name: (what the column says, the command line's options, the configuration's settings)
ROBOTS: dict[str, tuple[str, str, dict[str, Any]]] = {
    "nominal": ("nominal", "", {}),
    "perturbed": ("mass ×1.2, friction ×0.7", " --mass-scale 1.2 --friction-scale 0.7", PERTURBED),
    "noise": ("AX-12 noise, push, tilt", " --robot-noise ax12", {"realism": AX12_REALISM}),
    "both": ("perturbed and noise", " --mass-scale 1.2 --friction-scale 0.7 --robot-noise ax12",
             {**PERTURBED, "realism": AX12_REALISM}),
}  # fmt: skip


def learners() -> tuple[str, ...]:
    """The learners of both tables: the four without torch, and gp where torch is installed."""
    return compared_optimizers()


def _cell(summary: Summary | CellSummary) -> str:
    """ "15/15, 6.2 (4)": successes, then the mean (median) trials of the successes."""
    if not summary.successes:
        return f"0/{summary.attempts}"
    return f"{summary.successes}/{summary.attempts}, {summary.mean:.1f} ({summary.median:g})"


def robustness_table(
    work: Path, workers: int, attempts: int, max_trials: int, solved: GaitProblem
) -> tuple[str, list[str], dict[str, Comparison]]:
    """Every learner on every robot: the Markdown table, the commands that made it, and each robot's comparison."""
    optimizers = learners()
    runs: dict[str, Comparison] = {}
    commands = []
    for name, (_, flags, settings) in ROBOTS.items():
        config = CompareConfig(optimizers, ("constrained",), max_trials, GaitConfig(**settings))
        path = work / f"compare-{name}.json"
        runs[name] = run_comparison(attempts, HELD_OUT_SEED, config, workers, path, progress=False,
                                    gait_problem=solved)  # fmt: skip
        commands.append(
            f"`.venv/bin/planlearn gait compare --optimizers {' '.join(optimizers)} --spaces constrained"
            f" --attempts {attempts} --seed {HELD_OUT_SEED} --max-trials {max_trials}{flags} --json {path}`"
        )
    head = "| learner | " + " | ".join(label for label, _, _ in ROBOTS.values()) + " |"
    lines = [head, "|---|" + "---:|" * len(ROBOTS)]
    for o in optimizers:
        cells = [_cell(runs[name].summary()[f"{o}/constrained"]) for name in ROBOTS]
        lines.append(f"| {o} | " + " | ".join(cells) + " |")
    return "\n".join(lines), commands, runs


def transfer_table(
    work: Path, workers: int, attempts: int, max_trials: int, runs: Mapping[str, Comparison], solved: GaitProblem
) -> tuple[str, list[str]]:  # fmt: skip
    """Each learner on the perturbed robot from the nominal run's best, beside the same from scratch. The nominal
    run and the from-scratch one are the comparison's cells (the attempts ``gait experiment --optimizer o`` runs on
    these seeds); only the runs from the nominal best are new."""
    lines = ["| learner | nominal best (its trials) | perturbed, from scratch | perturbed, from the nominal best |",
             "|---|---:|---:|---:|"]  # fmt: skip
    commands = []
    hill = dataclasses.replace(GaitConfig().hill, max_trials=max_trials)
    for o in learners():
        best = best_attempt(r.attempt for r in runs["nominal"].cells[f"{o}/constrained"])
        start = tuple(best.best_params.items())
        transfer_path = work / f"transfer-{o}.json"
        config = GaitConfig(optimizer=o, hill=hill, start=start, **PERTURBED)
        moved = run_experiment(attempts, HELD_OUT_SEED, config, workers, transfer_path, progress=False,
                               gait_problem=solved).summary()  # fmt: skip
        scratch = runs["perturbed"].summary()[f"{o}/constrained"]
        lines.append(f"| {o} | seed {best.seed} ({best.trials}) | {_cell(scratch)} | {_cell(moved)} |")
        base = f".venv/bin/planlearn gait experiment --optimizer {o} --attempts {attempts} --seed {HELD_OUT_SEED}"
        base += f" --max-trials {max_trials}"
        commands.append(f"`{base} --json nominal-{o}.json`, then `{base} --mass-scale 1.2 --friction-scale 0.7"
                        f" --init-from nominal-{o}.json --json {transfer_path}`")  # fmt: skip
    return "\n".join(lines), commands


def default_table(
    work: Path, workers: int, solved: GaitProblem, attempts: int = MORE_ATTEMPTS
) -> tuple[str, list[str]]:  # fmt: skip
    """The default learner (``gait experiment`` without ``--optimizer``) on more seeds, nominal and perturbed."""
    lines = ["| robot | successes | mean trials | median | max |", "|---|---:|---:|---:|---:|"]
    commands = []
    for name in ("nominal", "perturbed"):
        label, flags, settings = ROBOTS[name]
        path = work / f"default-{name}.json"
        summary = run_experiment(attempts, MORE_SEED, GaitConfig(**settings), workers, path, progress=False,
                                 gait_problem=solved).summary()  # fmt: skip
        stats = f"{summary.mean:.1f} | {summary.median:g} | {summary.max}" if summary.successes else "– | – | –"
        lines.append(f"| {label} | {summary.successes}/{summary.attempts} | {stats} |")
        commands.append(f"`.venv/bin/planlearn gait experiment --attempts {attempts} --seed {MORE_SEED}{flags}"
                        f" --json {path}`")  # fmt: skip
    return "\n".join(lines), commands


def bench_gait_robust(work: Path, workers: int = 2, attempts: int = 15, max_trials: int = 150) -> str:
    work.mkdir(parents=True, exist_ok=True)
    solved = problem(GaitConfig())
    robust, robust_commands, runs = robustness_table(work, workers, attempts, max_trials, solved)
    transfer, transfer_commands = transfer_table(work, workers, attempts, max_trials, runs, solved)
    more, more_commands = default_table(work, workers, solved)
    last = HELD_OUT_SEED + attempts - 1
    return (
        f"## Gait: the learners on a robot nobody tuned on (held-out seeds {HELD_OUT_SEED}–{last})\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only gait-robust` (resumable), which runs\n"
        + "".join(f"- {c}\n" for c in robust_commands)
        + f"\nEach cell: attempts that walked 0.5 m within {max_trials} trials, then the mean (median) trials of"
        " those successes. The targets: 15/15 on the perturbed robot, ≥ 14/15 with the noise on;"
        " for the default learner 15/15 on every robot with a mean ≤ 10.\n\n"
        f"{robust}\n\n"
        "### Transfer: the perturbed robot from the nominal robot's best\n\n"
        + "".join(f"- {c}\n" for c in transfer_commands)
        + "\nThe nominal best is the nominal run's success in the fewest trials (what `--init-from` takes); the"
        " 'from scratch' column is the same perturbed experiment without it (its first trial is the learner's own"
        " point).\n\n"
        f"{transfer}\n\n"
        f"### The default learner ({DEFAULT_OPTIMIZER}) on {MORE_ATTEMPTS} more seeds"
        f" ({MORE_SEED}–{MORE_SEED + MORE_ATTEMPTS - 1})\n\n"
        + "".join(f"- {c}\n" for c in more_commands)
        + f"\n{more}\n"
    )
