"""Pattern mixes and mixed courses: the fields a mix draws, their ids, and their JSON record."""

import json
from collections import Counter

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.world.sources import (
    FieldSource,
    PatternMix,
    source_from_json,
    source_json,
    sources_from_seeds,
)
from planlearn.terrain.world.stepfield import FieldConfig, generate

MIX = PatternMix.parse("random=4,rubble=3,diagonal-hill=1,perpendicular-hill=1,pinnacle=1,valley=1")
SMALL = FieldConfig(rows_per_pallet=3, cols=4)


def test_todays_ids_and_records_are_unchanged() -> None:
    assert [s.field_id for s in sources_from_seeds(2, 17)] == ["random-s17", "random-s18"]
    (valleys,) = sources_from_seeds(1, 3, "valley", FieldConfig(pallets=2))
    assert valleys.field_id == "valleyx2-s3" and valleys.pattern == "valley" and valleys.group == "valleyx2"
    assert source_json(valleys)["pattern"] == "valley"  # a name, as saved evaluations hold it
    # a sequence of one pattern repeated is that pattern: the same field, the same id
    assert sources_from_seeds(1, 3, ["valley", "valley"], FieldConfig(pallets=2)) == [valleys]


def test_parse_and_text() -> None:
    assert str(MIX) == "random=4,rubble=3,diagonal-hill=1,perpendicular-hill=1,pinnacle=1,valley=1"
    assert PatternMix.parse(" random = 2 , valley=1 ").weights == (("random", 2), ("valley", 1))
    weight = "a whole number from 1 to 1000"
    for bad, why in [("rubble=0", weight), ("foo=1", "unknown pattern 'foo'"), ("random=x", weight),
                     ("", "empty"), ("random", "PATTERN=WEIGHT"), ("random=1,random=2", "twice"),
                     ("random=1,", "PATTERN=WEIGHT"), ("random=-1", weight), ("random=1001", weight),
                     ("random=99999999999", weight)]:  # fmt: skip
        with pytest.raises(ValueError, match=why):
            PatternMix.parse(bad)


def test_every_window_of_the_cycle_holds_each_pattern_its_weight() -> None:
    total = sum(w for _, w in MIX.weights)
    assert Counter(MIX.cycle) == dict(MIX.weights)
    assert MIX.cycle[:2] == ("random", "rubble")  # spread out, not four randoms in a row
    for start in (0, 5, 123):
        drawn = [s.pattern for s in sources_from_seeds(total, start, MIX)]
        assert Counter(drawn) == dict(MIX.weights)


def test_a_field_keeps_its_pattern_and_id_as_the_run_grows() -> None:
    few, more = sources_from_seeds(3, 0, MIX), sources_from_seeds(12, 0, MIX)
    assert more[:3] == few
    assert sources_from_seeds(4, 8, MIX) == more[8:12]  # a run from another first seed: the same fields
    for s in more:
        assert s.field_id == f"{s.pattern}-s{s.seed}" and s == sources_from_seeds(1, s.seed, s.pattern)[0]
    one, other = PatternMix.parse("random=1,valley=1"), PatternMix.parse("valley=1,random=1")
    assert one.patterns_for(7) != other.patterns_for(7)  # the order given fixes the interleaving


def test_mixed_courses_name_each_pallet_and_round_trip() -> None:
    config = FieldConfig(rows_per_pallet=3, cols=4, pallets=3)
    courses = sources_from_seeds(4, 0, MIX, config)
    assert courses[0].field_id == "random+rubble+diagonal-hill-s0"
    assert courses[0].patterns == ("random", "rubble", "diagonal-hill")
    assert courses[0].group == "random+rubble+diagonal-hill"
    assert Counter(p for c in courses for p in c.patterns) == {**dict(MIX.weights), "random": 5}  # 12 slots from 0
    first = courses[0]
    assert np.array_equal(first.load().heights_m, generate(list(first.patterns), 0, config).heights_m)
    back = source_from_json(first.field_id, json.loads(json.dumps(source_json(first))))
    assert back == first and back.load().fingerprint() == first.load().fingerprint()
    # pallets of one pattern that a mix happened to draw are recorded as that pattern (the id names it once)
    mostly = PatternMix.parse("random=9,valley=1")
    same = next(c for c in sources_from_seeds(10, 0, mostly, config) if len(set(c.patterns)) == 1)
    assert isinstance(same.pattern, str) and same.field_id == f"{same.pattern}x3-s{same.seed}"


def test_a_multi_pattern_sequence_is_one_pattern_per_pallet() -> None:
    (course,) = sources_from_seeds(1, 5, ("flat", "random"), FieldConfig(pallets=3))
    assert course.field_id == "flat+random+flat-s5" and course.pattern == ("flat", "random", "flat")
    assert np.array_equal(course.load().heights_m, generate(["flat", "random"], 5, FieldConfig(pallets=3)).heights_m)


def test_bad_recorded_patterns_are_refused_naming_the_file() -> None:
    good = source_json(FieldSource("x", pattern=("flat", "random"), config=SMALL))
    for pattern in ([], ["foo"], 3, [1]):
        with pytest.raises(InputError, match=r"run\.json.*field 'x': source.*pattern"):
            source_from_json("x", good | {"pattern": pattern}, "run.json")
    assert source_from_json("x", good).pattern == ("flat", "random")
