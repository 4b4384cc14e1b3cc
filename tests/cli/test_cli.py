"""The command line: plan printing, clean errors, a learning attempt."""

from __future__ import annotations

import json
import re

import pytest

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
    saved = json.loads(out.read_text())
    assert saved["seed"] == 3 and saved["format"] == "planlearn.gait.attempt/1" and saved["learner"] == "tpe-centred"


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
    record = {"seed": 0, "success": False, "trials": 1, "best_distance_m": 0.1, "distances_m": [0.1],
              "mass_scale": 1.0, "friction_scale": 1.0, "wall_time_s": 1.0}  # fmt: skip
    cases = {
        "not-a-run.json": ({"hello": 1}, "is neither a gait experiment JSON nor"),
        "text.json": ({"best_params": {"a": "x"}, "seed": 0}, 'is not a readable gait result: missing "success"'),
        "nan.json": ({**record, "best_params": {"a": float("nan")}}, "best_params.a: expected a finite number"),
        "other.json": ({**record, "best_params": {"a": 1.0}}, "lacks 7 free parameter(s)"),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / name
        path.write_text(json.dumps(content))
        assert main([*base, str(path)]) == 2
        err = capsys.readouterr().err
        assert str(path) in err and message in err and "Traceback" not in err, err


def test_an_infeasible_plan_names_the_conflicting_constraints_and_their_lines(tmp_path, capsys) -> None:
    from planlearn.gait.language.domain import DEFAULT_DOMAIN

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


def test_an_unknown_robot_is_refused_before_any_work(capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["gait", "plan", "--robot", "hexapod"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "argument --robot: 'hexapod' is neither a robot (cycloid, quadruped) nor a robot description file" in err


def test_a_bad_robot_description_is_one_line_naming_the_file_and_key(tmp_path, capsys) -> None:
    from planlearn.gait.robots.registry import MODELS

    bad = tmp_path / "robot.toml"
    text = (MODELS / "quadruped.toml").read_text().replace("height_m = 0.06", "height_m = -1")
    for name in ("quadruped_scene.xml", "quadruped.xml", "../../language/domains/crawl.domain"):  # the files beside it
        text = text.replace(f'"{name}"', f'"{(MODELS / name).resolve()}"')
    bad.write_text(text)
    assert main(["gait", "plan", "--robot", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"planlearn: error: {bad}: fall.height_m: expected a number in [0, 10], got -1")
    assert err.count("\n") == 1 and "Traceback" not in err


def test_a_robots_plan_with_no_loop_is_one_line(tmp_path, capsys) -> None:
    # on the quadruped, a knee that can go up but never down again: no state repeats, so no loop
    domain = tmp_path / "up.domain"
    domain.write_text(
        "domain up\ntype Leg = {HL, FL, HR, FR}\nquantity theta(Knee.x, Leg) rad in [0, 2.2]\n"
        "sensor Force(Leg) N in [0, 12]\ninitial: theta(Knee.x, HL) = 0.8\n"
        "action Up(x) forward\n  where x in Leg, x = HL\n  pre: theta(Knee.x, x) <= 1\n"
        "  add: theta(Knee.x, x) > 1\n  implementation:\n    set theta(Knee.x, x)\n"
    )
    assert main(["gait", "plan", "--robot", "quadruped", "--domain", str(domain)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"planlearn: error: {domain}: no loop containing a forward action within depth 24 (none")
    assert err.count("\n") == 1 and "Traceback" not in err
