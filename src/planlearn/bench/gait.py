"""The paper's gait experiment and its ablations (``--only gait``), and how much the planner does (``--only space``)."""

from __future__ import annotations

from planlearn.gait.learning.analysis import space_report
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import PAPER, PAPER_NAME, Summary, format_table, run_experiment
from planlearn.gait.learning.hillclimb import HillClimbConfig
from planlearn.gait.learning.optimizers import DEFAULT_OPTIMIZER
from planlearn.gait.learning.problem import problem


def _trials_ratio(constrained: Summary, unconstrained: Summary, budget: int) -> str:
    """How many times more trials the ablation needs; a lower bound when some ablation attempts failed."""
    c_mean = constrained.mean
    if c_mean is None:
        return "n/a (no constrained attempt succeeded)"
    total, ok = unconstrained.attempts, unconstrained.successes
    if ok == total:
        return f"{(unconstrained.mean or 0) / c_mean:.1f}×"
    # failed attempts count as the whole budget: the true mean is at least this
    lower = ((unconstrained.mean or 0) * ok + budget * (total - ok)) / total
    return f"> {lower / c_mean:.1f}× ({total - ok} of {total} ablation attempts used the whole budget of {budget})"


def bench_gait(attempts: int = 15, seed: int = 0, ablation_budget: int = 1500) -> str:
    paper = "hill-climb"  # the paper's learner throughout; the default learner is the last row
    runs = {
        "plan-constrained": GaitConfig(optimizer=paper),
        "plan-constrained, restart after 25": GaitConfig(optimizer=paper, hill=HillClimbConfig(restart_after=25)),
        "unconstrained, budget 150": GaitConfig(optimizer=paper, constrained=False),
        f"unconstrained, budget {ablation_budget}": GaitConfig(
            optimizer=paper, constrained=False, hill=HillClimbConfig(max_trials=ablation_budget)
        ),
        f"plan-constrained, {DEFAULT_OPTIMIZER}": GaitConfig(optimizer=DEFAULT_OPTIMIZER),
    }
    rows: dict[str, Summary] = {}
    times: dict[str, float] = {}
    solved = problem(GaitConfig())  # every run's planning settings are the default's
    for name, config in runs.items():
        out = run_experiment(attempts, seed, config, workers=2, progress=False, gait_problem=solved)
        rows[f"planlearn ({name})"] = out.summary()
        times[name] = out.wall_time_s or 0.0
    rows[PAPER_NAME] = PAPER
    c = rows["planlearn (plan-constrained)"]
    u = rows[f"planlearn (unconstrained, budget {ablation_budget})"]
    timing = ", ".join(f"{name} {t:.0f} s" for name, t in times.items())
    return (
        f"## Gait: the paper's experiment ({attempts} attempts)\n\n"
        f"Commands (2 processes): `.venv/bin/planlearn gait experiment --optimizer hill-climb --attempts {attempts}"
        f" --seed {seed}` (the paper's hill climber); the ablation adds `--unconstrained` (and `--max-trials"
        f" {ablation_budget}`); restarts against local maxima (beyond the paper) add `--restart-after 25`; the last"
        f" row is planlearn's default learner, `--optimizer {DEFAULT_OPTIMIZER}` (`gait experiment` without"
        " `--optimizer`).\n\n"
        f"```\n{format_table(rows)}\n```\n\n"
        "Trial statistics are over the successful attempts, as the paper reports them.\n\n"
        f"- Wall time: {timing} (target for the 15-attempt experiment: ≤ 5 minutes).\n"
        f"- Trials the unconstrained ablation needs relative to the plan-constrained learner:"
        f" {_trials_ratio(c, u, ablation_budget)}.\n"
    )


def bench_space(samples: int = 200) -> str:
    report = space_report(GaitConfig(), samples=samples)
    return (
        "## Gait: how much the planner does\n\n"
        f"Command: `.venv/bin/planlearn gait space --samples {samples}`\n\n"
        f"```\n{report.table()}\n```\n"
    )
