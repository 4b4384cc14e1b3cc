"""The command line: plan printing, clean errors, a learning attempt."""

from __future__ import annotations

import json
import re

from planlearn.cli.main import main


def test_gait_plan_prints_the_loop_constraints_and_bounds(capsys) -> None:
    assert main(["gait", "plan"]) == 0
    out = capsys.readouterr().out
    assert "SwaySideways(Left,Right)" in out and "-- loop" in out and "the loop closes" in out
    assert "Parameter bounds (7 free, learned)" in out


def test_a_bad_domain_is_a_one_line_error_naming_file_and_line(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.domain"
    bad.write_text("domain d\ntype Side = {Left, Right}\naction A(a)\n  where a in Nowhere\n  pre: true\n  add: true\n")
    assert main(["gait", "plan", "--domain", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("planlearn: error: ") and f"{bad}:" in err and "Traceback" not in err


def test_gait_learn_prints_each_trial_and_writes_json(tmp_path, capsys) -> None:
    out = tmp_path / "attempt.json"
    argv = ["gait", "learn", "--seed", "3", "--max-trials", "2", "--time-limit-s", "3", "--json", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert text.count("trial ") == 2 and "seed 3:" in text
    assert json.loads(out.read_text())["seed"] == 3


def test_gait_learn_starts_from_another_runs_best_and_names_its_learner(tmp_path, capsys) -> None:
    first = tmp_path / "nominal.json"
    base = ["gait", "learn", "--seed", "3", "--max-trials", "1", "--time-limit-s", "3"]
    assert main([*base, "--json", str(first)]) == 0
    learned = json.loads(first.read_text())["best_params"]
    then = tmp_path / "perturbed.json"
    argv = [*base, "--mass-scale", "1.2", "--init-from", str(first), "--optimizer", "random", "--json", str(then)]
    assert main(argv) == 0
    record = json.loads(then.read_text())
    assert record["best_params"] == learned, "its one trial ran the transferred parameters"
    capsys.readouterr()


def test_a_bad_init_from_file_is_one_line_naming_it(tmp_path, capsys) -> None:
    base = ["gait", "learn", "--max-trials", "1", "--init-from"]
    cases = {
        "not-a-run.json": ({"hello": 1}, "is neither a gait experiment JSON nor"),
        "nan.json": ({"best_params": {"a": "x"}, "seed": 0}, "best_params.a: expected a finite number"),
        "other.json": ({"best_params": {"a": 1.0}, "seed": 0}, "lacks 7 free parameter(s)"),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / name
        path.write_text(json.dumps(content))
        assert main([*base, str(path)]) == 2
        err = capsys.readouterr().err
        assert str(path) in err and message in err and "Traceback" not in err, err


def test_an_infeasible_plan_names_the_conflicting_constraints_and_their_lines(tmp_path, capsys) -> None:
    from planlearn.gait.experiment import DEFAULT_DOMAIN

    text = DEFAULT_DOMAIN.read_text()
    swing = "  add:    theta(Hip.x, x) > theta(Hip.x, y) and"
    assert swing in text
    # a swing hip above 0.5 cannot be levelled by PlaceLeg: hip(x) + hip(y) = knee = 0.5 with hip(y) > 0
    bad = tmp_path / "unsat.domain"
    bad.write_text(text.replace(swing, "  add:    theta(Hip.x, x) > 0.6 and theta(Hip.x, x) > theta(Hip.x, y) and"))
    line = next(i for i, row in enumerate(bad.read_text().splitlines(), 1) if "> 0.6 and" in row)
    assert main(["gait", "plan", "--domain", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "infeasible" in err and f"added by 3:LiftFwd(Right,Left) (line {line})" in err
    assert "theta(Hip.x, Right) > 0.6" in err and "PlaceLeg" in err


def test_check_gl_reports_each_headless_back_end(capsys) -> None:
    assert main(["check-gl"]) == 0
    out = capsys.readouterr().out
    assert "MUJOCO_GL=egl: " in out and "MUJOCO_GL=osmesa: " in out and "this process: " in out
    assert "works" in out or "apt-get install" in out


def test_bad_video_options_are_one_line_errors(tmp_path, capsys) -> None:
    for bad in (["--video-size", "640"], ["--video-size", "641x480"]):
        assert main(["gait", "video", "--out", str(tmp_path / "x.mp4"), *bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith("planlearn: error: ") and re.search(r"video-size|even", err) and err.count("\n") == 1
