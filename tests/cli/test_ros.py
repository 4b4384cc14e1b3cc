"""``planlearn ros``: a run over DDS writes terrain evaluate's JSON and a bag that replays; bad input is one line."""

from __future__ import annotations

from pathlib import Path

import pytest

from planlearn.cli.main import main


def _error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    code: int | str | None
    try:
        code = main(argv)
    except SystemExit as exited:
        code = exited.code
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


def test_a_lockstep_run_over_dds_in_two_processes_is_the_evaluated_run_recorded_and_replayed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("rclpy", reason="the ROS 2 wheels (planlearn[ros]) are not installed")
    from planlearn.terrain.control.controllers import EnvisageController
    from planlearn.terrain.control.evaluate import evaluate
    from planlearn.terrain.control.evaluation import Evaluation
    from planlearn.terrain.learning.pretrained import load_tree
    from planlearn.terrain.world.sources import fields

    bag, out = tmp_path / "run.mcap", tmp_path / "run.json"
    argv = ["ros", "run", "--count", "1", "--seed", "3201", "--pattern", "rubble", "--controller", "envisage",
            "--bag", str(bag), "--json", str(out)]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "envisage" in printed and "added by the ROS path" in printed
    got = Evaluation.load(out).fields[0].runs["envisage"]
    # the command's envisage is the command line's: the shipped tree as its prior
    expected = evaluate(fields(1, seed=3201, pattern="rubble"), [EnvisageController(prior=load_tree())], workers=1)
    want = expected.fields[0].runs["envisage"]
    assert (got.action_sequence, got.reason, got.path) == (want.action_sequence, want.reason, want.path)
    assert got.number("decisions") == want.number("decisions")  # the controller's own figures came back too
    assert main(["ros", "replay", str(bag)]) == 0
    replayed = capsys.readouterr().out
    assert f"outcome: {got.reason} after {got.actions} action" in replayed
    assert all(f"  {action}" in replayed for action in set(got.action_sequence))


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["ros", "run", "--field", "no-such.csv"], "no-such.csv"),
        (["ros", "drive", "--camera-position-m", "0", "0", "11"], "--camera-position-m: expected a number from -10"),
        (["ros", "sim", "--domain-id", "300"], "--domain-id: expected a whole number from 0 to 232"),
        (["ros", "drive", "--stale-after-s", "0"], "--stale-after-s"),
    ],
)
def test_bad_input_is_one_line(argv: list[str], expected: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert expected in _error(argv, capsys)


def test_replaying_what_is_not_a_bag_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("mcap", reason="mcap (planlearn[ros]) is not installed")
    (tmp_path / "x.mcap").write_text("not a bag")
    assert "x.mcap" in _error(["ros", "replay", str(tmp_path / "x.mcap")], capsys)
