"""The operator's distance prompt and the pause between trials, answered from a StringIO."""

from __future__ import annotations

import io

import pytest

from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.hardware.tracker import (
    PAUSE_PROMPT,
    PROMPT,
    LiveTracker,
    OperatorGone,
    OperatorPause,
    OperatorTracker,
)

RAN = TrialOutcome(0.0, False, "time limit", 60.0)  # how the controller ends a trial without a live tracker


def measure(answers: str, run: TrialOutcome = RAN) -> tuple[TrialOutcome, str]:
    out = io.StringIO()
    outcome = OperatorTracker(io.StringIO(answers), out).measure(3, run, 0.5)
    return outcome, out.getvalue()


def test_a_distance_in_cm_is_the_trials_distance() -> None:
    outcome, said = measure("23.5\n")
    assert outcome == TrialOutcome(0.235, False, "time limit", 60.0)
    assert said == f"trial 3 ended after 60.0 s (time limit): {PROMPT}: "


def test_the_target_reached_is_a_success() -> None:
    assert measure("50\n")[0] == TrialOutcome(0.5, True, "target", 60.0)
    assert measure(" 61.2cm \n")[0].success


@pytest.mark.parametrize(("answer", "distance"), [("f", 0.0), ("F", 0.0), ("f 12", 0.12)])
def test_f_is_a_fall(answer: str, distance: float) -> None:
    outcome, _ = measure(answer + "\n")
    assert outcome == TrialOutcome(distance, False, "fall", 60.0)


def test_a_fall_after_the_target_is_no_success() -> None:
    assert measure("f 70\n")[0] == TrialOutcome(0.7, False, "fall", 60.0)


def test_bad_answers_get_one_line_each_and_the_question_again() -> None:
    outcome, said = measure("abc\n\n-3\nnan\n12 13\n5000\n31\n")
    assert outcome.distance_m == pytest.approx(0.31)
    lines = said.split(f"{PROMPT}: ")
    assert len(lines) == 8  # seven questions, the last one answered
    complaints = [line.strip() for line in lines[1:-1]]
    assert all(c.count("\n") == 1 for c in complaints), complaints  # one line, then the question again
    assert "'abc' is not a distance" in complaints[0]
    assert "'' is not an answer" in complaints[1]
    assert "-3 cm: expected a distance from 0 to 1000 cm" in complaints[2]
    assert "nan cm: expected a distance" in complaints[3]
    assert "'12 13' is not an answer" in complaints[4]
    assert "5000 cm" in complaints[5]


def test_the_pads_fall_is_said_in_the_question() -> None:
    _, said = measure("f\n", TrialOutcome(0.0, False, "fall", 4.2))
    assert "trial 3 ended after 4.2 s (the foot pads saw a fall)" in said


def test_the_end_of_input_is_a_clear_error() -> None:
    with pytest.raises(OperatorGone, match="no answer from the operator"):
        measure("abc\n")


def test_the_live_tracker_keeps_the_controllers_outcome() -> None:
    run = TrialOutcome(0.51, True, "target", 41.1)
    assert LiveTracker().measure(1, run, 0.5) is run


def test_the_pause_waits_for_enter() -> None:
    answers, out = io.StringIO("\n"), io.StringIO()
    OperatorPause(answers, out)(4)
    assert out.getvalue() == f"before trial 4: {PAUSE_PROMPT} "
    with pytest.raises(OperatorGone):
        OperatorPause(io.StringIO(""), out)(5)
