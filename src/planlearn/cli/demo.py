"""``make demo`` (``planlearn demo``): the main job at a small, quick scale, printing its result tables.

The gait part runs four learning attempts of the paper's experiment with the default learner; the terrain part
instructs on a few training fields, runs a DAgger round and evaluates the tree beside the instructor,
always-forward and random on a few held-out fields, then drives the envisaging rover beside that tree on a few
rubble fields (a couple of minutes on 2 cores). Both start afresh under ``runs/``; the figures are a smoke test,
not the benchmark (``make bench``).
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

from planlearn.terrain.learning.trees import format_rules, load_model

GAIT_DIR = Path("runs") / "demo"
TERRAIN_DIR = Path("runs") / "terrain-demo"


def gait_demo(attempts: int, workers: int = 2) -> None:
    """The looping plan, its bounds, and a few attempts of the paper's experiment with their table."""
    from planlearn.gait.learning.config import GaitConfig
    from planlearn.gait.learning.experiment import run_experiment
    from planlearn.gait.learning.problem import problem

    config = GaitConfig()
    gait = problem(config)
    print("== Gait (paper §3–6): the planner's looping plan ==")
    print("\n".join(line for line in gait.plan.format().splitlines() if not line.lstrip().startswith("s")))
    space = gait.constraints.space
    print(f"\n{len(space.lower)} learned parameters; bounds from the constraint solver:")
    for name, lo, hi in zip(space.free, space.lower, space.upper, strict=True):
        print(f"  {name:55s} [{lo:7.3f}, {hi:7.3f}]")
    print(f"\n== Gait: {attempts} learning attempts on the simulated biped ({workers} processes) ==")
    (GAIT_DIR / "gait.json").unlink(missing_ok=True)  # a demo runs afresh; experiments resume
    out = run_experiment(attempts, seed=0, config=config, workers=workers, json_path=GAIT_DIR / "gait.json",
                         gait_problem=gait)  # fmt: skip
    print(out.table())
    print("\nper attempt:")
    for a in out.attempts:
        print(
            f"  seed {a.seed:3d}  {'success' if a.success else 'failure':7s}  trials {a.trials:4d}"
            f"  best distance {a.best_distance_m:.3f} m"
        )
    print(f"\nresults in {GAIT_DIR / 'gait.json'}")


def terrain_demo(quick: bool = True, workdir: Path = TERRAIN_DIR, workers: int = 2, rule_lines: int = 30) -> str:
    """The terrain report (tables and the head of the tree's rules); ``quick=False`` runs the full recipe."""
    from planlearn.terrain.cloning.experiment import QUICK, Recipe, run_recipe

    t0 = time.perf_counter()
    shutil.rmtree(workdir, ignore_errors=True)  # a demo runs afresh; the benchmark's work directory resumes
    recipe = QUICK if quick else Recipe()
    report = run_recipe(workdir, recipe, workers=workers, command="planlearn demo")
    rules = format_rules(load_model(workdir / "model-dagger.json")).splitlines()
    more = f"\n  … {len(rules) - rule_lines} more lines" if len(rules) > rule_lines else ""
    return (
        "== Terrain (paper §2): A* instructor → decision tree, on NIST-style random step fields ==\n\n"
        f"{report.table()}\n"
        f"The tree's rules (like the paper's Table 1), from {workdir / 'model-dagger.json'}:\n\n"
        + "\n".join("  " + line for line in rules[:rule_lines])
        + more
        + f"\n\nterrain demo took {time.perf_counter() - t0:.0f} s; files in {workdir}\n"
    )


def envisage_demo(model_path: Path, fields: int = 3, workers: int = 2) -> str:
    """Envisage beside the tree and always-forward on a few rubble fields (pillars: where the tree is weakest)."""
    from planlearn.terrain.control.controllers import ControllerSettings, make_controllers
    from planlearn.terrain.control.evaluate import evaluate
    from planlearn.terrain.world.sources import sources_from_seeds

    t0 = time.perf_counter()
    sources = sources_from_seeds(fields, 30100, "rubble")
    controllers = make_controllers(("envisage", "tree", "always-forward"), ControllerSettings(load_model(model_path)))
    result = evaluate(sources, controllers, workers=workers)
    ms = sorted(v for r in result.runs("envisage") for v in r.numbers("decision_ms"))
    median = f"median {ms[len(ms) // 2]:.0f} ms" if ms else "none"
    return (
        f"{result.table()}\n\n"
        f"envisage's decisions (sense, map, model, A* in it): {median}; {len(sources)} held-out rubble fields "
        f"(seeds 30100–), {time.perf_counter() - t0:.0f} s\n"
    )


def cmd_demo(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    gait_demo(4)
    print("\n== Terrain (paper §2): A* instructor → decision tree, on step fields the tree has not seen ==")
    print(terrain_demo(quick=True))  # a few fields only: the figures are a smoke test, not the benchmark
    print("== Terrain: the envisaging rover maps the field from its own sensors and plans in that model ==\n")
    print(envisage_demo(TERRAIN_DIR / "model-dagger.json"))
    print(f"\ndemo took {time.perf_counter() - t0:.0f} s")
    return 0


def add_demo_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="the quick demo that `make demo` runs")
    p.set_defaults(handler=cmd_demo)
