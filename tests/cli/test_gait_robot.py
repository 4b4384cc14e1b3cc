"""``gait learn --robot FILE``: a hardware robot file (a ``[bus]`` table) learns on the robot, a description file in
the simulator, anything else is one line; the hardware path's state file resumes and is an ``--init-from``."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from planlearn.cli.gait_results import init_params
from planlearn.cli.main import main

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "cycloid-emulated.toml"


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("planlearn: error: ") and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("name = 'x'\n[joints]\nl_knee = 1\n", "joints: expected a non-empty list"),
        ("this is not = = toml\n", "not valid TOML"),
    ],
)
def test_a_robot_file_that_is_neither_is_one_line(tmp_path: Path, capsys, text: str, why: str) -> None:
    bad = tmp_path / "robot.toml"
    bad.write_text(text)
    assert main(["gait", "learn", "--robot", str(bad), "--max-trials", "1"]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "neither a hardware robot file (a [bus] table, docs/hardware.md) nor a robot description" in line
    assert str(bad) in line and why in line


def test_a_bad_hardware_robot_file_is_its_own_line(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "robot.toml"
    bad.write_text(EXAMPLE.read_text().replace("baud_rate = 1000000", "baud_rate = 12"))
    assert main(["gait", "learn", "--robot", str(bad), "--max-trials", "1"]) == 2
    assert "bus.baud_rate" in one_error_line(capsys.readouterr().err)


def test_only_learn_runs_on_a_robot(capsys) -> None:
    assert main(["gait", "experiment", "--robot", str(EXAMPLE), "--attempts", "1"]) == 2
    assert "a hardware robot file; only `gait learn` runs on a robot" in one_error_line(capsys.readouterr().err)


def test_learning_on_the_emulated_bus_with_the_operators_answers(tmp_path: Path, capsys, monkeypatch) -> None:
    """First-order servos (no physics), 0.3 s trials, the operator's answers on stdin; then the same command
    resumes the finished file without the robot, and `--init-from` takes its best."""
    robot = tmp_path / "robot.toml"
    robot.write_text(EXAMPLE.read_text().replace('model = "biped"', 'model = "first-order"'))
    run = tmp_path / "run.json"
    argv = ["gait", "learn", "--robot", str(robot), "--seed", "1", "--max-trials", "2", "--time-limit-s", "0.3",
            "--json", str(run)]  # fmt: skip
    monkeypatch.setattr("sys.stdin", io.StringIO("oops\n10\n60\n"))
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "learning on robot 'cycloid-emulated' (the emulated bus); distances from the operator" in out
    assert "'oops' is not a distance" in out and "seed 1: reached the target after 2 trials" in out
    record = json.loads(run.read_text())
    assert record["distances_m"] == [0.1, 0.6] and record["success"] and record["robot_file"] == "cycloid-emulated"
    monkeypatch.setattr("sys.stdin", io.StringIO(""))  # no question is asked again
    assert main(argv) == 0
    assert "resuming" in capsys.readouterr().out
    assert json.loads(run.read_text())["history"] == record["history"]
    assert dict(init_params(str(run))) == pytest.approx(record["best_params"])
    assert main([*argv[:-1], str(tmp_path / "other.json"), "--no-pause"]) == 2  # stdin is empty: nobody answers
    assert "no answer from the operator" in capsys.readouterr().err
