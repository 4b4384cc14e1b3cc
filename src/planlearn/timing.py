"""Timing helpers for benchmarks: the least-disturbed of repeated runs on a shared, noisy machine."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence


def best_of(fn: Callable[[], None], repeats: int) -> float:
    """The shortest wall time of ``repeats`` calls (other load only ever adds time)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def run_sections(sections: Mapping[str, Callable[[], str]], argv: Sequence[str] | None, description: str) -> int:
    """The command line of a module of benchmark sections: ``--only a,b`` (unknown names refused) and ``--out F``
    (the Markdown, atomically); each section is printed with its wall time as it finishes."""
    import argparse

    p = argparse.ArgumentParser(description=description)
    p.add_argument("--only", default=",".join(sections), help=f"comma-separated of {', '.join(sections)}")
    p.add_argument("--out", help="also write the Markdown here")
    args = p.parse_args(argv)
    names = args.only.split(",")
    unknown = [n for n in names if n not in sections]
    if unknown:
        p.error(f"unknown section(s) {', '.join(unknown)}; known: {', '.join(sections)}")
    parts = []
    for name in names:
        t0 = time.perf_counter()
        parts.append(sections[name]())
        print(parts[-1], f"\n[{name}: {time.perf_counter() - t0:.0f} s]\n", flush=True)
    if args.out:
        from planlearn.io import atomic_write_text

        atomic_write_text(args.out, "\n".join(parts))
    return 0
