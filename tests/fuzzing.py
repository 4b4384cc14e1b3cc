"""Hypothesis settings every fuzz test shares (``pythonpath = ["tests"]`` in pyproject makes this importable).

Each test states how many examples it runs by default — a few hundred, seconds each, so ``make test`` stays quick —
and ``PLANLEARN_FUZZ_EXAMPLES=N`` runs every one of them N times instead, for a long hunt. No example database is
written into the tree (``database=None``): a failure prints its example, and the same seed reproduces it.
"""

from __future__ import annotations

import os
from typing import Any

from hypothesis import HealthCheck, settings

FUZZ_EXAMPLES = int(os.environ.get("PLANLEARN_FUZZ_EXAMPLES") or 0)


def examples(default: int) -> int:
    """How many examples a test runs: its ``default``, or ``PLANLEARN_FUZZ_EXAMPLES`` when that is set."""
    return FUZZ_EXAMPLES or default


def fuzz(default: int) -> Any:
    """The settings decorator of a fuzz test that runs ``default`` examples unless told otherwise."""
    return settings(
        max_examples=examples(default),
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
