"""``make demo``: the main job at a small, quick scale, printing its result tables."""

from __future__ import annotations

import time
from pathlib import Path

from planlearn.gait.experiment import PAPER_ROW, GaitConfig, format_table, problem, run_experiment

DEMO_DIR = Path("runs") / "demo"


def run_demo(quick: bool = True) -> int:
    t0 = time.perf_counter()
    config = GaitConfig()
    gait = problem(config)
    plan, constraints = gait.plan, gait.constraints
    print("== Gait (paper §3–6): the planner's looping plan ==")
    print("\n".join(line for line in plan.format().splitlines() if not line.lstrip().startswith("s")))
    print(f"\n{len(constraints.space.lower)} learned parameters; bounds from the constraint solver:")
    space = constraints.space
    for name, lo, hi in zip(space.free, space.lower, space.upper, strict=True):
        print(f"  {name:55s} [{lo:7.3f}, {hi:7.3f}]")
    attempts = 4 if quick else 15
    print(f"\n== Gait: {attempts} learning attempts on the simulated biped (2 processes) ==")
    (DEMO_DIR / "gait.json").unlink(missing_ok=True)  # a demo runs afresh; experiments resume
    out = run_experiment(attempts, seed=0, config=config, workers=2, json_path=DEMO_DIR / "gait.json")
    print(format_table({"planlearn (plan-constrained)": out["summary"], "paper (Cycloid II, §6)": PAPER_ROW}))
    print("\nper attempt:")
    for r in out["attempts"]:
        print(
            f"  seed {r['seed']:3d}  {'success' if r['success'] else 'failure':7s}  trials {r['trials']:4d}"
            f"  best distance {r['best_distance_m']:.3f} m"
        )
    print(f"\nresults in {DEMO_DIR / 'gait.json'}")

    from planlearn.terrain.demo import run_terrain_demo

    print("\n== Terrain (paper §2): A* instructor → decision tree, on step fields the tree has not seen ==")
    print(run_terrain_demo(quick=quick))  # a few fields only: the figures are a smoke test, not the benchmark
    print(f"\ndemo took {time.perf_counter() - t0:.0f} s")
    return 0
