"""The paper's experiment: seeded attempts, the experiment file, resuming, the table."""

from __future__ import annotations

import dataclasses
import json

import pytest

from planlearn.errors import InputError
from planlearn.gait.learning.attempt import Attempt, run_attempt
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import Experiment, Summary, finished_attempts, format_table, run_experiment
from planlearn.gait.learning.hillclimb import HillClimbConfig
from planlearn.gait.learning.results import setting_differences

QUICK = GaitConfig(time_limit_s=4.0, hill=HillClimbConfig(max_trials=3))


def test_an_attempt_is_reproducible_from_its_seed() -> None:
    a, b = run_attempt(5, QUICK), run_attempt(5, QUICK)
    assert a.distances_m == b.distances_m and a.best_params == b.best_params
    assert a.trials == len(a.distances_m) == 3
    assert run_attempt(6, QUICK).distances_m != a.distances_m


def test_perturbations_are_per_attempt_and_seeded() -> None:
    cfg = GaitConfig(time_limit_s=2.0, perturb_sd=0.1, mass_scale=1.2, hill=HillClimbConfig(max_trials=1))
    a, b = run_attempt(1, cfg), run_attempt(2, cfg)
    assert a.mass_scale != b.mass_scale and a.friction_scale != b.friction_scale
    assert run_attempt(1, cfg).mass_scale == a.mass_scale
    assert 0.8 < a.mass_scale / 1.2 < 1.25


def test_experiment_writes_json_and_resumes(tmp_path) -> None:
    out = tmp_path / "out.json"
    first = run_experiment(2, seed=10, config=QUICK, workers=1, json_path=out, progress=False)
    saved = json.loads(out.read_text())
    assert [r["seed"] for r in saved["attempts"]] == [10, 11]
    for r in saved["attempts"]:
        assert set(r) >= {"seed", "success", "trials", "best_distance_m", "best_params"}
        assert all(isinstance(v, float) for v in r["best_params"].values())
    # a larger run with the same configuration reuses the two attempts it already has
    more = run_experiment(3, seed=10, config=QUICK, workers=2, json_path=out, progress=False)
    assert more.attempts[:2] == first.attempts
    assert [a.seed for a in more.attempts] == [10, 11, 12]


def test_resuming_with_another_configuration_is_refused(tmp_path) -> None:
    out = tmp_path / "out.json"
    run_experiment(1, seed=0, config=QUICK, workers=1, json_path=out, progress=False)
    other = GaitConfig(time_limit_s=4.0, constrained=False, hill=HillClimbConfig(max_trials=3))
    with pytest.raises(InputError, match=r"other settings \(constrained: True in the file, False now\)"):
        run_experiment(1, seed=0, config=other, workers=1, json_path=out, progress=False)
    paper = tmp_path / "paper.json"  # a file of the hill climber (as every file before the default changed)
    run_experiment(1, seed=0, config=dataclasses.replace(QUICK, optimizer="hill-climb"), workers=1,
                   json_path=paper, progress=False)  # fmt: skip
    with pytest.raises(InputError, match=r"other settings \(optimizer: .*tpe"):
        run_experiment(1, seed=0, config=QUICK, workers=1, json_path=paper, progress=False)
    out.write_text("{ not json")
    with pytest.raises(InputError, match=r"out\.json:1:3"):
        run_experiment(1, seed=0, config=QUICK, workers=1, json_path=out, progress=False)


def _attempt(seed: int, success: bool, trials: int) -> Attempt:
    distances = tuple(0.5 if success and i == trials - 1 else 0.1 for i in range(trials))
    return Attempt(seed=seed, success=success, trials=trials, best_distance_m=max(distances, default=float("-inf")),
                   best_params={"eps": 5.0}, distances_m=distances, mass_scale=1.0, friction_scale=1.0,
                   wall_time_s=1.0, learner="tpe-centred")  # fmt: skip


def test_summary_is_over_successful_attempts() -> None:
    s = Summary.of([_attempt(0, True, 9), _attempt(1, False, 150), _attempt(2, True, 92)])
    assert s == Summary(attempts=3, successes=2, min=9, max=92, mean=50.5, median=50.5)
    table = format_table({"ours": s})
    assert "ours" in table and "50.5" in table


def test_a_rerun_with_fewer_or_other_seeds_keeps_every_finished_attempt(tmp_path) -> None:
    out = tmp_path / "out.json"
    run_experiment(3, seed=0, config=QUICK, workers=2, json_path=out, progress=False)
    fewer = run_experiment(1, seed=0, config=QUICK, workers=1, json_path=out, progress=False)
    assert [a.seed for a in fewer.attempts] == [0], "the run reports what it was asked for"
    other = run_experiment(1, seed=7, config=QUICK, workers=1, json_path=out, progress=False)
    assert [a.seed for a in other.attempts] == [7]
    saved = json.loads(out.read_text())
    assert [r["seed"] for r in saved["attempts"]] == [0, 1, 2, 7], "nothing finished is ever dropped"
    assert saved["summary"]["attempts"] == 4


def test_the_domain_is_compared_by_its_contents_not_its_path(tmp_path, monkeypatch) -> None:
    import dataclasses
    import shutil

    from planlearn.gait.language.domain import DEFAULT_DOMAIN

    copy = tmp_path / "walking.domain"
    shutil.copy(DEFAULT_DOMAIN, copy)
    out = tmp_path / "out.json"
    config = dataclasses.replace(QUICK, domain_path=str(copy))
    run_experiment(1, seed=0, config=config, workers=1, json_path=out, progress=False)
    monkeypatch.chdir(tmp_path)  # the same file spelled ./walking.domain is the same domain
    same = dataclasses.replace(QUICK, domain_path="./walking.domain")
    resumed = run_experiment(1, seed=0, config=same, workers=1, json_path=out, progress=False)
    assert resumed.attempts[0].trials >= 1
    copy.write_text(copy.read_text().replace("# ", "#  ", 1) + "\n# edited\n")  # edited in place
    with pytest.raises(InputError, match="domain file contents"):
        run_experiment(1, seed=0, config=same, workers=1, json_path=out, progress=False)


def test_a_second_writer_of_the_same_file_is_refused(tmp_path) -> None:
    from planlearn.locks import OutputLockedError, exclusive

    out = tmp_path / "out.json"
    with exclusive(out), pytest.raises(OutputLockedError, match="another planlearn process is writing it"):
        # the lock is per process and re-entrant only there: a fork stands for the second process
        import multiprocessing as mp

        ctx = mp.get_context("fork")
        with ctx.Pool(1) as pool:
            pool.apply(_run_one, (str(out),))


def _run_one(out: str) -> None:
    run_experiment(1, seed=0, config=QUICK, workers=1, json_path=out, progress=False)


def test_the_learner_and_its_start_are_recorded_only_when_not_the_papers() -> None:
    paper = dataclasses.replace(QUICK, optimizer="hill-climb")
    assert "optimizer" not in paper.to_json() and "start" not in paper.to_json(), "old files still resume"
    # the default learner is recorded
    assert QUICK.optimizer == "tpe-centred" and QUICK.to_json()["optimizer"] == "tpe-centred"
    assert GaitConfig.from_json(paper.to_json()) == paper  # a file that names no learner is the hill climber's
    told = GaitConfig(optimizer="random", start=(("a", 1.0), ("b", 2.0)))
    saved = json.loads(json.dumps(told.to_json()))
    assert saved["optimizer"] == "random" and saved["start"] == {"a": 1.0, "b": 2.0}
    assert GaitConfig.from_json(saved) == told


def test_another_learner_through_the_experiment_is_that_learner() -> None:
    from planlearn.gait.learning.hillclimb import TrialOutcome
    from planlearn.gait.learning.optimizers import SearchSettings, run_optimizer
    from planlearn.gait.learning.problem import problem

    cfg = GaitConfig(time_limit_s=2.0, optimizer="random", hill=HillClimbConfig(max_trials=2))
    rec = run_attempt(4, cfg)
    space = problem(cfg).constraints.space
    points = []

    def record(x):
        points.append(space.to_assignment(x))
        return TrialOutcome(0.0, False, "fall")

    run_optimizer("random", space, record, 4, SearchSettings(max_trials=2))
    assert rec.trials == 2 and rec.best_params in points, "the experiment's trials are random search's points"
    assert rec.learner == "random"


def test_the_robot_is_recorded_only_when_not_the_biped_and_brings_its_own_trial() -> None:
    from planlearn.gait.robots.registry import robot_spec

    assert "robot" not in GaitConfig().to_json(), "files written before robots existed still resume"
    quad = GaitConfig.for_robot("quadruped", hill=HillClimbConfig(max_trials=300))
    spec = robot_spec("quadruped")
    assert (quad.domain_path, quad.target_m, quad.time_limit_s) == (spec.domain, 0.3, 60.0)
    saved = json.loads(json.dumps(quad.to_json()))
    assert saved["robot"] == "quadruped" and GaitConfig.from_json(saved) == quad
    assert GaitConfig.for_robot("quadruped", target_m=0.2).target_m == 0.2


def _empty(path, config: GaitConfig = QUICK) -> None:
    from planlearn.gait.learning.results import domain_sha256

    Experiment(config, 0, (), domain_sha256=domain_sha256(config.domain_path)).save(path)


def test_a_file_of_another_robot_is_refused_naming_it(tmp_path) -> None:
    path = tmp_path / "biped.json"
    _empty(path)
    quad = GaitConfig.for_robot("quadruped", domain_path=QUICK.domain_path, time_limit_s=4.0, target_m=0.5,
                                hill=QUICK.hill)  # fmt: skip
    with pytest.raises(InputError, match=r"robot: \(not recorded\) in the file, 'quadruped' now"):
        finished_attempts(path, quad)


def test_a_file_written_before_a_setting_existed_resumes_at_its_default(tmp_path) -> None:
    path = tmp_path / "old.json"
    _empty(path)
    saved = json.loads(path.read_text())
    del saved["config"]["hill"]["restart_after"]  # as a planlearn from before restarts wrote it
    path.write_text(json.dumps(saved))
    assert finished_attempts(path, QUICK) == {}
    restarting = dataclasses.replace(QUICK, hill=HillClimbConfig(max_trials=3, restart_after=25))
    with pytest.raises(InputError, match=r"hill\.restart_after: \(not recorded\) in the file, 25 now"):
        finished_attempts(path, restarting)
    diffs = setting_differences(saved, QUICK.to_json())  # without the defaults every missing setting is a difference
    assert diffs == ["hill.restart_after: (not recorded) in the file, None now"]


@pytest.fixture
def saved_experiment(tmp_path):
    """An experiment file of two attempts (seeds 10 and 11), its path and its JSON to edit."""
    out = tmp_path / "out.json"
    run_experiment(2, seed=10, config=QUICK, workers=1, json_path=out, progress=False)
    return out, json.loads(out.read_text())


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda o: o["attempts"][0].update(trials=10**12), r"attempts\[0\]\.trials: expected a number of trials"),
        (lambda o: o["attempts"][0]["distances_m"].__setitem__(0, 1e308), r"distances_m\[0\]: expected a distance"),
        (lambda o: o["attempts"][1].update(seed=10), "seed 10 is there twice"),
        (lambda o: o["attempts"][0].update(trials=2), "trials is 2, but distances_m has 3 trials"),
        (lambda o: o["attempts"][0].update(best_distance_m=9.0), "best_distance_m is 9.0, but the longest"),
        (lambda o: o["attempts"][0].update(mass_scale=1.5), "perturbation is not the one this seed"),
        (lambda o: o["attempts"][0].update(trials=4, distances_m=[0.1] * 4, best_distance_m=0.1),
         "ran 4 trials, more than the budget of 3"),
    ],
)  # fmt: skip
def test_a_hand_edited_experiment_file_is_refused_on_resume(saved_experiment, edit, expected: str) -> None:
    out, saved = saved_experiment
    edit(saved)
    out.write_text(json.dumps(saved))
    with pytest.raises(InputError, match=expected):
        run_experiment(2, seed=10, config=QUICK, workers=1, json_path=out, progress=False)
