"""The MuJoCo layer both robots use: loading, stepping, named access, snapshots, failure detection, and
off-screen rendering with the one GL back-end choice (:mod:`planlearn.sim.render`)."""

from planlearn.sim.model import compose_scene, load_model, model_from_string, require_names
from planlearn.sim.simulation import Sim, Snapshot, step_clean

__all__ = [
    "Sim",
    "Snapshot",
    "compose_scene",
    "load_model",
    "model_from_string",
    "require_names",
    "step_clean",
]
