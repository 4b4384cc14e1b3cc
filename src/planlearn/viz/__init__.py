"""Seeing what happened: videos, figures (matplotlib, headless PNG) and the run report.

* ``video``: MuJoCo off-screen rendering with a camera that follows the robot; ``record_gait_trial``,
  ``record_terrain_run``, the GL back-end check and the frames/s benchmark (``writer``: the mp4/gif encoder).
* ``gait_plots``: learning curves and the trials-needed histogram.
* ``terrain_plots``: height map with the controllers' paths, the evaluation summary, the region layout.
* ``tree_plots``: the learned tree.
* ``report``: ``planlearn report RUN_DIR``, one self-contained HTML page.
* ``commands``: the command-line options and handlers ``planlearn.cli`` wires in.

``docs/seeing.md`` is the user's guide.
"""
