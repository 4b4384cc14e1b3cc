"""The rover's world: step fields (``stepfield``, ``patterns``), their MuJoCo scene (``scene``), the rover with the
paper's eight one-second actions and its outcomes (``rover``), its range imager and attitude sensor (``sensors``),
and where a field comes from (``sources``)."""

from planlearn.terrain.world.actions import ACTION_NAMES, ACTIONS, Action
from planlearn.terrain.world.outcomes import Outcome, Pose, Status
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.rover import Rover, RoverConfig
from planlearn.terrain.world.scene import SceneConfig, build_model, export_scene
from planlearn.terrain.world.sensors import Attitude, RangeImage, RangeImagerConfig
from planlearn.terrain.world.sources import FieldSource, sources_from_files, sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig, StepField, generate, read_csv, write_csv

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "PATTERNS",
    "Action",
    "Attitude",
    "FieldConfig",
    "FieldSource",
    "Outcome",
    "Pose",
    "RangeImage",
    "RangeImagerConfig",
    "Rover",
    "RoverConfig",
    "SceneConfig",
    "Status",
    "StepField",
    "build_model",
    "export_scene",
    "generate",
    "read_csv",
    "sources_from_files",
    "sources_from_seeds",
    "write_csv",
]
