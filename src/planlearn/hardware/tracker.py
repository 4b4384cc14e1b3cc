"""Where a trial's distance comes from on the robot, and the operator's pause between trials.

A :class:`Tracker` turns the plan controller's account of a trial (how it ended on the robot: a fall the foot pads
saw, the time limit, or the target when a live tracker measures the distance as it goes) into the trial's outcome:

- :class:`OperatorTracker` (the default on a real port) asks the operator: "distance walked in cm, or f for a
  fall", re-asking with one line on anything else;
- :class:`LiveTracker` takes a :class:`CameraTracker`'s live distance, wired into the robot as its ``progress()`` so
  that the controller ends a trial at the target as in the simulator; with ``port = "emulated"`` the emulated bus is
  the camera (its biped's distance, :meth:`~planlearn.hardware.emulator.EmulatedBus.progress`).

:class:`OperatorPause` is the pause between trials: "reset the robot, Enter to go on".
"""

from __future__ import annotations

import math
from typing import Protocol, TextIO

from planlearn.errors import PlanlearnError
from planlearn.gait.learning.hillclimb import TrialOutcome

PROMPT = "distance walked in cm, or f for a fall"
PAUSE_PROMPT = "reset the robot, Enter to go on"
MAX_DISTANCE_CM = 1000.0  # a tethered robot does not walk 10 m in a trial: more is a typo


class OperatorGone(PlanlearnError):
    """The operator's input ended (end of file) while a question was open."""


class Tracker(Protocol):
    """A trial's distance: ``measure`` gives the outcome of trial ``index`` from the controller's ``run``."""

    @property
    def name(self) -> str:
        """What measured the distances, as the run's settings record it ("operator", "camera")."""
        ...

    def measure(self, index: int, run: TrialOutcome, target_m: float) -> TrialOutcome:
        """The outcome of one trial on the robot.

        Args:
            index: the trial's number (from 1).
            run: how the plan controller ended it: a fall the foot pads saw, the time limit, or the target.
            target_m: the distance that makes the trial a success (metres).

        Returns:
            The trial's outcome: the distance walked and whether it reached the target.
        """
        ...


class CameraTracker(Protocol):
    """A live distance source (a camera tracking a marker on the robot): metres walked along the walking
    direction, from any fixed origin (the robot takes each trial's start as its zero)."""

    def progress(self) -> float:
        """The marker's distance along the walking direction now.

        Returns:
            The distance (metres, from the source's own origin).
        """
        ...


class LiveTracker:
    """The distance as a [`CameraTracker`][] measured it while the trial ran: the controller's outcome as it is
    (the camera is the robot's ``progress()``: ``open_robot(..., live_progress=camera.progress)``, or the emulated
    bus's own).

    Args:
        camera: the distance source, kept for the record (the robot reads it); None: the emulated bus's.
    """

    name = "camera"

    def __init__(self, camera: CameraTracker | None = None) -> None:
        self.camera = camera

    def measure(self, index: int, run: TrialOutcome, target_m: float) -> TrialOutcome:
        """The controller's outcome as it is: the live distance already ended the trial.

        Args:
            index: the trial's number (from 1).
            run: the plan controller's outcome.
            target_m: the target distance (metres; the controller applied it).

        Returns:
            ``run``.
        """
        return run


def parse_answer(text: str) -> tuple[float, bool] | str:
    """The operator's answer as (metres walked, fell), or why it is not one: ``23.5`` (cm walked), ``f`` (a fall,
    nothing counted) or ``f 12`` (a fall after walking 12 cm)."""
    words = text.strip().lower().split()
    fell = bool(words) and words[0] == "f"
    number = words[1:] if fell else words
    if fell and not number:
        return 0.0, True
    if len(number) != 1:
        return f"{text.strip()!r} is not an answer: type the centimetres walked (e.g. 23.5), or f for a fall"
    try:
        cm = float(number[0].removesuffix("cm"))
    except ValueError:
        return f"{number[0]!r} is not a distance: type the centimetres walked (e.g. 23.5), or f for a fall"
    if not math.isfinite(cm) or not 0 <= cm <= MAX_DISTANCE_CM:
        return f"{number[0]} cm: expected a distance from 0 to {MAX_DISTANCE_CM:g} cm"
    return cm / 100.0, fell


def operator_outcome(metres: float, fell: bool, run: TrialOutcome, target_m: float) -> TrialOutcome:
    """The trial as the operator saw it: a success at the target unless it fell; else a fall, or how the
    controller ended it (the time limit)."""
    success = not fell and metres >= target_m
    reason = "target" if success else "fall" if fell else run.reason
    return TrialOutcome(metres, success, reason, run.sim_time_s)


class OperatorTracker:
    """The operator measures each trial: one question on ``output``, answers read from ``input`` (a terminal, or
    a StringIO in a test); a bad answer gets one line saying why and the question again.

    Args:
        input: where the answers are read (the terminal).
        output: where the questions are written.
    """

    name = "operator"

    def __init__(self, input: TextIO, output: TextIO) -> None:
        self.input, self.output = input, output

    def measure(self, index: int, run: TrialOutcome, target_m: float) -> TrialOutcome:
        """Ask the operator the distance walked (``23.5`` cm, ``f`` for a fall, ``f 12`` for a fall after 12 cm).

        Args:
            index: the trial's number (from 1).
            run: how the controller ended it (shown in the question).
            target_m: the distance that makes the trial a success (metres).

        Returns:
            A success at the target unless it fell; else a fall, or how the controller ended it.

        Raises:
            OperatorGone: the input ended before an answer.
        """
        seen = "the foot pads saw a fall" if run.reason == "fall" else run.reason
        question = f"trial {index} ended after {run.sim_time_s:.1f} s ({seen}): {PROMPT}: "
        while True:
            answer = ask(self.input, self.output, question)
            parsed = parse_answer(answer)
            if not isinstance(parsed, str):
                return operator_outcome(*parsed, run, target_m)
            print(parsed, file=self.output, flush=True)


class OperatorPause:
    """Before each trial after the first: wait for the operator to stand the robot up again (Enter)."""

    def __init__(self, input: TextIO, output: TextIO) -> None:
        self.input, self.output = input, output

    def __call__(self, index: int) -> None:
        ask(self.input, self.output, f"before trial {index}: {PAUSE_PROMPT} ")


def ask(input: TextIO, output: TextIO, question: str) -> str:
    """One line of the operator's answer to ``question``; the input's end is :class:`OperatorGone`."""
    output.write(question)
    output.flush()
    line = input.readline()
    if not line:
        print(file=output, flush=True)
        raise OperatorGone("no answer from the operator (the input ended)")
    return line.rstrip("\n")
