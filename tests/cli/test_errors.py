"""One error path: every bad option value, unwritable output and expected failure is one line and exit status 2,
before any work; only a bug prints a traceback, and says it is one (exit 1)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from planlearn.cli.main import main


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """Run a command that argparse must refuse; its one-line message."""
    with pytest.raises(SystemExit) as exited:
        main(argv)
    assert exited.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (
            ["terrain", "instruct", "--count", "-1", "--out", "x.csv"],
            "--count: expected a whole number from 1 to 100000, got '-1'",
        ),
        (
            ["terrain", "instruct", "--count", "2", "--weight", "nan", "--out", "x.csv"],
            "--weight: expected a number from 0 to 100, got 'nan'",
        ),
        (["terrain", "generate", "--post-width-m", "0", "--out", "f.csv"], "--post-width-m: expected a number from"),
        (["terrain", "generate", "--post-width-m", "100", "--out", "f.csv"], "from 0.01 to 1, got '100'"),
        (
            ["terrain", "import-png", "m.png", "--post-width-m", "1e-9", "--height-scale-m", "1", "--out", "f.csv"],
            "--post-width-m: expected a number from 0.01 to 1, got '1e-9'",
        ),
        (
            ["terrain", "generate", "--pallets", "0", "--out", "f.csv"],
            "--pallets: expected a whole number from 1 to 1000, got '0'",
        ),
        (
            ["terrain", "generate", "--max-units", "0", "--out", "f.csv"],
            "--max-units: expected a whole number from 1 to 1000, got '0'",
        ),
        (
            ["terrain", "generate", "--seed", "1_000", "--out", "f.csv"],
            "--seed: expected a whole number from 0 to 4294967295, got '1_000'",
        ),
        (["terrain", "import-png", "m.png", "--height-scale-m", "inf", "--out", "f.csv"], "--height-scale-m: expected"),
        (["terrain", "import-png", "m.png", "--height-scale-m", "1", "--unit-m", "0", "--out", "f.csv"], "--unit-m"),
        (["gait", "learn", "--max-trials", "0"], "--max-trials: expected a whole number from 1 to"),
        (["gait", "experiment", "--noise", "-0.1"], "--noise: expected a number > 0"),
        (["gait", "video", "--out", "x.mp4", "--video-fps", "inf"], "--video-fps: expected a number from 1 to 240"),
        (["gait", "video", "--out", "x.mp4", "--video-fps", "1e-10"], "--video-fps: expected a number from 1 to 240"),
    ],
)
def test_bad_option_values_are_refused_naming_the_option(argv, expected, capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert expected in _refused(argv, capsys)
    assert not list(tmp_path.iterdir()), "refused before anything was written"


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (
            ["terrain", "generate", "--max-units", "1000"],
            "1000 units of 0.05 m = 50 m, is above the 5 m",
        ),
        (
            ["terrain", "generate", "--pallets", "100"],
            "1200 × 12 posts, more than the limit of 1000 × 1000",
        ),
        (["terrain", "instruct", "--count", "1", "--max-units", "1000"], "--max-units"),
        (["terrain", "instruct"], "give either --fields F1.csv ... or --count N [--seed S]"),
        (["terrain", "instruct", "--count", "1", "--address", "auto"], "needs --executor ray"),
    ],
)
def test_option_combinations_past_the_limits_are_one_line(argv, expected, capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main([*argv, "--out", "out.csv"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("planlearn: error: ") and expected in err and err.count("\n") == 1, err
    assert not list(tmp_path.iterdir()), "refused before anything was written"


def test_a_saved_evaluation_past_the_limits_is_refused_naming_it(tmp_path: Path, evaluation_json, capsys) -> None:
    from planlearn.io import atomic_write_json

    record = evaluation_json("random-s0")
    record["fields"][0]["source"] = {"pattern": "random", "seed": 0, "config": {"max_units": 1000}}
    atomic_write_json(tmp_path / "eval.json", record)
    assert main(["plot", "evaluation", str(tmp_path / "eval.json")]) == 2
    err = capsys.readouterr().err
    assert (
        "eval.json: is not an evaluation" in err and "field 'random-s0': source: FieldConfig: the tallest post" in err
    )
    assert "Traceback" not in err and err.count("\n") == 1


def test_a_bad_field_file_is_refused_before_any_work(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    rows = ["0.05," * 11 + "0.05"] * 3
    Path("wall.csv").write_text("\n".join([*rows, "1e18," * 11 + "1e18", *rows]) + "\n")
    assert main(["terrain", "instruct", "--fields", "wall.csv", "--out", "a.csv", "--workers", "2", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("planlearn: error: wall.csv:4:1: ") and "above the 5.0 m limit" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["wall.csv"], "nothing written"


def test_outputs_are_checked_before_any_work(tmp_path: Path, capsys) -> None:
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    under_a_file = str(a_file / "out.csv")
    msg = _refused(["terrain", "instruct", "--count", "2", "--out", under_a_file], capsys)
    assert "is a file, not a directory" in msg
    msg = _refused(["terrain", "evaluate", "--count", "2", "--json", str(tmp_path)], capsys)
    assert "is a directory; expected a file to write" in msg
    msg = _refused(["terrain", "export-scene", "field.csv", "--out", str(a_file)], capsys)
    assert "is a file; expected a directory" in msg
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        assert "not writable" in _refused(["gait", "learn", "--json", str(locked / "r.json")], capsys)


def test_a_domain_that_is_not_utf8_names_its_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "latin1.domain"
    bad.write_bytes(b"domain d\n# caf\xe9\n")
    assert main(["gait", "plan", "--domain", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:2: not UTF-8 text" in err and "Traceback" not in err


def test_planning_gives_up_at_its_time_limit(capsys) -> None:
    # a depth no other test plans with: a problem this process has solved already is not planned again
    assert main(["gait", "plan", "--max-depth", "23", "--plan-time-limit-s", "1e-9"]) == 2
    err = capsys.readouterr().err
    assert "the time limit of 1e-09 s ran out" in err and "--plan-time-limit-s" in err


def test_an_unreachable_ray_cluster_is_refused_quickly(tmp_path: Path, capsys) -> None:
    pytest.importorskip("ray", reason="ray is not installed (pip install 'planlearn[ray]')")
    t0 = time.monotonic()
    argv = ["terrain", "instruct", "--count", "1", "--executor", "ray", "--address", "127.0.0.1:1", "--quiet"]
    assert main([*argv, "--out", str(tmp_path / "x.csv")]) == 2
    assert "cannot reach the Ray cluster at 127.0.0.1:1" in capsys.readouterr().err
    assert not list(tmp_path.iterdir()), "refused before anything was written"
    assert time.monotonic() - t0 < 60, "not the minutes ray.init would retry"  # a bound, not a timing target


def test_the_j48_learner_without_its_extra_is_one_line(tmp_path: Path, capsys, toy_fields) -> None:
    from planlearn.terrain.cloning.instruct import instruct
    from planlearn.terrain.control.instructor import InstructorConfig
    from planlearn.terrain.learning.j48 import weka_available
    from planlearn.terrain.world.sources import sources_from_files

    if weka_available() is None:
        pytest.skip("python-weka-wrapper3 is installed here: J48 runs")
    data = tmp_path / "examples.csv"
    instruct(sources_from_files(toy_fields(tmp_path, 1)), data, InstructorConfig(budget=40), workers=1, progress=False)
    assert main(["terrain", "train", "--data", str(data), "--out", str(tmp_path / "m.json"), "--learner", "j48"]) == 2
    err = capsys.readouterr().err
    assert "the J48 learner: python-weka-wrapper3 is not installed" in err and "Traceback" not in err


def test_an_os_error_is_one_line_and_a_bug_says_it_is_one(monkeypatch, capsys) -> None:
    import errno

    import planlearn.cli.terrain as terrain

    def full_disk(args: object) -> int:
        raise OSError(errno.ENOSPC, "No space left on device", "/data/field.csv")

    monkeypatch.setattr(terrain, "cmd_generate", full_disk)
    assert main(["terrain", "generate", "--out", "field.csv"]) == 2
    assert capsys.readouterr().err.strip() == "planlearn: error: /data/field.csv: No space left on device"

    def broken(args: object) -> int:
        raise ZeroDivisionError("a slip")

    monkeypatch.setattr(terrain, "cmd_generate", broken)
    assert main(["terrain", "generate", "--out", "field.csv"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "ZeroDivisionError: a slip" in err and "this is a bug in planlearn" in err


def test_a_model_of_other_features_is_refused_before_any_work(tmp_path: Path, capsys) -> None:
    import numpy as np

    from planlearn.terrain.learning.learners import SklearnTreeLearner
    from planlearn.terrain.learning.trees import save_model

    rng = np.random.default_rng(0)
    model = SklearnTreeLearner().fit(rng.normal(size=(40, 2)), np.array(["forward", "back"] * 20), ["a_m", "b_m"])
    path = tmp_path / "other.json"
    save_model(model.model_, path)
    t0 = time.monotonic()
    assert main(["terrain", "evaluate", "--model", str(path), "--count", "3", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"planlearn: error: {path}:") and "Traceback" not in err
    assert time.monotonic() - t0 < 30, "refused before the fields were driven"  # a bound, not a timing target
