"""The oracle: growing budgets until a path is found; an uncrossable field says where it stopped; resumable."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from planlearn.errors import InputError
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.control.oracle import OracleConfig, crossable_share, run_oracle, verdict
from planlearn.terrain.world.sources import fields

FLAT = fields(1, seed=0, pattern="flat")[0]
RUBBLE = fields(1, seed=3000, pattern="rubble")[0]  # no path within 30 expansions (one within 400)


def test_a_flat_field_is_crossable_at_the_first_budget() -> None:
    v = verdict(FLAT, OracleConfig(budgets=(20, 400)))
    assert v.crossable and v.budget == 20 and v.tried == 20
    assert v.stopped_row is None and v.reached_x_m > 0


def test_a_field_is_crossable_at_the_first_budget_that_finds_a_path() -> None:
    v = verdict(fields(1, seed=3001, pattern="rubble")[0], OracleConfig(budgets=(1, 20)))
    assert v.crossable and v.budget == 20 and v.expanded > 1


def test_an_uncrossable_field_names_the_row_and_pallet_it_stopped_in() -> None:
    v = verdict(RUBBLE, OracleConfig(budgets=(1,)))
    assert not v.crossable and v.budget is None and v.tried == 1
    assert v.stopped_row is not None and 0 <= v.stopped_row < RUBBLE.load().rows
    assert v.stopped_pallet == v.stopped_row // RUBBLE.config.rows_per_pallet


def test_the_oracle_file_resumes_and_a_larger_budget_searches_only_the_open_fields(tmp_path: Path) -> None:
    out = tmp_path / "oracle.json"
    seen: list[str] = []
    first = run_oracle([FLAT, RUBBLE], out, OracleConfig(budgets=(1, 20)), workers=1,
                       on_verdict=lambda v: seen.append(v.source.field_id))  # fmt: skip
    assert [v.crossable for v in first] == [True, False] and sorted(seen) == sorted([FLAT.field_id, RUBBLE.field_id])
    seen.clear()
    again = run_oracle(
        [FLAT, RUBBLE], out, OracleConfig(budgets=(1, 20)), workers=1, on_verdict=lambda v: seen.append("")
    )
    assert seen == [] and again == first  # nothing searched again
    more = run_oracle([FLAT, RUBBLE], out, OracleConfig(budgets=(1, 20, 30)), workers=1,
                      on_verdict=lambda v: seen.append(v.source.field_id))  # fmt: skip
    assert seen == [RUBBLE.field_id]  # only the field still open, and only the new budget
    assert more[0] == first[0] and more[1].tried == 30 and more[1].expanded == first[1].expanded + 30
    assert json.loads(out.read_text())["format"] == "planlearn-oracle"


def test_another_weight_or_a_file_that_is_not_an_oracles_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "oracle.json"
    run_oracle([FLAT], out, OracleConfig(budgets=(20,)), workers=1)
    with pytest.raises(InputError, match="weighted"):
        run_oracle([FLAT], out, OracleConfig(budgets=(20,), search=InstructorConfig(weight=1.0)), workers=1)
    (tmp_path / "x.json").write_text("[]")
    with pytest.raises(InputError, match="not an oracle file"):
        run_oracle([FLAT], tmp_path / "x.json", OracleConfig(budgets=(20,)), workers=1)


@pytest.mark.parametrize("budgets", [(), (400, 100), (0, 5), (5, 5)])
def test_budgets_must_increase_from_one(budgets: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match="increasing"):
        OracleConfig(budgets=budgets)


def test_a_controllers_share_of_the_crossable_fields() -> None:
    crossable, uncrossable = verdict(FLAT, OracleConfig(budgets=(20,))), verdict(RUBBLE, OracleConfig(budgets=(1,)))
    successes = {FLAT.field_id: True, RUBBLE.field_id: False}
    assert crossable_share(successes, [crossable, uncrossable]) == (1, 1)
    assert crossable_share({FLAT.field_id: False}, [crossable, uncrossable]) == (0, 1)


def test_the_command_prints_each_verdict_and_refuses_budgets_that_do_not_grow(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from planlearn.cli.main import main

    out = tmp_path / "oracle.json"
    argv = ["terrain", "oracle", "--count", "1", "--seed", "3000", "--pattern", "rubble", "--budgets", "1", "--out"]
    assert main([*argv, str(out)]) == 0
    printed = capsys.readouterr().out
    assert "rubble-s3000: no path at 1 expansions" in printed and "crossable: 0/1" in printed
    assert "the search got to x =" in printed
    assert main([*argv[:-3], "--budgets", "400", "100", "--out", str(tmp_path / "o2.json")]) == 2
    assert "--budgets: OracleConfig.budgets must be increasing" in capsys.readouterr().err


def test_evaluate_with_the_oracle_reports_the_share_of_the_crossable_fields(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from planlearn.cli.main import main

    out = tmp_path / "oracle.json"
    run_oracle([FLAT, RUBBLE], out, OracleConfig(budgets=(20,)), workers=1)  # flat crossable, the rubble field not
    argv = ["terrain", "evaluate", "--count", "1", "--seed", "0", "--pattern", "flat", "--controllers",
            "always-forward", "--oracle", str(out), "--quiet", "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "| always-forward | 1/1 | 1.00 | 1/1 |" in printed
    missing = ["terrain", "evaluate", "--count", "1", "--seed", "5", "--pattern", "flat", "--oracle", str(out)]
    assert main(missing) == 2
    assert "no verdict for flat-s5" in capsys.readouterr().err


def test_the_oracle_table_names_the_fields_without_a_path() -> None:
    from planlearn.terrain.control.controllers import AlwaysForward
    from planlearn.terrain.control.evaluate import evaluate
    from planlearn.terrain.control.oracle import oracle_table

    evaluation = evaluate([FLAT, RUBBLE], [AlwaysForward()], workers=1)
    verdicts = {v.source.field_id: v for v in (verdict(FLAT, OracleConfig(budgets=(20,))),
                                               verdict(RUBBLE, OracleConfig(budgets=(1,))))}  # fmt: skip
    table = oracle_table(evaluation, verdicts)
    assert "crossed of the 1 crossable" in table and f"no path on {RUBBLE.field_id} within 1 expansions" in table
    with pytest.raises(ValueError, match="no oracle verdict"):
        oracle_table(evaluation, {FLAT.field_id: verdicts[FLAT.field_id]})
