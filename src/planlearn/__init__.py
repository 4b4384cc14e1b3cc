"""planlearn: robot learning constrained by planning and reasoning.

The two systems of Sammut, Sheh & Yik, in MuJoCo, behind one front door:

* **Terrain** (paper §2): a skid-steer rover on NIST-style step fields. [`fields`][] makes fields,
  [`load_tree`][] loads the shipped tree (or yours), and controllers drive on them: [`TreeController`][],
  [`InstructorController`][], [`EnvisageController`][], [`AlwaysForward`][], [`RandomController`][], or
  any object obeying the [`Controller`][] protocol (it reads the [`Rover`][]'s sensors). [`evaluate`][]
  returns an [`Evaluation`][] (``table()``, ``save()``, ``summary()``); [`plot_evaluation`][] draws it and
  [`record_terrain_run`][] films a run.
* **Gait** (paper §3–6): [`load_robot`][] (``"cycloid"``, ``"quadruped"``, your description file, or a real
  robot's hardware robot file), [`learn`][] one attempt (an [`Attempt`][]) in the simulator or on the robot,
  [`experiment`][] of many (an [`Experiment`][]), [`compare`][] learners and search spaces (a [`Comparison`][]).

Every result is a frozen dataclass with ``table()``, ``to_json()``/``from_json()`` and ``save()``/``load()``.
Everything loads on first use, so ``import planlearn`` is quick. The Gymnasium environments are
[`planlearn.envs`][planlearn.envs] (importing it registers ``planlearn/StepField-v0`` and
``planlearn/BipedWalk-v0``; in a worker that imports nothing, ``gym.make("planlearn.envs:planlearn/StepField-v0")``
imports it itself).

Examples:
    >>> import planlearn as pl
    >>> [f.field_id for f in pl.fields(2, pattern="rubble")]
    ['rubble-s0', 'rubble-s1']
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face
from planlearn._version import __version__

if TYPE_CHECKING:
    from planlearn.gait.learning.api import Attempt, Comparison, Experiment, compare, experiment
    from planlearn.hardware.api import learn, load_robot
    from planlearn.terrain.control.controllers import (
        AlwaysForward,
        Controller,
        ControllerBase,
        EnvisageController,
        InstructorController,
        RandomController,
        TreeController,
    )
    from planlearn.terrain.control.envisage import EnvisageConfig
    from planlearn.terrain.control.evaluate import evaluate
    from planlearn.terrain.control.evaluation import Evaluation
    from planlearn.terrain.control.instructor import InstructorConfig
    from planlearn.terrain.learning.pretrained import load_tree
    from planlearn.terrain.world.physics import WorldPhysics
    from planlearn.terrain.world.rover import Rover
    from planlearn.terrain.world.sources import fields, hand_made_sources
    from planlearn.viz.terrain_film import record_terrain_run
    from planlearn.viz.terrain_plots import plot_evaluation


_EXPORTS = {
    # terrain: fields, the tree, controllers, evaluation
    "fields": "planlearn.terrain.world.sources",
    "hand_made_sources": "planlearn.terrain.world.sources",
    "load_tree": "planlearn.terrain.learning.pretrained",
    "Controller": "planlearn.terrain.control.controllers",
    "ControllerBase": "planlearn.terrain.control.controllers",
    "TreeController": "planlearn.terrain.control.controllers",
    "InstructorController": "planlearn.terrain.control.controllers",
    "EnvisageController": "planlearn.terrain.control.controllers",
    "AlwaysForward": "planlearn.terrain.control.controllers",
    "RandomController": "planlearn.terrain.control.controllers",
    "InstructorConfig": "planlearn.terrain.control.instructor",
    "EnvisageConfig": "planlearn.terrain.control.envisage",
    "WorldPhysics": "planlearn.terrain.world.physics",
    "Rover": "planlearn.terrain.world.rover",
    "evaluate": "planlearn.terrain.control.evaluate",
    "Evaluation": "planlearn.terrain.control.evaluation",
    "plot_evaluation": "planlearn.viz.terrain_plots",
    "record_terrain_run": "planlearn.viz.terrain_film",
    # gait: robots, one attempt, the experiment, the learners compared
    "load_robot": "planlearn.hardware.api",  # a simulated robot's description, or a real robot's file
    "learn": "planlearn.hardware.api",
    "experiment": "planlearn.gait.learning.api",
    "compare": "planlearn.gait.learning.api",
    "Attempt": "planlearn.gait.learning.api",
    "Experiment": "planlearn.gait.learning.api",
    "Comparison": "planlearn.gait.learning.api",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)

__all__ = [
    "AlwaysForward",
    "Attempt",
    "Comparison",
    "Controller",
    "ControllerBase",
    "EnvisageConfig",
    "EnvisageController",
    "Evaluation",
    "Experiment",
    "InstructorConfig",
    "InstructorController",
    "RandomController",
    "Rover",
    "TreeController",
    "WorldPhysics",
    "__version__",
    "compare",
    "evaluate",
    "experiment",
    "fields",
    "hand_made_sources",
    "learn",
    "load_robot",
    "load_tree",
    "plot_evaluation",
    "record_terrain_run",
]
