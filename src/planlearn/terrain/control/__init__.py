"""Driving the rover: the A* instructor (``instructor``), controllers as objects and their registry
(``controllers``), the closed-loop run (``policies``), evaluation on unseen fields and its typed result
(``evaluate``, ``evaluation``) and the difficulty calibration (``calibration``)."""

from planlearn.terrain.control.controllers import (
    CONTROLLERS,
    DEFAULT_CONTROLLERS,
    AlwaysForward,
    Controller,
    ControllerBase,
    ControllerSettings,
    EnvisageController,
    InstructorController,
    RandomController,
    TreeController,
    make_controller,
    register_controller,
)
from planlearn.terrain.control.envisage import EnvisageConfig
from planlearn.terrain.control.evaluate import evaluate, run_controller
from planlearn.terrain.control.evaluation import ControllerSummary, Evaluation, FieldResult, Run
from planlearn.terrain.control.instructor import Instructor, InstructorConfig, InstructorResult
from planlearn.terrain.control.policies import NoPathError, OutOfActions, TreePolicy, drive, drive_run

__all__ = [
    "CONTROLLERS",
    "DEFAULT_CONTROLLERS",
    "AlwaysForward",
    "Controller",
    "ControllerBase",
    "ControllerSettings",
    "ControllerSummary",
    "EnvisageConfig",
    "EnvisageController",
    "Evaluation",
    "FieldResult",
    "Instructor",
    "InstructorConfig",
    "InstructorController",
    "InstructorResult",
    "NoPathError",
    "OutOfActions",
    "RandomController",
    "Run",
    "TreeController",
    "TreePolicy",
    "drive",
    "drive_run",
    "evaluate",
    "make_controller",
    "register_controller",
    "run_controller",
]
