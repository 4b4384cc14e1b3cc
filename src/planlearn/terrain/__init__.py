"""System 1 of the paper (§2): a rover crossing NIST-style step fields, an A* instructor, cloned situation-action
rules. Four rooms, each importing only the ones before it:

* [`world`][] — step fields and their topographies, the MuJoCo scene, the rover and its
  eight actions, its sensors, and where a field comes from;
* [`learning`][] — Figure 2's features, sensing along a drive, examples CSVs, trees (JSON,
  rules), the learners and cross-validation;
* [`control`][] — the A* instructor, the controller registry and the run loop, closed-loop
  evaluation, difficulty calibration;
* [`cloning`][] — the instructor's paths into examples (resumable), DAgger, the whole
  experiment.

This package's face is the world: what every user of the rest starts from.
"""

from planlearn.terrain.world import (
    ACTION_NAMES,
    PATTERNS,
    FieldConfig,
    FieldSource,
    Outcome,
    Rover,
    RoverConfig,
    Status,
    StepField,
    generate,
    read_csv,
    sources_from_files,
    sources_from_seeds,
    write_csv,
)

__all__ = [
    "ACTION_NAMES",
    "PATTERNS",
    "FieldConfig",
    "FieldSource",
    "Outcome",
    "Rover",
    "RoverConfig",
    "Status",
    "StepField",
    "generate",
    "read_csv",
    "sources_from_files",
    "sources_from_seeds",
    "write_csv",
]
