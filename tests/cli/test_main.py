"""The command's edges: a GL setting MuJoCo would refuse, a reader that goes away, the signals' exit codes."""

from __future__ import annotations

import subprocess
import sys

import pytest

from planlearn.cli.main import gl_setting_problem, main


@pytest.mark.parametrize("value", [None, "", "egl", "OSMesa", " glfw ", "off", "disable", "0"])
def test_the_gl_settings_mujoco_accepts_pass(value: str | None) -> None:
    assert gl_setting_problem(value, "Linux") is None


def test_a_gl_setting_mujoco_would_refuse_is_one_line(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    assert gl_setting_problem("cgl", "Linux") is not None and gl_setting_problem("cgl", "Darwin") is None
    monkeypatch.setenv("MUJOCO_GL", "bogus")
    assert main(["check-gl"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("planlearn: error: MUJOCO_GL=bogus is not a GL back-end") and "\n" not in err, err


def test_a_reader_that_goes_away_ends_the_command_quietly() -> None:
    """``planlearn gait learn | head -1``: the second line meets a closed pipe; no error, the shell's 141."""
    proc = subprocess.Popen([sys.executable, "-m", "planlearn", "gait", "learn", "--seed", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    assert proc.stdout is not None and proc.stdout.readline().startswith("trial    1")
    proc.stdout.close()
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 141 and "error" not in err.lower(), (proc.returncode, err)


BARS = [("gait", "experiment"), ("gait", "compare"), ("terrain", "instruct"), ("terrain", "dagger"),
        ("terrain", "evaluate"), ("terrain", "experiment")]  # fmt: skip


@pytest.mark.parametrize("names", BARS)
def test_every_command_that_draws_progress_bars_takes_quiet(names: tuple[str, str]) -> None:
    from parsers import subcommand

    assert any("--quiet" in a.option_strings for a in subcommand(*names)._actions), names


@pytest.mark.parametrize("option", [["terrain", "generate", "--seed", "1", "--out"], ["gait", "learn", "--json"],
                                    ["terrain", "evaluate", "--count", "1", "--json"], ["report"]])  # fmt: skip
def test_a_file_name_the_system_refuses_is_one_line(option: list[str], tmp_path, capsys) -> None:
    name = str(tmp_path / ("x" * 300 + ".json"))
    assert main([*option, name]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("planlearn: error: ") and "too long" in err and "\n" not in err, err


def test_a_hand_written_number_option_shows_its_range_in_help(capsys) -> None:
    with pytest.raises(SystemExit):
        main(["gait", "experiment", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    shown = "--attempts ATTEMPTS learning attempts (the paper made 15) [whole number from 1 to 10000] (default: 15)"
    assert shown in out


def test_a_number_too_large_for_a_float_is_out_of_range_not_an_overflow() -> None:
    from planlearn.config import Bounds

    assert Bounds(low=1, high=10).problem(10**400, "int")


def test_an_output_option_naming_a_device_is_refused(capsys) -> None:
    with pytest.raises(SystemExit) as info:  # argparse's refusal, before any work
        main(["terrain", "generate", "--seed", "1", "--out", "/dev/null"])
    assert info.value.code == 2
    assert "'/dev/null' is not a regular file (a device or a pipe)" in capsys.readouterr().err
