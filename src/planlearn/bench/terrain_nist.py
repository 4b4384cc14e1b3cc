"""The hand-made NIST-style fields: ten fields no generator produced — uniform random posts, stairs,
hills, a cross slope, pinnacles, a saddle, a trench, a chicane (``terrain/world/fields/nist``) — driven by envisage
(its default settings, the mix-trained tree as its prior), that tree, the full-knowledge instructor and
always-forward. ``python -m planlearn.bench --only terrain-nist-fields``; the tree is the one that ships with
planlearn (the pattern-mix recipe's, ``--only terrain-pretrained``).
"""

from __future__ import annotations

from pathlib import Path

from planlearn.bench.terrain_envisage import PY, mix_tree, tree_label
from planlearn.terrain.control.controllers import ControllerSettings, make_controllers
from planlearn.terrain.control.evaluate import evaluate
from planlearn.terrain.world.sources import hand_made_sources

DRIVEN = ("envisage", "tree", "instructor", "always-forward")


def bench_nist_fields(work: Path, workers: int = 2, model: Path | None = None) -> str:
    """Each controller on each hand-made field: its outcome per field and its successes in all."""
    tree, path = mix_tree(model)
    sources = hand_made_sources()
    result = evaluate(sources, make_controllers(DRIVEN, ControllerSettings(tree)), workers=workers)
    rows = []
    for entry in result.fields:
        runs = entry.runs
        cells = " | ".join("✓" if runs[c].success else runs[c].reason for c in DRIVEN)
        rows.append(f"| `{entry.field_id}` | {cells} |")
    summary = result.summary()
    totals = " | ".join(f"**{summary[c].successes}/{len(sources)}**" for c in DRIVEN)
    return (
        f"## Terrain: {len(sources)} hand-made NIST-style fields\n\n"
        f"Command: `{PY} --only terrain-nist-fields` (the tree: {tree_label(path)}, {tree.n_leaves} leaves,"
        " envisage's prior too; the fields: `src/planlearn/terrain/world/fields/nist/*.csv`, each file says what it"
        " is)\n\n"
        f"| field | {' | '.join(DRIVEN)} |\n|---|{'---|' * len(DRIVEN)}\n"
        + "\n".join(rows)
        + f"\n| all | {totals} |\n\n"
        "✓: crossed; otherwise the run's end (`no-path`: the instructor's search found none).\n"
    )
