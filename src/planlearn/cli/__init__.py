"""The command line, and all of its argparse: ``planlearn`` (:mod:`planlearn.cli.main`) and the benchmark runner
(:mod:`planlearn.cli.bench`). The libraries below take configs, never parsed arguments."""

from planlearn.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
