"""Standalone MJCF directories of planlearn's scenes, for MuJoCo's own viewer and other MuJoCo tools.

``python -m mujoco.viewer --mjcf DIR/scene.xml`` opens what these write. The terrain scene (a generated step
field) already has ``planlearn.terrain.world.scene.export_scene``; this adds the biped's arena.

Without a config the biped's hand-written scene is copied as it is (``scene.xml`` including ``biped.xml``,
Menagerie layout, comments kept). ``Biped`` applies its ``BipedConfig`` (servo gain and torque — the default
gain 36.63 N·m/rad differs slightly from the MJCF's 36.6 —, mass and friction scales, joint properties, time
step) to the compiled model at run time, not in the files; so with a config the export builds the robot
through ``Biped`` itself (the one place that knows how) and writes that model back into MJCF with
``MjSpec.copy_back``: one flattened ``scene.xml`` that is the model the experiment ran, to the 6 significant
digits MuJoCo's XML writer prints (so a replay in another tool is close, not bit-exact).
"""

from __future__ import annotations

from pathlib import Path

import mujoco

from planlearn.gait.robots.robot import SCENE_XML, BipedConfig
from planlearn.io import atomic_write_text
from planlearn.terrain.world.scene import SceneConfig, export_scene
from planlearn.terrain.world.stepfield import StepField

BIPED_FILES = ("scene.xml", "biped.xml")  # the scene <include>s the robot by this relative name


def export_biped_scene(directory: str | Path, config: BipedConfig | None = None) -> Path:
    """Write the biped's scene into ``directory``; returns the ``scene.xml`` to open."""
    directory = Path(directory)
    out = directory / "scene.xml"
    if config is None:
        models = Path(SCENE_XML).parent
        for name in BIPED_FILES:
            atomic_write_text(directory / name, (models / name).read_text(encoding="utf-8"))
        return out
    from planlearn.gait.robots.robot import Biped

    biped = Biped(config)
    spec = mujoco.MjSpec.from_file(config.scene_path)
    spec.compile()  # copy_back needs the spec's own compiled model to map elements; then it takes biped's values
    spec.copy_back(biped.model)
    atomic_write_text(out, spec.to_xml())
    return out


def export_terrain_scene(field: StepField, directory: str | Path, config: SceneConfig | None = None) -> Path:
    """The step field's scene with the rover (``scene.xml`` + ``rover.xml``); see ``terrain.scene.export_scene``."""
    return export_scene(field, directory, config or SceneConfig())
