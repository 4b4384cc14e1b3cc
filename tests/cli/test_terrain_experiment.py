"""``planlearn terrain experiment``: its options choose the recipe run_recipe runs; bad options are refused first."""

import argparse
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from planlearn.cli.main import build_parser
from planlearn.cli.terrain_experiment import add_experiment_parser
from planlearn.errors import OptionError
from planlearn.terrain.cloning import experiment
from planlearn.terrain.cloning.experiment import QUICK, QUICK_MIX, Recipe
from planlearn.terrain.world.sources import PatternMix

MIX = "random=4,rubble=3,diagonal-hill=1,perpendicular-hill=1,pinnacle=1,valley=1"


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="planlearn terrain")
    add_experiment_parser(p.add_subparsers(dest="terrain", required=True))
    return p


@pytest.fixture
def recipes(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    """run_recipe replaced: each call's arguments recorded, a one-line report returned."""
    calls: list[dict[str, Any]] = []

    def fake(workdir: Path, recipe: Recipe, **kwargs: Any) -> SimpleNamespace:
        calls.append({"workdir": workdir, "recipe": recipe, **kwargs})
        return SimpleNamespace(table=lambda: "## the report")

    monkeypatch.setattr(experiment, "run_recipe", fake)
    return calls


def run(argv: list[str]) -> int:
    args = parser().parse_args(["experiment", *argv])
    return int(args.handler(args))


def test_the_options_choose_the_recipe(
    tmp_path: Path, recipes: list[dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    work = str(tmp_path / "w")
    assert run(["--work", work, "--executor", "serial"]) == 0
    assert (
        run(["--work", work, "--quick", "--pattern-mix", MIX, "--workers", "1", "--quiet", "--executor", "serial"]) == 0
    )
    assert run(["--work", work, "--pattern", "rubble", "--test-fields", "7", "--executor", "serial"]) == 0
    assert run(["--work", work, "--pattern-mix", "random=1,valley=1", "--pallets", "3", "--executor", "serial"]) == 0
    assert run(["--work", work, "--pattern-mix", MIX, "--failure-rounds", "2", "--executor", "serial"]) == 0
    default, quick, rubble, courses, failing = recipes
    assert failing["recipe"] == Recipe(mix=PatternMix.parse(MIX), failure_rounds=2)
    assert failing["command"] == f"planlearn terrain experiment --work {work} --pattern-mix {MIX} --failure-rounds 2"
    assert default["recipe"].failure_rounds == 0, "no failure rounds unless asked for"
    assert default["recipe"] == Recipe() and default["workdir"] == Path(work) and default["workers"] == 2
    assert quick["recipe"] == replace(QUICK_MIX, mix=PatternMix.parse(MIX)) and quick["progress"] is False
    assert quick["command"] == f"planlearn terrain experiment --work {work} --quick --pattern-mix {MIX}"
    assert rubble["recipe"] == replace(Recipe(), pattern="rubble", test_fields=7)
    assert courses["recipe"].fields.pallets == 3 and courses["command"].endswith("--pallets 3")
    assert "## the report" in capsys.readouterr().out


def test_bad_options_are_refused_before_any_work(
    tmp_path: Path, recipes: list[dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(OptionError, match="either --pattern or --pattern-mix"):
        run(["--work", str(tmp_path), "--pattern", "rubble", "--pattern-mix", "random=1", "--executor", "serial"])
    for bad in ("rubble=0", "foo=1", "random=x", ""):
        with pytest.raises(SystemExit):
            run(["--work", str(tmp_path), "--pattern-mix", bad])
        assert "error: argument --pattern-mix:" in capsys.readouterr().err.strip().splitlines()[-1]
    (tmp_path / "file").write_text("")
    with pytest.raises(SystemExit):
        run(["--work", str(tmp_path / "file")])
    assert recipes == []


def test_the_quick_experiment_through_planlearn(tmp_path: Path, recipes: list[dict[str, Any]]) -> None:
    """Through ``planlearn.cli.main.main`` once the lead has wired the command into cli/terrain.py."""
    from planlearn.cli.main import main

    try:
        build_parser().parse_args(["terrain", "experiment", "--work", str(tmp_path)])
    except SystemExit:
        pytest.skip("`terrain experiment` is not wired into cli/terrain.py yet")
    assert main(["terrain", "experiment", "--work", str(tmp_path), "--quick", "--executor", "serial"]) == 0
    assert recipes[0]["recipe"] == QUICK
