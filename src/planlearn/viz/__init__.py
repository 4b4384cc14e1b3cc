"""Seeing what happened: videos (``video``, ``filming``; the renderer is :mod:`planlearn.sim.render`), figures
(``gait_plots``, ``terrain_plots``, ``region_plot``, ``tree_plots``; headless PNGs, one look from ``style``) and the run
report (``report``).
``docs/seeing.md`` is the user's guide. The names load on first use (matplotlib only when a figure is drawn).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.viz.filming import record_gait_trial
    from planlearn.viz.gait_plots import plot_learning_curves, plot_trials_histogram, write_experiment_plots
    from planlearn.viz.region_plot import plot_region_layout
    from planlearn.viz.report import write_report
    from planlearn.viz.terrain_film import record_terrain_run
    from planlearn.viz.terrain_plots import (
        plot_evaluation,
        plot_evaluation_summary,
        plot_height_map,
        trace_paths,
    )
    from planlearn.viz.tree_plots import plot_tree, write_tree_plot
    from planlearn.viz.video import BIPED_CAMERA, ROVER_CAMERA, VideoConfig, VideoInfo, VideoRecorder

_EXPORTS = {
    "record_gait_trial": "planlearn.viz.filming",
    "record_terrain_run": "planlearn.viz.terrain_film",
    "plot_learning_curves": "planlearn.viz.gait_plots",
    "plot_trials_histogram": "planlearn.viz.gait_plots",
    "write_experiment_plots": "planlearn.viz.gait_plots",
    "plot_region_layout": "planlearn.viz.region_plot",
    "write_report": "planlearn.viz.report",
    "plot_evaluation_summary": "planlearn.viz.terrain_plots",
    "plot_height_map": "planlearn.viz.terrain_plots",
    "trace_paths": "planlearn.viz.terrain_plots",
    "plot_evaluation": "planlearn.viz.terrain_plots",
    "plot_tree": "planlearn.viz.tree_plots",
    "write_tree_plot": "planlearn.viz.tree_plots",
    "BIPED_CAMERA": "planlearn.viz.video",
    "ROVER_CAMERA": "planlearn.viz.video",
    "VideoConfig": "planlearn.viz.video",
    "VideoInfo": "planlearn.viz.video",
    "VideoRecorder": "planlearn.viz.video",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)
__all__ = [
    "BIPED_CAMERA",
    "ROVER_CAMERA",
    "VideoConfig",
    "VideoInfo",
    "VideoRecorder",
    "plot_evaluation",
    "plot_evaluation_summary",
    "plot_height_map",
    "plot_learning_curves",
    "plot_region_layout",
    "plot_tree",
    "plot_trials_histogram",
    "record_gait_trial",
    "record_terrain_run",
    "trace_paths",
    "write_experiment_plots",
    "write_report",
    "write_tree_plot",
]
