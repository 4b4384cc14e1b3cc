"""Examples from the instructor: replay records the search's path, resume never duplicates, bad CSVs name the line."""

import json
from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.cloning.collect import header, log_path
from planlearn.terrain.cloning.instruct import InstructJob, instruct, rerecord, run_instruct_job
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.examples import read_examples
from planlearn.terrain.learning.sensing import FieldSetup
from planlearn.terrain.world.sources import FieldSource, sources_from_files, sources_from_seeds
from planlearn.terrain.world.stepfield import StepField, read_csv, write_csv

FAST = InstructorConfig(budget=40)


def test_a_field_gives_one_row_per_step_of_the_path(tmp_path, toy_fields) -> None:
    (path,) = toy_fields(tmp_path, 1)
    result = run_instruct_job(InstructJob(FieldSetup(sources_from_files([path])[0]), FAST))
    assert result.status == "found" and result.replay_exact, "the replay reproduced the search bit for bit"
    assert result.features.shape == (len(result.actions), len(header()) - 3)
    assert np.isnan(result.features[0, -1]), "no previous action before the first step"


def test_instruct_resumes_without_losing_or_duplicating(tmp_path, toy_fields) -> None:
    fields = toy_fields(tmp_path, 4)
    out = tmp_path / "examples.csv"
    first = instruct(sources_from_files(fields), out, FAST, workers=1, progress=False, max_fields=2)  # "interrupted"
    assert (first.ran, first.skipped) == (2, 0)
    rows_after_first = read_examples(out)
    again = instruct(sources_from_files(fields), out, FAST, workers=2, progress=False)
    assert (again.ran, again.skipped) == (2, 2)
    data = read_examples(out)
    assert set(data.fields) == set(fields)
    pairs = list(zip(data.fields, data.steps.tolist(), strict=True))
    assert len(pairs) == len(set(pairs)), "no (field, step) twice"
    assert len(data) == len(rows_after_first) + again.examples
    np.testing.assert_array_equal(data.X[: len(rows_after_first)], rows_after_first.X)
    noop = instruct(sources_from_files(fields), out, FAST, workers=1, progress=False)
    assert noop.ran == 0 and len(read_examples(out)) == len(data)


def test_rows_without_a_log_entry_are_dropped_on_resume(tmp_path, toy_fields) -> None:
    fields = toy_fields(tmp_path, 2)
    out = tmp_path / "examples.csv"
    instruct(sources_from_files(fields), out, FAST, workers=1, progress=False)
    full = read_examples(out)
    log = log_path(out)
    lines = log.read_text().splitlines()
    log.write_text(lines[0] + "\n" + lines[1][:15])  # the second field's log line torn by an interruption
    with open(out, "a") as f:
        f.write(f"{fields[1]},0,1.0")  # and a torn row
    resumed = instruct(sources_from_files(fields), out, FAST, workers=1, progress=False)
    assert resumed.ran == 1
    again = read_examples(out)
    assert len(again) == len(full) and sorted(zip(again.fields, again.steps.tolist(), strict=True)) == sorted(
        zip(full.fields, full.steps.tolist(), strict=True)
    )


def test_sources() -> None:
    seeds = sources_from_seeds(3, 7)
    assert [s.field_id for s in seeds] == ["random-s7", "random-s8", "random-s9"]
    assert seeds[1].load() == FieldSource("x", seed=8).load()


def bad(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "examples.csv"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", r"examples\.csv:1: empty examples file"),
        ("field,step,a,b\n", r"examples\.csv:1: header has no 'action' column"),
        ("field,step,a,b,action\nf,0,1,2,forward\nf,1,1,forward\n", r"examples\.csv:3: 4 values, but the header has 5"),
        ("field,step,a,b,action\nf,0,1,zz,forward\n", r"examples\.csv:2:4: b: 'zz' is not a number"),
        ("field,step,a,b,action\nf,0,1,2,fly\n", r"examples\.csv:2:5: unknown action 'fly'"),
        ("field,step,a,b,action\nf,x,1,2,forward\n", r"examples\.csv:2:2: step 'x' is not an integer"),
        ("field,step,a,b,action\n", r"no examples"),
    ],
)
def test_bad_example_csvs_name_the_line(tmp_path, text: str, match: str) -> None:
    with pytest.raises(InputError, match=match):
        read_examples(bad(tmp_path, text))


def test_missing_values_read_as_nan(tmp_path) -> None:
    data = read_examples(bad(tmp_path, "field,step,a,b,action\nf,0,,nan,forward\nf,1,?,2.5,back\n"))
    assert np.isnan(data.X[0]).all() and np.isnan(data.X[1, 0]) and data.X[1, 1] == 2.5
    assert list(data.y) == ["forward", "back"] and data.feature_names == ("a", "b")


def test_rerecord_replays_logged_paths_with_other_features(tmp_path, toy_fields) -> None:
    from planlearn.terrain.learning.features import FeatureConfig, feature_names

    fields = toy_fields(tmp_path, 2)
    out = tmp_path / "examples.csv"
    instruct(sources_from_files(fields), out, FAST, workers=1, progress=False)
    paper = FeatureConfig(tracker=False, deviation=False)
    again = tmp_path / "paper.csv"
    rerecord(log_path(out), sources_from_files(fields), again, paper, workers=1)
    a, b = read_examples(out), read_examples(again)
    assert b.feature_names == feature_names(paper) and sorted(zip(a.fields, a.y, strict=True)) == sorted(
        zip(b.fields, b.y, strict=True)
    )
    same = [a.feature_names.index(n) for n in b.feature_names]
    np.testing.assert_array_equal(a.X[np.lexsort((a.steps, a.fields))][:, same], b.X[np.lexsort((b.steps, b.fields))])


def test_resuming_onto_a_changed_field_is_refused(tmp_path, toy_fields) -> None:
    (path,) = toy_fields(tmp_path, 1)
    out = tmp_path / "examples.csv"
    instruct(sources_from_files([path]), out, FAST, workers=1, progress=False)
    entry = json.loads(log_path(out).read_text().splitlines()[0])
    assert entry["field_sha256"] == read_csv(path).fingerprint()
    again = instruct(sources_from_files([path]), out, FAST, workers=1, progress=False)
    assert (again.ran, again.skipped) == (0, 1), "the same field: resumed, nothing to do"
    edited = np.array(read_csv(path).heights_m)
    edited[0, 0] += 0.05
    write_csv(StepField(edited), path)
    with pytest.raises(InputError, match="was logged on other terrain"):
        instruct(sources_from_files([path]), out, FAST, workers=1, progress=False)
