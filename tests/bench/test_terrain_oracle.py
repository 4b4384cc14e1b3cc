"""The oracle section's table: crossable fields by the budget they needed, the fields without a path named."""

from __future__ import annotations

from planlearn.bench.terrain_oracle import _row, groups
from planlearn.terrain.control.oracle import Verdict
from planlearn.terrain.world.sources import fields


def test_a_row_counts_the_fields_crossed_within_each_budget_and_names_the_rest() -> None:
    a, b, c = fields(3, seed=0, pattern="rubble")
    verdicts = [
        Verdict(a, True, 400, 400, 9, 2.1, None, None, 30, 3600.0),
        Verdict(b, True, 3000, 3000, 12, 2.1, None, None, 3000, 0.0),
        Verdict(c, False, None, 10000, 4, 0.5, 5, 0, 14000, 0.0),
    ]
    row = _row("rubble", verdicts, (400, 1000, 3000, 10000))
    assert row == "| rubble | 3 | 1 | 1 | 2 | 2 | rubble-s2 (pallet 1) | 1.0 |"


def test_the_groups_are_the_held_out_patterns_and_courses() -> None:
    g = groups(n_rubble=2, n_courses=2)
    assert list(g) == ["rubble", "NIST hand-made", "mixed 3-pallet courses", "mixed 5-pallet courses"]
    assert len(g["NIST hand-made"]) == 10 and g["mixed 5-pallet courses"][0].config.pallets == 5
