"""``gait compare``'s bookkeeping (cells, seeds, the resumable file, the table) on a cheap stand-in trial, and one
real-physics check that its hill-climber cell is ``gait experiment``'s attempt."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fake_gait import NO_PROBLEM, fake_setup
from planlearn.errors import InputError, OptionError
from planlearn.gait.learning import compare
from planlearn.gait.learning.attempt import Attempt
from planlearn.gait.learning.compare import run_comparison
from planlearn.gait.learning.comparison import CellAttempt, CellSummary, CompareConfig, format_markdown

CONFIG = CompareConfig(optimizers=("hill-climb", "random"), spaces=("constrained", "box"), max_trials=30)


@pytest.fixture
def fake_trials(monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, int]]:
    calls: list[tuple[str, int]] = []

    def setup(space_name: str, seed: int, gait, gait_problem):
        calls.append((space_name, seed))
        return fake_setup(space_name, seed, gait, gait_problem)

    monkeypatch.setattr(compare, "trial_setup", setup)
    return calls


def test_every_cell_runs_the_same_seeds_and_is_summarised(fake_trials, tmp_path: Path) -> None:
    out = run_comparison(3, 10, CONFIG, workers=1, json_path=tmp_path / "c.json", progress=False,
                         gait_problem=NO_PROBLEM)  # fmt: skip
    assert list(out.cells) == ["hill-climb/constrained", "hill-climb/box", "random/constrained", "random/box"]
    assert all([r.attempt.seed for r in recs] == [10, 11, 12] for recs in out.cells.values())
    assert len(fake_trials) == 12
    for cell, recs in out.cells.items():
        s = out.summary()[cell]
        assert s.attempts == 3 and s.successes == sum(r.attempt.success for r in recs)
        assert all(len(r.attempt.distances_m) == r.attempt.trials <= 30 for r in recs)
        assert recs[0].attempt.learner == cell.split("/")[0] and recs[0].parameters == 3 and recs[0].cell == cell
    saved = json.loads((tmp_path / "c.json").read_text())
    assert saved["cells"] == {c: [r.to_record() for r in rs] for c, rs in out.cells.items()}
    assert saved["config"]["hill"]["max_trials"] == 30 and set(saved["libraries"]) == {"cma", "optuna"}


def test_a_rerun_resumes_and_adds_cells_and_attempts(fake_trials, tmp_path: Path) -> None:
    path = tmp_path / "c.json"
    first = run_comparison(2, 0, CONFIG, workers=1, json_path=path, progress=False, gait_problem=NO_PROBLEM)
    fake_trials.clear()
    again = run_comparison(2, 0, CONFIG, workers=1, json_path=path, progress=False, gait_problem=NO_PROBLEM)
    assert fake_trials == [] and again.cells == first.cells, "finished attempts are never rerun"
    more = CompareConfig(optimizers=("hill-climb", "random", "tpe"), spaces=("constrained", "box"), max_trials=30)
    out = run_comparison(3, 0, more, workers=1, json_path=path, progress=False, gait_problem=NO_PROBLEM)
    assert len(fake_trials) == 4 * 1 + 2 * 3, "seed 2 of the four old cells, seeds 0-2 of the two tpe cells"
    assert out.cells["hill-climb/box"][:2] == first.cells["hill-climb/box"]
    # another budget would mix two experiments in one file: refused, naming the setting
    with pytest.raises(InputError, match=r"hill.max_trials: 30 in the file, 40 now"):
        run_comparison(1, 0, CompareConfig(optimizers=("random",), max_trials=40), json_path=path, progress=False)


def test_the_same_seed_gives_the_same_comparison(fake_trials) -> None:
    a = run_comparison(2, 5, CONFIG, workers=1, progress=False, gait_problem=NO_PROBLEM)
    b = run_comparison(2, 5, CONFIG, workers=1, progress=False, gait_problem=NO_PROBLEM)
    for cell in a.cells:
        for ra, rb in zip(a.cells[cell], b.cells[cell], strict=True):
            assert {**ra.to_record(), "wall_time_s": 0} == {**rb.to_record(), "wall_time_s": 0}


def _cell_attempt(success: bool, trials: int, wall_time_s: float) -> CellAttempt:
    attempt = Attempt(seed=0, success=success, trials=trials, best_distance_m=0.5, best_params={},
                      distances_m=(0.5,) * trials, mass_scale=1.0, friction_scale=1.0, wall_time_s=wall_time_s,
                      learner="tpe")  # fmt: skip
    return CellAttempt(attempt, "constrained", 7, 0)


def test_summary_counts_failures_at_the_budget_and_the_table_shows_it() -> None:
    recs = [_cell_attempt(True, 4, 1.0), _cell_attempt(True, 10, 2.0), _cell_attempt(False, 50, 3.0)]
    s = CellSummary.of(recs, 50)
    assert (s.successes, s.mean, s.median, s.mean_at_budget, s.wall_time_s) == (2, 7.0, 7.0, 64 / 3, 6)
    table = format_markdown({"tpe/constrained": s, "random/box": CellSummary.of([], 50)}, 50)
    assert "| tpe | constrained | 7 | 2/3 | 7.0 | 7.0 | 21.3 | 6 |" in table
    assert "| random | box | – | 0/0 | – | – | – | 0 |" in table and "failures at 50" in table


def test_unknown_cells_are_refused_before_any_work() -> None:
    with pytest.raises(OptionError, match="unknown search space cube"):
        CompareConfig(spaces=("cube",))


@pytest.mark.slow
def test_the_hill_climber_cell_is_the_experiments_attempt() -> None:
    from planlearn.gait.learning.attempt import run_attempt
    from planlearn.gait.learning.config import GaitConfig
    from planlearn.gait.learning.hillclimb import HillClimbConfig
    from planlearn.gait.learning.problem import problem

    gait = GaitConfig(time_limit_s=20.0, hill=HillClimbConfig(max_trials=4), optimizer="hill-climb")
    solved = problem(gait)
    cell = compare.run_cell_attempt("hill-climb", "constrained", 1, CompareConfig(max_trials=4, gait=gait), solved)
    experiment = run_attempt(1, gait, gait_problem=solved)
    assert cell.attempt.distances_m == experiment.distances_m and cell.attempt.best_params == experiment.best_params
    assert cell.attempt.trials == experiment.trials and cell.parameters == 7
