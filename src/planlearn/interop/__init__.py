"""Interop with the tools robotics researchers already use (docs/interop.md).

- ``arff``: training examples as Weka's ARFF.
- ``ply``: a small PLY point-cloud reader/writer (ASCII and binary, numpy only).
- ``heightmap``: step fields from and to greyscale height-map PNGs.
- ``pointcloud``: a step field reconstructed from a point cloud (a range scan), and how well it matches.
- ``scan``: the simulated range imager driven around a field, as a point cloud (the reconstruction's test bed).
- ``mjcf``: standalone MJCF directories of the scenes, for MuJoCo's own viewer.

The command line for them is :mod:`planlearn.cli.interop`. The names load on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.interop.arff import write_arff
    from planlearn.interop.heightmap import HeightMapConfig, read_heightmap, write_heightmap
    from planlearn.interop.mjcf import export_biped_scene, export_terrain_scene
    from planlearn.interop.ply import PointCloud, read_ply, write_ply
    from planlearn.interop.pointcloud import PostGrid, ReconstructConfig, compare, reconstruct
    from planlearn.interop.scan import ScanConfig, ring_poses, scan, scan_field

_EXPORTS = {
    "write_arff": "planlearn.interop.arff",
    "HeightMapConfig": "planlearn.interop.heightmap",
    "read_heightmap": "planlearn.interop.heightmap",
    "write_heightmap": "planlearn.interop.heightmap",
    "export_biped_scene": "planlearn.interop.mjcf",
    "export_terrain_scene": "planlearn.interop.mjcf",
    "PointCloud": "planlearn.interop.ply",
    "read_ply": "planlearn.interop.ply",
    "write_ply": "planlearn.interop.ply",
    "PostGrid": "planlearn.interop.pointcloud",
    "ReconstructConfig": "planlearn.interop.pointcloud",
    "compare": "planlearn.interop.pointcloud",
    "reconstruct": "planlearn.interop.pointcloud",
    "ScanConfig": "planlearn.interop.scan",
    "ring_poses": "planlearn.interop.scan",
    "scan": "planlearn.interop.scan",
    "scan_field": "planlearn.interop.scan",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)
__all__ = [
    "HeightMapConfig",
    "PointCloud",
    "PostGrid",
    "ReconstructConfig",
    "ScanConfig",
    "compare",
    "export_biped_scene",
    "export_terrain_scene",
    "read_heightmap",
    "read_ply",
    "reconstruct",
    "ring_poses",
    "scan",
    "scan_field",
    "write_arff",
    "write_heightmap",
    "write_ply",
]
