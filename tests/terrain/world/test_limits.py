"""Field limits: StepField, the CSV reader and the generator refuse absurd fields with one clear error each, the
defaults admit every field the generator makes, and a caller who needs more passes larger limits."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.stepfield import (
    CUBIC_UNITS,
    DEFAULT_LIMITS,
    FieldConfig,
    FieldLimits,
    StepField,
    generate,
    read_csv,
    write_csv,
)


def _csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "field.csv"
    path.write_text(text)
    return path


def _refused(path: Path, line: int, column: int, message: str, **kwargs: object) -> None:
    with pytest.raises(InputError, match=message) as caught:
        read_csv(path, **kwargs)  # type: ignore[arg-type]
    assert (caught.value.location.path, caught.value.location.line, caught.value.location.column) == (
        str(path),
        line,
        column,
    )


# ---- the CSV reader -------------------------------------------------------------------------------------------
def test_a_wall_of_absurd_posts_is_refused_at_its_line_and_column(tmp_path) -> None:
    _refused(_csv(tmp_path, "0.1,0.1\n0.1,1e18\n"), 2, 5, r"field 2: height 1e\+18 m is above the 5\.0 m limit")
    # a file in millimetres: 50 mm read as 50 m
    _refused(_csv(tmp_path, "# mm\n0,50,100\n"), 2, 3, r"height 50\.0 m is above .*must be in metres")
    _refused(_csv(tmp_path, "5.0000001\n"), 1, 1, r"above the 5\.0 m limit")
    assert read_csv(_csv(tmp_path, "5.0,0\n")).heights_m.tolist() == [[5.0, 0.0]], "the limit itself is admitted"


@pytest.mark.parametrize(
    ("cell", "message"),
    [
        ("1_000", r"'1_000' is not a height in metres \(expected no '_' between digits\)"),
        ("0_1", r"'0_1' is not a height"),
        ("nan", r"height 'nan' is not a finite number"),
        ("-inf", r"height '-inf' is not a finite number"),
        ("Infinity", r"height 'Infinity' is not a finite number"),
        ("1e999", r"height '1e999' is not a finite number"),
        ("0x10", r"'0x10' is not a height in metres \(expected a decimal number"),
        ("0x1p-3", r"'0x1p-3' is not a height"),
        ("\uff11", r"is not a height"),  # a fullwidth digit one, which float() reads as 1.0
        ("\u0661", r"is not a height"),  # an Arabic-Indic digit one
        ("1.2.3", r"'1\.2\.3' is not a height"),
    ],
)
def test_what_float_accepts_but_a_csv_of_heights_does_not_contain(tmp_path, cell: str, message: str) -> None:
    _refused(_csv(tmp_path, f"0.1, {cell}\n"), 1, 6, message)


def test_plain_decimals_are_still_read_as_before(tmp_path) -> None:
    field = read_csv(_csv(tmp_path, "+0.1, .5,1.,1e-1\n 2E0 ,0,-0.0,5e-10\n"))
    assert field.heights_m.tolist() == [[0.1, 0.5, 1.0, 0.1], [2.0, 0.0, 0.0, 5e-10]]


def test_too_many_rows_or_columns_are_refused_where_they_start(tmp_path) -> None:
    small = FieldLimits(max_rows=2, max_cols=3)
    _refused(_csv(tmp_path, "0,0,0\n# note\n0,0,0\n\n0,0,0\n"), 5, 0, r"more than 2 rows of posts", limits=small)
    _refused(_csv(tmp_path, "0,0,0,0.1\n"), 1, 7, r"more than 3 posts in a row", limits=small)
    assert read_csv(_csv(tmp_path, "0,0,0\n0,0,0\n"), limits=small).heights_m.shape == (2, 3)


def test_larger_limits_admit_more(tmp_path) -> None:
    path = _csv(tmp_path, "0,50,100\n")
    tall = FieldLimits(max_height_m=200.0)
    field = read_csv(path, limits=tall)
    assert field.heights_m.max() == 100.0 and field.limits is tall
    assert field.then(field).limits is tall, "a longer course keeps its limits"


def test_a_post_width_outside_the_limits_is_the_callers_error(tmp_path) -> None:
    path = _csv(tmp_path, "0.1\n")
    for width, message in [(0.0, "positive"), (float("nan"), "finite"), (2.0, r"outside the limits 0\.01 … 1 m")]:
        with pytest.raises(ValueError, match=message):
            read_csv(path, width)
    assert read_csv(path, 2.0, FieldLimits(max_post_width_m=3.0)).post_width_m == 2.0


# ---- StepField ----------------------------------------------------------------------------------------------
def test_stepfield_refuses_out_of_limit_values_naming_the_post() -> None:
    heights = np.zeros((3, 4))
    heights[1, 2] = 1e18
    with pytest.raises(ValueError, match=r"at most 5\.0 m: the post at row 1, column 2 is 1e\+18 m, above"):
        StepField(heights)
    heights[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"row 1, column 2 is nan, not a finite number"):
        StepField(heights)
    with pytest.raises(ValueError, match=r"non-negative.*-0\.1 m, below the floor"):
        StepField(np.array([[0.0, -0.1]]))
    with pytest.raises(ValueError, match=r"3 × 1001 posts, more than the limit of 1000 × 1000"):
        StepField(np.zeros((3, 1001)))
    with pytest.raises(ValueError, match=r"post width 5 m is outside the limits"):
        StepField(np.zeros((2, 2)), 5.0)
    with pytest.raises(TypeError, match="FieldLimits"):
        StepField(np.zeros((2, 2)), 0.1, {"max_height_m": 9})  # type: ignore[arg-type]
    big = StepField(np.full((2, 2), 1e300), limits=FieldLimits(max_height_m=1e308))
    assert big == StepField(np.full((2, 2), 1e300), limits=FieldLimits(max_height_m=1e301)), "limits are not data"


def test_limits_themselves_are_checked() -> None:
    for kwargs, message in [
        ({"max_height_m": float("inf")}, r"max_height_m must be a finite number > 0"),
        ({"max_height_m": 0.0}, r"max_height_m must be a finite number > 0"),
        ({"min_post_width_m": 0.5, "max_post_width_m": 0.2}, "exceeds the largest"),
        ({"max_rows": 0}, r"max_rows must be a whole number ≥ 1"),
        ({"max_cols": 2.5}, r"max_cols must be a whole number ≥ 1"),
    ]:
        with pytest.raises(ValueError, match=message):
            FieldLimits(**kwargs)  # type: ignore[arg-type]


# ---- the generator ------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"post_width_m": 0.0}, r"FieldConfig\.post_width_m must be a number > 0 and ≤ 10, got 0\.0"),
        ({"post_width_m": float("inf")}, r"FieldConfig\.post_width_m must be a number > 0 and ≤ 10, got inf"),
        ({"pallets": 0}, r"FieldConfig\.pallets must be a whole number from 1 to 100000, got 0"),
        ({"max_units": 0}, r"FieldConfig\.max_units must be a whole number from 1 to 10000"),
        ({"rows_per_pallet": 2.5}, r"FieldConfig\.rows_per_pallet must be a whole number from 1 to 100000, got 2\.5"),
        ({"cols": True}, r"FieldConfig\.cols must be a whole number from 1 to 100000, got True"),
        ({"cols": 10**9}, r"FieldConfig\.cols must be a whole number from 1 to 100000, got 1000000000"),
        ({"cubic": "quarter"}, r"FieldConfig\.cubic must be one of full, half, got 'quarter'"),
    ],
)
def test_field_config_messages_name_the_value(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        FieldConfig(**kwargs)  # type: ignore[arg-type]


def test_generate_refuses_configs_beyond_the_limits_before_generating() -> None:
    with pytest.raises(ValueError, match=r"tallest post, 60 units of 0\.1 m = 6 m, is above the 5 m limit"):
        generate("random", 0, FieldConfig(max_units=60, cubic="full"))
    with pytest.raises(ValueError, match=r"would be 2000 × 2000 posts"):
        generate("random", 0, FieldConfig(rows_per_pallet=1000, pallets=2, cols=2000))  # nothing allocated
    with pytest.raises(ValueError, match=r"FieldConfig\.post_width_m 2 m is outside the limits"):
        generate("flat", 0, FieldConfig(post_width_m=2.0))
    with pytest.raises(ValueError, match="at least one step-field pattern"):
        generate([], 0)
    tall = generate("pinnacle", 0, FieldConfig(max_units=60, cubic="full"), FieldLimits(max_height_m=6.0))
    assert 5.0 < tall.heights_m.max() <= 6.0


@pytest.mark.parametrize("pattern", sorted(PATTERNS))
def test_default_limits_admit_every_field_the_generator_makes(pattern: str) -> None:
    """Up to 40 full-cubic units of the default and NIST (89 mm) posts, and long courses of pallets."""
    for cubic in CUBIC_UNITS:
        for width in (0.089, 0.10, 0.125):
            config = FieldConfig(max_units=40, cubic=cubic, post_width_m=width, pallets=3)
            field = generate(pattern, 1, config)
            assert field.heights_m.max() <= config.tallest_m <= DEFAULT_LIMITS.max_height_m
    assert generate(pattern, 2, FieldConfig(pallets=83)).rows == 996


def test_a_generated_field_round_trips_through_csv_bit_identically(tmp_path) -> None:
    field = generate("random", 5, FieldConfig(max_units=40, cubic="full", pallets=2))
    write_csv(field, tmp_path / "f.csv")
    back = read_csv(tmp_path / "f.csv")
    assert back == field and back.fingerprint() == field.fingerprint()
