"""Step fields: the generator's determinism and units, pallets, and the CSV interchange with its errors."""

from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.stepfield import CUBIC_UNITS, FieldConfig, StepField, generate, read_csv, write_csv

FIELDS = Path(__file__).resolve().parents[2] / "data" / "fields"


@pytest.mark.parametrize("pattern", sorted(PATTERNS))
def test_generator_is_deterministic_per_seed(pattern: str) -> None:
    assert generate(pattern, 7) == generate(pattern, 7)
    if pattern in ("random", "rubble"):
        assert generate(pattern, 7) != generate(pattern, 8)


@pytest.mark.parametrize("cubic", sorted(CUBIC_UNITS))
@pytest.mark.parametrize("pattern", sorted(PATTERNS))
def test_heights_are_whole_multiples_of_the_unit(pattern: str, cubic: str) -> None:
    config = FieldConfig(cubic=cubic)
    for seed in range(5):
        heights = generate(pattern, seed, config).heights_m
        units = heights / config.unit_m
        assert np.allclose(units, np.rint(units), rtol=0, atol=1e-9), "every post is a whole number of height units"
        assert units.min() >= 0 and units.max() <= config.max_units
    assert FieldConfig(cubic="half").unit_m == pytest.approx(0.05)
    assert FieldConfig(cubic="full").unit_m == pytest.approx(0.10)


def test_topographies_have_their_shape() -> None:
    assert np.all(generate("flat", 0).heights_m == 0.05)
    hill = generate("perpendicular-hill", 0).heights_m
    assert np.all(hill == hill[:, :1]), "a perpendicular ridge is the same across every row"
    profile = hill[:, 0]
    crest = int(profile.argmax())
    assert np.all(np.diff(profile[: crest + 1]) >= 0) and np.all(np.diff(profile[crest:]) <= 0)
    diagonal = generate("diagonal-hill", 0).heights_m
    assert not np.all(diagonal == diagonal[:, :1]) and diagonal.max() == pytest.approx(0.2)
    pinnacle, valley = generate("pinnacle", 3).heights_m, generate("valley", 3).heights_m
    assert np.allclose(pinnacle + valley, 0.2), "the valley is the pinnacle upside down"
    assert pinnacle[5:7, 5:7].max() == pytest.approx(0.2) and pinnacle[0, 0] < 0.1


def test_the_varied_diagonal_hill_is_a_new_field_for_every_seed_the_diagonal_hill_is_two() -> None:
    fields = {generate("diagonal-hill", s).fingerprint() for s in range(20)}
    varied = [generate("diagonal-hill-varied", s).heights_m for s in range(20)]
    assert len(fields) == 2, "the NIST diagonal hill is one shape along either diagonal"
    assert len({h.tobytes() for h in varied}) == 20
    for heights in varied:
        assert heights.max() >= 0.15 and heights.min() == 0.0, "a ridge of 3 or 4 units with floor beside it"
        ridge = heights.argmax(axis=1)
        assert abs(int(ridge[-1]) - int(ridge[0])) >= 3, "the crest runs across the pallet, not along it"


def test_the_varied_perpendicular_hill_is_a_new_climbable_ridge_across_travel_for_every_seed() -> None:
    assert len({generate("perpendicular-hill", s).fingerprint() for s in range(20)}) == 3
    varied = [np.rint(generate("perpendicular-hill-varied", s).heights_m / 0.05).astype(int) for s in range(40)]
    assert len({u.tobytes() for u in varied}) == 40
    for units in varied:
        assert units.max() in (3, 4), "a crest of 3 or 4 units"
        assert np.abs(np.diff(units, axis=0)).max() <= 1, "a unit per row at most along travel: climbable"
        assert units[0].max() <= 1 and units[-1].max() <= 1, "entry and exit within a unit of the floor"
        crest_rows = units.argmax(axis=0)
        assert np.ptp(crest_rows) <= 3, "the crest runs across the pallet, not along it"


def test_pallets_in_a_row_make_a_longer_course() -> None:
    course = generate("random", 3, FieldConfig(pallets=3))
    assert (course.rows, course.cols) == (36, 12)
    assert course.length_m == pytest.approx(3.6) and course.width_m == pytest.approx(1.2)
    mixed = generate(["flat", "random"], 3, FieldConfig(pallets=2))
    assert np.all(mixed.heights_m[:12] == 0.05) and not np.all(mixed.heights_m[12:] == 0.05)
    assert generate("flat", 0).then(generate("flat", 0)).rows == 24
    with pytest.raises(ValueError, match="unknown step-field pattern 'moon'"):
        generate("moon", 0)


def test_golden_random_field_pins_the_generator() -> None:
    # If this fails the generator changed: re-run the calibration in docs/terrain.md, then rewrite this file.
    assert read_csv(FIELDS / "random_seed0.csv") == generate("random", 0)
    assert read_csv(FIELDS / "rubble_seed0.csv") == generate("rubble", 0), "the first calibration's random fields"
    assert read_csv(FIELDS / "diagonal_hill_seed1.csv") == generate("diagonal-hill", 1)


def _pillars(units: np.ndarray) -> int:
    """Posts at least two units above all four neighbours (inside the field)."""
    inner, around = units[1:-1, 1:-1], (units[:-2, 1:-1], units[2:, 1:-1], units[1:-1, :-2], units[1:-1, 2:])
    return int(np.all([inner - n >= 2 for n in around], axis=0).sum())


def _holes(units: np.ndarray) -> int:
    inner, around = units[1:-1, 1:-1], (units[:-2, 1:-1], units[2:, 1:-1], units[1:-1, :-2], units[1:-1, 2:])
    return int(np.all([n - inner >= 2 for n in around], axis=0).sum())


def test_random_fields_undulate_with_holes_and_rubble_has_pillars() -> None:
    unit = FieldConfig().unit_m
    smooth = [np.rint(generate("random", seed).heights_m / unit) for seed in range(20)]
    rough = [np.rint(generate("rubble", seed).heights_m / unit) for seed in range(20)]
    for units in smooth:
        assert units[0].max() <= 1 and units[-1].max() <= 2, "the entry row at most one unit, the exit low"
        assert np.mean(np.abs(np.diff(units, axis=0)) <= 1) > 0.9, "mostly steps the rover climbs"
        assert _pillars(units) == 0, "random fields have no pillars"
    assert sum(map(_pillars, rough)) >= 20, "rubble has pillars (about one per field)"
    assert sum(map(_holes, smooth)) >= 3 and sum(map(_holes, rough)) >= 3, "both have holes (where there is room)"
    assert max(u.max() for u in smooth) == FieldConfig().max_units, "the undulation reaches the top of the range"
    assert max(u.max() for u in rough) <= FieldConfig().max_units


def test_stepfield_is_read_only_and_validated() -> None:
    field = generate("random", 0)
    with pytest.raises(ValueError):
        field.heights_m[0, 0] = 1.0
    with pytest.raises(ValueError, match="non-negative"):
        StepField(np.array([[0.1, -0.1]]))
    with pytest.raises(ValueError, match="non-empty 2-D"):
        StepField(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="post width"):
        StepField(np.zeros((2, 2)), post_width_m=0.0)


def test_geometry_conventions() -> None:
    heights = np.zeros((3, 4))
    heights[1, 0] = 0.1  # row 1 (second along travel), column 0 (the robot's right, -y)
    field = StepField(heights)
    x, y = field.post_center(1, 0)
    assert (x, y) == pytest.approx((0.15, -0.15))
    assert field.height_at(x, y) == pytest.approx(0.1)
    assert field.height_at(x, -y) == 0.0 and field.height_at(-0.5, 0.0) == 0.0


@pytest.mark.parametrize("post_width_m", [0.10, 0.089])
def test_csv_round_trip(tmp_path, post_width_m: float) -> None:
    for pattern in ("random", "diagonal-hill"):
        field = generate(pattern, 11, FieldConfig(post_width_m=post_width_m, pallets=2))
        path = tmp_path / f"{pattern}.csv"
        write_csv(field, path)
        assert read_csv(path, post_width_m) == field
        lines = path.read_text().splitlines()
        assert len(lines) == field.rows and all(len(line.split(",")) == field.cols for line in lines)


@pytest.mark.parametrize(
    ("name", "line", "column", "message"),
    [
        ("bad_ragged.csv", 2, 0, r"ragged row: 2 heights, but line 1 has 3"),
        ("bad_negative.csv", 2, 7, r"field 2: height -0\.05 m is negative"),
        ("bad_nonnumeric.csv", 4, 11, r"field 3: 'ten' is not a height in metres"),
        ("bad_empty.csv", 0, 0, r"empty step field"),
        ("bad_only_comments.csv", 0, 0, r"empty step field"),
    ],
)
def test_malformed_csv_names_file_line_and_column(name: str, line: int, column: int, message: str) -> None:
    with pytest.raises(InputError, match=message) as caught:
        read_csv(FIELDS / name)
    where = caught.value.location
    assert Path(where.path).name == name
    assert (where.line, where.column) == (line, column)
    assert str(caught.value).startswith(f"{FIELDS / name}")


def test_more_malformed_csv(tmp_path) -> None:
    cases = {"0.1,,0.1\n": r"1:5: field 2 is empty", "0.1,nan\n": r"1:5: field 2: .*not a finite number"}
    for i, (text, message) in enumerate(cases.items()):
        path = tmp_path / f"case{i}.csv"
        path.write_text(text)
        with pytest.raises(InputError, match=message):
            read_csv(path)
    with pytest.raises(InputError, match="no such step-field file"):
        read_csv(tmp_path / "missing.csv")
    with pytest.raises(InputError, match=r"not a regular file \(a directory"):
        read_csv(tmp_path)  # a directory
    with pytest.raises(InputError, match="/dev/zero: not a regular file"):
        read_csv("/dev/zero")  # read to the end, it has none
    bom = tmp_path / "bom.csv"
    bom.write_bytes("\ufeff0.05,0.1\n".encode())
    assert read_csv(bom).heights_m.tolist() == [[0.05, 0.1]]


def test_field_config_is_validated() -> None:
    with pytest.raises(ValueError, match="cubic must be one of full, half, got 'quarter'"):
        FieldConfig(cubic="quarter")
    with pytest.raises(ValueError, match="pallets must be a whole number from 1 to 100000"):
        FieldConfig(pallets=0)
