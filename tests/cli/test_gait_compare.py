"""``planlearn gait compare``: options, the table, the file and the figure, one-line errors (a stand-in trial)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fake_gait import NO_PROBLEM, fake_setup
from planlearn.cli.main import main


@pytest.fixture
def no_physics(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("planlearn.gait.learning.compare.trial_setup", fake_setup)
    monkeypatch.setattr("planlearn.gait.learning.problem.problem", lambda config, limit=None: NO_PROBLEM)  # no plan


def test_compare_prints_the_table_and_writes_the_file_and_figure(no_physics, tmp_path: Path, capsys) -> None:
    out = tmp_path / "out.json"
    argv = ["gait", "compare", "--optimizers", "random", "hill-climb", "--spaces", "box", "--attempts", "2",
            "--seed", "3", "--max-trials", "20", "--workers", "1", "--json", str(out)]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "| random | box | 3 |" in text and "| hill-climb | box | 3 |" in text and "failures at 20" in text
    assert "attempt i on seed 3+i in every cell" in text
    saved = json.loads(out.read_text())
    assert list(saved["cells"]) == ["hill-climb/box", "random/box"]
    assert [r["seed"] for r in saved["cells"]["random/box"]] == [3, 4]
    assert (tmp_path / "out.compare.png").stat().st_size > 1000
    assert "for 4 attempts" in text
    # the same command again resumes (nothing to do); another budget is refused in one line
    assert main(argv) == 0
    assert "for 0 attempts (the others from the file)" in capsys.readouterr().out
    assert main([*argv[:-6], "--max-trials", "21", "--workers", "1", "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("planlearn: error: ") and "hill.max_trials: 20 in the file, 21 now" in err


def test_bad_names_and_missing_packages_are_one_line(no_physics, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    with pytest.raises(SystemExit):
        main(["gait", "compare", "--optimizers", "annealing"])
    assert "invalid choice: 'annealing'" in capsys.readouterr().err
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "torch" else real(n, *a))
    assert main(["gait", "compare", "--optimizers", "gp", "--attempts", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("planlearn: error: the gp optimiser needs torch") and err.count("\n") == 1


def test_the_robot_is_named_and_brings_its_own_domain_target_and_time_limit(no_physics, tmp_path: Path) -> None:
    from planlearn.cli.gait_compare import compare_config
    from planlearn.cli.main import build_parser
    from planlearn.gait.robots.registry import robot_spec

    def config(*extra: str):
        return compare_config(build_parser().parse_args(["gait", "compare", *extra])).gait

    quad, spec = config("--robot", "quadruped"), robot_spec("quadruped")
    assert (quad.robot, quad.domain_path, quad.target_m, quad.time_limit_s) == (
        "quadruped",
        spec.domain,
        spec.target_m,
        spec.time_limit_s,
    )
    assert config("--robot", "quadruped", "--target-m", "0.2").target_m == 0.2
    cycloid = config()  # the default is the paper's robot, as the comparison files of before were made
    assert (cycloid.robot, cycloid.target_m, cycloid.time_limit_s) == ("cycloid", 0.5, 60.0)
    hardware = Path(__file__).resolve().parents[2] / "docs" / "cycloid-emulated.toml"
    assert main(["gait", "compare", "--robot", str(hardware), "--attempts", "1"]) == 2
