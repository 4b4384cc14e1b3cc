"""Lazy package faces: a package's public names, each imported from its module on first use.

A face that imported every module eagerly would make importing any one module of the package
(``planlearn.gait.robots.robot``
for an environment, ``planlearn.viz.video`` for a film) load all of it — the planner's solvers, matplotlib — and
``planlearn --help`` would pay seconds for it. The table of names is explicit; nothing is discovered.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_face(package: str, exports: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for the package ``package`` whose name ``n`` lives in module ``exports[n]``."""

    def __getattr__(name: str) -> Any:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(exports[name]), name)
        setattr(sys.modules[package], name, value)  # later look-ups are plain attribute reads
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(exports))

    return __getattr__, __dir__
