"""Seeing what happened: videos (``video``, ``filming``; the renderer is :mod:`planlearn.sim.render`), figures
(``gait_plots``, ``terrain_plots``, ``region_plot``, ``tree_plots``; headless PNGs) and the run report (``report``).
``docs/seeing.md`` is the user's guide.
"""

from planlearn.viz.filming import record_gait_trial, record_terrain_run
from planlearn.viz.gait_plots import plot_learning_curves, plot_trials_histogram, write_experiment_plots
from planlearn.viz.region_plot import plot_region_layout
from planlearn.viz.report import write_report
from planlearn.viz.terrain_plots import plot_evaluation_summary, plot_height_map, trace_paths, write_evaluation_plots
from planlearn.viz.tree_plots import plot_tree, write_tree_plot
from planlearn.viz.video import BIPED_CAMERA, ROVER_CAMERA, VideoConfig, VideoInfo, VideoRecorder

__all__ = [
    "BIPED_CAMERA",
    "ROVER_CAMERA",
    "VideoConfig",
    "VideoInfo",
    "VideoRecorder",
    "plot_evaluation_summary",
    "plot_height_map",
    "plot_learning_curves",
    "plot_region_layout",
    "plot_tree",
    "plot_trials_histogram",
    "record_gait_trial",
    "record_terrain_run",
    "trace_paths",
    "write_evaluation_plots",
    "write_experiment_plots",
    "write_report",
    "write_tree_plot",
]
