"""The command line, and all of its argparse: ``planlearn`` (:mod:`planlearn.cli.main`) and the benchmark runner
(:mod:`planlearn.cli.bench`). The libraries below take configs, never parsed arguments."""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.cli.main import build_parser, main

_EXPORTS = {"build_parser": "planlearn.cli.main", "main": "planlearn.cli.main"}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)
__all__ = ["build_parser", "main"]
