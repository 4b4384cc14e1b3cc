"""Timing helpers for benchmarks: the least-disturbed of repeated runs on a shared, noisy machine."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_of(fn: Callable[[], object], repeats: int, clock: Callable[[], float] = time.perf_counter) -> float:
    """The shortest wall time of ``repeats`` calls (other load only ever adds time); ``clock`` reads the time."""
    times = []
    for _ in range(repeats):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return min(times)
