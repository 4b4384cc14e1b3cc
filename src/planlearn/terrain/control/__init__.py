"""Driving the rover: the A* instructor (``instructor``), the one registry of controllers and the closed-loop run
(``policies``), evaluation on unseen fields (``evaluate``) and the difficulty calibration (``calibration``)."""

from planlearn.terrain.control.evaluate import evaluate, format_table
from planlearn.terrain.control.instructor import Instructor, InstructorConfig, InstructorResult
from planlearn.terrain.control.policies import (
    CONTROLLERS,
    NoPathError,
    PolicyOptions,
    TreePolicy,
    drive,
    drive_run,
    make_controller,
)

__all__ = [
    "CONTROLLERS",
    "Instructor",
    "InstructorConfig",
    "InstructorResult",
    "NoPathError",
    "PolicyOptions",
    "TreePolicy",
    "drive",
    "drive_run",
    "evaluate",
    "format_table",
    "make_controller",
]
