"""The recipe (run_recipe): unchanged without a mix; with one, trained on it and reported per pattern, resumable."""

import json
from dataclasses import replace
from pathlib import Path

import pytest

from planlearn.errors import InputError
from planlearn.terrain.cloning import experiment
from planlearn.terrain.cloning.dagger import DaggerConfig
from planlearn.terrain.cloning.experiment import QUICK, Recipe, run_recipe
from planlearn.terrain.cloning.report import RecipeReport, per_pattern
from planlearn.terrain.control.evaluation import Evaluation, FieldResult, Run
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.trees import load_model
from planlearn.terrain.world.sources import FieldSource, PatternMix, sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig
from planlearn.viz.terrain_plots import field_of

# Fields of two rows of eight posts (0.2 m × 0.8 m): a few actions cross them, so the whole recipe runs in seconds.
TINY = Recipe(
    mix=PatternMix.parse("flat=1,random=1"),
    fields=FieldConfig(rows_per_pallet=2, cols=8, max_units=2),
    train_fields=2, dagger_rounds=1, dagger_fields=1, test_fields=1, cv_folds=0,
    instructor=InstructorConfig(budget=30),
    dagger=DaggerConfig(query=InstructorConfig(budget=15), states_per_run=2),
    failure_rounds=1, failure_fields=2,
    failure_dagger=DaggerConfig(query=InstructorConfig(budget=15), states_per_run=2, success_states=0),
)  # fmt: skip


def test_without_a_mix_the_recipe_is_the_benchmarks() -> None:
    assert Recipe().test_sources(50) == sources_from_seeds(50, 0)
    assert list(QUICK.test_groups(4)) == ["random"] and Recipe().training == "random"
    assert (
        experiment._by_hand(Recipe(), 50)[0] == "planlearn terrain instruct --count 400 --seed 10000 --out examples.csv"
    )


def test_the_table_reports_fields_the_instructor_cannot_cross() -> None:
    def result(source: FieldSource, inst: str, tree: str) -> FieldResult:
        runs = {"tree": (tree == "success", tree), "instructor": (inst == "success", "no-path" if inst == "failure"
                                                                    else inst)}  # fmt: skip
        return FieldResult(source, "", {name: Run(ok, r, "", 3, 0.1) for name, (ok, r) in runs.items()})

    tests = {"valley": sources_from_seeds(2, 0, "valley")}
    one, two = tests["valley"]
    main = Evaluation(("tree", "instructor"), (result(one, "success", "success"), result(two, "failure", "stuck")))
    (row,) = per_pattern(main, tests)
    assert row.row(main.controllers) == "| valley | 1/2 = 50% | 1/2 = 50% | 1/2 (valley-s1) | 1/1 = 100% |"


@pytest.fixture(scope="module")
def ran(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    workdir = tmp_path_factory.mktemp("recipe")
    return workdir, run_recipe(workdir, TINY, workers=1, command="planlearn terrain experiment --work W").table()


def test_a_mixed_recipe_trains_on_the_mix_and_reports_per_pattern(ran: tuple[Path, str]) -> None:
    workdir, report = ran
    assert "trained on the mix flat=1,random=1" in report and "Per pattern" in report
    assert (workdir / "report.md").read_text() == report
    saved = RecipeReport.load(workdir / "report.json")
    assert saved.table() == report, "the typed report reads back to the same Markdown"
    assert saved.tree().name == "sklearn, + DAgger" and saved.tree().summary.fields == 2
    log = [json.loads(line) for line in (workdir / "examples.fields.jsonl").read_text().splitlines()]
    assert sorted(e["field"] for e in log) == ["flat-s10000", "random-s10001"]  # drawn from the mix by seed
    for name in ("model-bc.json", "model-dagger.json"):
        load_model(workdir / name)
    failure_log = [json.loads(line) for line in (workdir / "dagger-failures.fields.jsonl").read_text().splitlines()]
    assert sorted(e["field"] for e in failure_log) == ["dagger1/flat-s44000", "dagger1/random-s44001"]
    assert "round 2: a tree of" in report and "drove 2 fields, labelled where it failed" in report
    assert "--dagger-out dagger-failures.csv" in report and "--success-states 0" in report
    everything = json.loads((workdir / "evaluation-1.json").read_text())
    assert [f["field"] for f in everything["fields"]] == ["flat-s0", "random-s0"]
    for pattern in ("flat", "random"):
        one = json.loads((workdir / f"evaluation-{pattern}-1.json").read_text())
        assert [f["field"] for f in one["fields"]] == [f"{pattern}-s0"] and one["summary"]["tree"]["fields"] == 1
        assert field_of(Evaluation.from_json(one).fields[0]) is not None  # figures rebuild the field from its source
        assert any(line.startswith(f"| {pattern} |") for line in report.splitlines())


def test_the_recipe_resumes_and_refuses_another(ran: tuple[Path, str], monkeypatch: pytest.MonkeyPatch) -> None:
    workdir, _ = ran
    model = (workdir / "model-dagger.json").read_text()
    searched: list[int] = []
    original = experiment.instruct
    monkeypatch.setattr(experiment, "evaluate", lambda *a, **k: pytest.fail("stop after training"))

    def counting(sources, *args, **kwargs):  # type: ignore[no-untyped-def]
        summary = original(sources, *args, **kwargs)
        searched.append(summary.ran)
        return summary

    monkeypatch.setattr(experiment, "instruct", counting)
    with pytest.raises(pytest.fail.Exception, match="stop after training"):
        run_recipe(workdir, replace(TINY, test_fields=3), workers=1)  # the test fields may change on a resume
    assert searched == [0] and (workdir / "model-dagger.json").read_text() == model
    with pytest.raises(InputError, match=r"recipe\.json.*another recipe \(mix\.weights"):
        run_recipe(workdir, replace(TINY, mix=PatternMix.parse("random=1")), workers=1)


def test_a_recipe_recorded_before_a_setting_existed_resumes_at_its_default(tmp_path: Path) -> None:
    experiment.check_recipe(tmp_path, TINY)
    record = tmp_path / "recipe.json"
    written = json.loads(record.read_text())
    del written["instructor"]["lazy"], written["dagger"]["query"]["goal_lookahead"]  # as an earlier planlearn wrote it
    record.write_text(json.dumps(written))
    experiment.check_recipe(tmp_path, TINY)  # at their defaults: the same recipe
    with pytest.raises(InputError, match=r"another recipe \(instructor\.lazy: \(not recorded\) in the file, True now"):
        experiment.check_recipe(tmp_path, replace(TINY, instructor=InstructorConfig(budget=30, lazy=True)))


def test_a_second_run_in_the_same_work_directory_is_refused(tmp_path: Path) -> None:
    from planlearn.locks import OutputLockedError, exclusive

    with exclusive(tmp_path), pytest.raises(OutputLockedError, match="another planlearn process is writing it"):
        run_recipe(tmp_path, Recipe())
    assert not list(tmp_path.iterdir()), "refused before writing anything"


def test_the_by_hand_commands_carry_an_instructor_budget_other_than_the_default() -> None:
    from planlearn.terrain.cloning.experiment import QUICK_MIX

    assert " --budget 150 " in experiment._by_hand(QUICK_MIX, 2)[0]
