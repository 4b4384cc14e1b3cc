"""The benchmark command line: ``python -m planlearn.bench [--only a,b] [--out F.md] [--list]``.

Each section is printed with its wall time as it finishes; ``--out`` writes the Markdown document (atomically).
``--drive merged|per-post`` runs only the fixed drive of the scene benchmark, for an instruction count that load
cannot disturb: ``valgrind --tool=callgrind --toggle-collect=mj_step python -m planlearn.bench --drive merged``.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Sequence
from pathlib import Path

import mujoco

from planlearn.bench.registry import SECTIONS, BenchSettings
from planlearn.bench.terrain_scene import drive_once
from planlearn.cli.argtypes import output_dir, output_file, whole, workers
from planlearn.io import atomic_write_text
from planlearn.terrain.world.stepfield import DEFAULT_LIMITS, FieldConfig

# --drive's rubble field is pallets of FieldConfig's rows: as many as the field limits' rows hold
_PALLETS = whole(1, DEFAULT_LIMITS.max_rows // FieldConfig().rows_per_pallet)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m planlearn.bench", description=__doc__.splitlines()[0])
    p.add_argument("--only", default=",".join(SECTIONS), help=f"comma-separated of {', '.join(SECTIONS)}")
    p.add_argument("--out", default=None, type=output_file, help="write the Markdown here (default: print it)")
    p.add_argument("--list", action="store_true", help="print the section names and stop")
    p.add_argument(
        "--runs-dir", default="runs", type=output_dir, help="where long sections keep their resumable work directories"
    )
    p.add_argument("--workers", type=workers, default=2, help="processes of the sections that fan out")
    p.add_argument("--drive", choices=("merged", "per-post"), help="only run the scene benchmark's fixed drive")
    p.add_argument("--pallets", type=_PALLETS, default=1, help="with --drive: pallets of the rubble field")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.list:
        print("\n".join(SECTIONS))
        return 0
    if args.drive:
        drive_once(args.drive == "merged", args.pallets)
        return 0
    names = args.only.split(",")
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        parser.error(f"unknown section(s) {', '.join(unknown)}; known: {', '.join(SECTIONS)}")
    settings = BenchSettings(Path(args.runs_dir), args.workers)
    parts = [
        "# Benchmarks\n",
        f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()},"
        f" MuJoCo {mujoco.__version__}. Produced by `make bench` (= `.venv/bin/python -m planlearn.bench"
        " --out docs/notes/benchmarks.md`); each section names the command that reproduces it.\n",
    ]
    for name in names:
        t0 = time.perf_counter()
        parts.append(SECTIONS[name](settings))
        print(parts[-1] if args.out is None else "", f"[{name}: {time.perf_counter() - t0:.0f} s]", flush=True)
    if args.out:
        atomic_write_text(Path(args.out), "\n".join(parts))
    return 0
