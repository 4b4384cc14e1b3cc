"""The gait results as typed objects: each round-trips through its JSON and its file, the files written before
formats were named (``tests/data/gait/*-v1.json``, written by that code) load as version 1 and resume, a file of
another kind is one error naming it, the tables are what the commands print, and the best attempt."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from planlearn.errors import InputError
from planlearn.gait.learning.analysis import RandomPoints, SpaceReport
from planlearn.gait.learning.attempt import Attempt, AttemptTrial, best_attempt
from planlearn.gait.learning.compare import run_comparison
from planlearn.gait.learning.comparison import CellAttempt, CompareConfig, Comparison, library_versions
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Experiment, run_experiment
from planlearn.gait.learning.hillclimb import HillClimbConfig

DATA = Path(__file__).resolve().parents[2] / "data" / "gait"


def _attempt(seed: int, success: bool, trials: int, best: float, learner: str | None = "tpe") -> Attempt:
    distances = tuple(best if i == trials - 1 else best / 2 for i in range(trials))
    return Attempt(seed=seed, success=success, trials=trials, best_distance_m=best,
                   best_params={"eps": 5.0, "a": 0.25}, distances_m=distances, mass_scale=1.0, friction_scale=0.9,
                   wall_time_s=1.5, learner=learner)  # fmt: skip


def test_the_best_attempt_is_the_success_in_fewest_trials_else_the_longest_walk() -> None:
    runs = [_attempt(0, False, 150, 0.45), _attempt(1, True, 30, 0.52), _attempt(2, True, 4, 0.50),
            _attempt(3, True, 9, 0.61)]  # fmt: skip
    assert best_attempt(runs).seed == 2
    assert best_attempt([_attempt(0, False, 150, 0.2), _attempt(1, False, 150, 0.4)]).seed == 1
    with pytest.raises(ValueError, match="no attempts"):
        best_attempt([])


def test_an_attempt_round_trips_and_prints_as_gait_learn(tmp_path: Path) -> None:
    a = _attempt(3, True, 2, 0.52)
    assert Attempt.from_json(json.loads(json.dumps(a.to_json()))) == a
    path = a.save(tmp_path / "a.json")
    assert json.loads(path.read_text())["format"] == "planlearn.gait.attempt/1" == Attempt.FORMAT
    assert Attempt.load(path) == a
    head = "seed 3: reached the target after 2 trials; best distance 0.520 m"
    assert a.table() == f"{head}\n  {'eps':60s}  5.0000\n  {'a':60s}  0.2500"
    assert a.history == (AttemptTrial(1, 0.26, 0.26, False), AttemptTrial(2, 0.52, 0.52, True))


def test_the_files_written_before_formats_were_named_load_as_version_1() -> None:
    attempt = Attempt.load(DATA / "attempt-v1.json")
    assert attempt.seed == 3 and attempt.trials == len(attempt.distances_m) == 2
    assert attempt.learner is None, "a gait learn record of then did not name its learner"
    saved = json.loads((DATA / "experiment-v1.json").read_text())
    experiment = Experiment.load(DATA / "experiment-v1.json")
    assert [a.seed for a in experiment.attempts] == [0, 1] and experiment.seed == 0
    assert {a.learner for a in experiment.attempts} == {"hill-climb"}, "from the configuration, which names none"
    assert experiment.config.time_limit_s == 2.0 and experiment.wall_time_s is None
    assert experiment.summary().to_json() == saved["summary"]
    saved = json.loads((DATA / "comparison-v1.json").read_text())
    comparison = Comparison.load(DATA / "comparison-v1.json")
    assert list(comparison.cells) == ["random/box", "random/constrained", "tpe/box", "tpe/constrained"]
    assert comparison.cells["tpe/box"][1].attempt.learner == "tpe" and comparison.max_trials == 2
    assert {c: s.to_json() for c, s in comparison.summary().items()} == saved["summary"]
    assert comparison.seed is None and comparison.wall_time_s is None, "a file records no run"


def test_the_files_of_then_resume(tmp_path: Path) -> None:
    """Every attempt asked for is in the file: nothing runs, and the result is the file's."""
    shutil.copy(DATA / "experiment-v1.json", tmp_path / "e.json")
    config = GaitConfig(time_limit_s=2.0, optimizer="hill-climb", hill=HillClimbConfig(max_trials=2))
    resumed = run_experiment(2, 0, config, workers=1, json_path=tmp_path / "e.json", progress=False)
    assert resumed.attempts == Experiment.load(DATA / "experiment-v1.json").attempts
    # a comparison records the optimisation libraries' versions (a learner's attempts depend on them) and resumes only
    # under the same: the file's are set to the installed ones, as if it had been written here
    saved = json.loads((DATA / "comparison-v1.json").read_text())
    (tmp_path / "c.json").write_text(json.dumps({**saved, "libraries": library_versions()}))
    compared = CompareConfig(("random", "tpe"), ("constrained", "box"), 2, GaitConfig(time_limit_s=2.0))
    again = run_comparison(2, 0, compared, workers=1, json_path=tmp_path / "c.json", progress=False)
    assert again.attempts_run == 0 and again.cells["tpe/box"] == Comparison.load(tmp_path / "c.json").cells["tpe/box"]


def test_new_files_name_their_format_and_read_back(tmp_path: Path) -> None:
    experiment = Experiment(GaitConfig(optimizer="random"), 4, (_attempt(4, False, 3, 0.2, "random"),), 12.5, "ab")
    saved = json.loads(experiment.save(tmp_path / "e.json").read_text())
    assert saved["format"] == "planlearn.gait.experiment/1" and saved["summary"]["attempts"] == 1
    assert Experiment.load(tmp_path / "e.json") == experiment
    cell = CellAttempt(_attempt(0, True, 2, 0.6, "tpe"), "box", 43, 5)
    comparison = Comparison(GaitConfig(), 2, {"tpe/box": (cell,)}, {"cma": "4"}, "ab", 0, 1, 3.0, 1)
    saved = json.loads(comparison.save(tmp_path / "c.json").read_text())
    assert saved["format"] == "planlearn.gait.comparison/1" and saved["cells"]["tpe/box"][0]["optimizer"] == "tpe"
    assert Comparison.load(tmp_path / "c.json") == comparison
    points = RandomPoints(2, 1, 0.5, 0.25, 0.25)
    report = SpaceReport(11, 7, 43, 0.01, 0.001, points, points)
    assert SpaceReport.load(report.save(tmp_path / "s.json")) == report
    assert "random feasible point reaches target    1/2 (50.0 %)" in report.table()


@pytest.mark.parametrize(
    ("kind", "content", "why"),
    [
        (Experiment, "[1, 2]", "expected a JSON object, got list"),
        (Experiment, (DATA / "attempt-v1.json").read_text(), 'missing "config"'),
        (Experiment, '{"format": "planlearn.gait.comparison/1"}', "expected \"format\": 'planlearn.gait.experiment/1'"),
        (Attempt, (DATA / "experiment-v1.json").read_text(), "missing"),
        (Attempt, '{"seed": 1, "success": "yes"}', "missing"),
        (Comparison, (DATA / "experiment-v1.json").read_text(), "missing"),
        (Experiment, json.dumps({"config": {}, "attempts": [{"seed": "x"}]}), "attempts[0]"),
        (Experiment, json.dumps({"config": {"hill": {"max_trialz": 1}}, "attempts": []}), "max_trialz"),
    ],
)  # fmt: skip
def test_a_file_of_another_kind_is_one_error_naming_it(tmp_path: Path, kind: type, content: str, why: str) -> None:
    path = tmp_path / "result.json"
    path.write_text(content)
    with pytest.raises(InputError) as info:
        kind.load(path)
    message = str(info.value)
    assert message.startswith(f"{path}: is not ") and why in message and "\n" not in message


def test_the_experiments_table_sets_its_row_beside_the_papers() -> None:
    attempts = (_attempt(0, True, 2, 0.5), _attempt(1, False, 150, 0.3), _attempt(2, True, 9, 0.6))
    experiment = Experiment(GaitConfig(), 0, attempts)
    assert experiment.table() == (
        "                                          attempts successes   min   max   mean median\n"
        "--------------------------------------------------------------------------------------\n"
        "planlearn (tpe-centred, plan-constrained)        3         2     2     9    5.5    5.5\n"
        "paper (Cycloid II, §6)                          15        14     9    92   42.0      –"
    )
    quadruped = Experiment(GaitConfig.for_robot("quadruped", constrained=False), 0, attempts)
    assert quadruped.name() == "planlearn (tpe-centred, unconstrained, quadruped)"
