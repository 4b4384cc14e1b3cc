"""What the held-out fields allow, per pattern: the oracle's crossable fields at each budget, so that the budget past
which more does not change the answer can be read off, and the fields no budget crosses named with their pallet.

Each group's verdicts are kept in the work directory (``<group>.json``, :func:`~planlearn.terrain.control.oracle.
run_oracle`), so an interrupted section resumes and a longer budget list searches only the fields still open.

``python -m planlearn.bench --only terrain-oracle``
"""

from __future__ import annotations

from pathlib import Path

from planlearn.bench.terrain_envisage import HELD_OUT_SEED
from planlearn.bench.terrain_pretrained import MIX
from planlearn.terrain.control.oracle import OracleConfig, Verdict, run_oracle
from planlearn.terrain.world.sources import FieldSource, hand_made_sources, sources_from_seeds
from planlearn.terrain.world.stepfield import FieldConfig

BUDGETS = (400, 1000, 3000, 10000)


def groups(n_rubble: int = 50, n_courses: int = 20) -> dict[str, list[FieldSource]]:
    """The held-out groups: rubble, the ten hand-made NIST-style fields, mixed 3- and 5-pallet courses."""
    return {
        "rubble": sources_from_seeds(n_rubble, HELD_OUT_SEED, "rubble"),
        "NIST hand-made": hand_made_sources(),
        "mixed 3-pallet courses": sources_from_seeds(n_courses, HELD_OUT_SEED, MIX, FieldConfig(pallets=3)),
        "mixed 5-pallet courses": sources_from_seeds(n_courses, HELD_OUT_SEED, MIX, FieldConfig(pallets=5)),
    }


def _row(name: str, verdicts: list[Verdict], budgets: tuple[int, ...]) -> str:
    cells = [str(sum(v.crossable and v.budget is not None and v.budget <= b for v in verdicts)) for b in budgets]
    stopped = [v for v in verdicts if not v.crossable]
    where = ", ".join(f"{v.source.field_id}" + ("" if v.stopped_pallet is None else f" (pallet {v.stopped_pallet + 1})")
                      for v in stopped) or "—"  # fmt: skip
    hours = sum(v.wall_s for v in verdicts) / 3600
    return f"| {name} | {len(verdicts)} | {' | '.join(cells)} | {where} | {hours:.1f} |"


def bench_oracle(work: Path, workers: int = 2, budgets: tuple[int, ...] = BUDGETS) -> str:
    """The oracle on every group (see the module's docstring)."""
    work.mkdir(parents=True, exist_ok=True)
    config = OracleConfig(budgets=budgets)
    rows = []
    for name, sources in groups().items():
        slug = name.lower().replace(" ", "-")
        rows.append(_row(name, run_oracle(sources, work / f"{slug}.json", config, workers=workers), budgets))
    head = " | ".join(f"≤ {b}" for b in budgets)
    return (
        f"## Terrain: what the held-out fields allow (the oracle, seeds {HELD_OUT_SEED}–)\n\n"
        "`python -m planlearn.bench --only terrain-oracle` — the A* instructor with the whole field, budgets in turn "
        "until one finds a path. Crossable fields by the largest budget needed:\n\n"
        f"| group | fields | {head} | no path at {budgets[-1]} | search hours |\n"
        f"|---|---|{'---|' * len(budgets)}---|---|\n" + "\n".join(rows) + "\n"
    )
