"""The command line, and all of its argparse: ``planlearn`` (:mod:`planlearn.cli.main`: ``main``, ``build_parser``)
and the benchmark runner (:mod:`planlearn.cli.bench`). The libraries below take configs, never parsed arguments.

Nothing is imported here: ``planlearn.cli.main`` is both the module and, were it re-exported, the function, so
callers import from the module itself.
"""
