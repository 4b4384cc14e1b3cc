"""``--only terrain-varied-hills``: how many distinct fields the held-out sets hold, and hills that vary.

The NIST topographies are deterministic shapes: ``diagonal-hill`` has two fields in all (one per diagonal) and
``perpendicular-hill`` three, so their 50 held-out seeds are those fields again, and a tree trained on the mix has
driven every one of them. ``diagonal-hill-varied`` and ``perpendicular-hill-varied`` (``terrain.world.patterns``)
move the ridge with the seed (its slant or skew, its position, its slopes and crest), so their held-out fields are
new: this section counts the distinct fields of every pattern's held-out seeds and compares envisage, the
mix-trained tree, the instructor and always-forward on 50 of each varied hill, as ``terrain-envisage`` does on the
others.
"""

from __future__ import annotations

from pathlib import Path

from planlearn.bench.terrain_envisage import HELD_OUT_SEED, MIX, PY, compared_rows, mix_tree, tree_label
from planlearn.terrain.world.sources import sources_from_seeds
from planlearn.terrain.world.stepfield import generate

VARIED = ("diagonal-hill-varied", "perpendicular-hill-varied")
COUNTED = ("random", "rubble", "diagonal-hill", "perpendicular-hill", "pinnacle", "valley", *VARIED)


def distinct_fields(pattern: str, n_fields: int, seed: int = HELD_OUT_SEED) -> int:
    """How many different fields the seeds ``seed … seed + n_fields - 1`` of a pattern give."""
    return len({generate(pattern, s).fingerprint() for s in range(seed, seed + n_fields)})


def bench_varied_hills(work: Path, workers: int = 2, n_fields: int = 50, model: Path | None = None) -> str:
    tree, path = mix_tree(model)
    counts = "\n".join(f"| {p} | {distinct_fields(p, n_fields)} |" for p in COUNTED)
    groups = {pattern: sources_from_seeds(n_fields, HELD_OUT_SEED, pattern) for pattern in VARIED}
    rows, map_rows, _ = compared_rows(groups, tree, workers)
    last = HELD_OUT_SEED + n_fields - 1
    return (
        f"## Terrain: varied diagonal and perpendicular hills (seeds {HELD_OUT_SEED}–{last})\n\n"
        f"Command: `{PY} --only terrain-varied-hills` (the tree: {tree_label(path)}, {tree.n_leaves} leaves, trained"
        f" on the mix {MIX}, which has the NIST hills' five fields and no varied one)\n\n"
        f"Distinct fields among the {n_fields} held-out seeds of each pattern:\n\n"
        "| pattern | distinct fields |\n|---|---:|\n" + counts + "\n\n"
        "| fields | envisage | envisage, real time | tree | instructor (knows the field) | always-forward | "
        "envisage / instructor |\n|---|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n\n"
        "| fields | A* expansions / decision | simulated actions / decision | decision ms median | decision ms p95 | "
        "real time: expansions | simulated | median ms | p95 ms | field seen | seen posts within ½ unit |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n" + "\n".join(map_rows) + "\n"
    )
