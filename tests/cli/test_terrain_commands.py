"""The terrain sub-commands, run through a parser built the way ``planlearn.cli`` builds its own."""

import json

import pytest

from planlearn.cli.main import build_parser
from planlearn.errors import InputError, OptionError
from planlearn.sim import load_model
from planlearn.terrain.world.stepfield import FieldConfig, generate, read_csv


def run(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    return int(args.handler(args))


def test_generate_writes_the_seeded_field(tmp_path, capsys) -> None:
    out = tmp_path / "field.csv"
    assert run(["terrain", "generate", "--pattern", "random", "--seed", "5", "--pallets", "2", "--out", str(out)]) == 0
    assert read_csv(out) == generate("random", 5, FieldConfig(pallets=2))
    assert "24 × 12 posts" in capsys.readouterr().out
    mixed = tmp_path / "mixed.csv"
    run(
        [
            "terrain",
            "generate",
            "--pattern",
            "flat",
            "pinnacle",
            "--pallets",
            "2",
            "--cubic",
            "full",
            "--out",
            str(mixed),
        ]
    )
    assert read_csv(mixed) == generate(["flat", "pinnacle"], 0, FieldConfig(pallets=2, cubic="full"))
    with pytest.raises(SystemExit):
        run(["terrain", "generate", "--pattern", "moon", "--out", str(out)])


def test_export_scene_and_bad_field(tmp_path) -> None:
    field = tmp_path / "field.csv"
    run(["terrain", "generate", "--pattern", "valley", "--out", str(field)])
    assert run(["terrain", "export-scene", str(field), "--out", str(tmp_path / "scene")]) == 0
    load_model(tmp_path / "scene" / "scene.xml")
    bad = tmp_path / "bad.csv"
    bad.write_text("0.1,0.1\n0.1\n")
    with pytest.raises(InputError, match=r"bad\.csv:2: ragged row"):
        run(["terrain", "export-scene", str(bad), "--out", str(tmp_path / "x")])


def test_calibrate_forward_only(capsys) -> None:
    assert run(["terrain", "calibrate", "--count", "2", "--workers", "1"]) == 0
    assert "always-forward fails" in capsys.readouterr().out


def test_evaluate_drives_in_a_world_with_a_reality_gap(tmp_path, capsys, toy_fields) -> None:
    (field,) = toy_fields(tmp_path, 1)
    out = tmp_path / "gap.json"
    gap = [
        "--world-friction-scale",
        "0.8",
        "--world-mass-scale",
        "1.15",
        "--actuation-noise",
        "0.05",
        "--world-seed",
        "2",
    ]
    argv = ["terrain", "evaluate", "--fields", field, "--controllers", "always-forward", "--workers", "1", "--quiet"]
    assert run([*argv, *gap, "--json", str(out), "--no-plots"]) == 0
    assert "Reality gap: world friction × 0.8, rover mass × 1.15, actuation noise 5%" in capsys.readouterr().out
    world = json.loads(out.read_text())["world"]
    assert world == {"friction_scale": 0.8, "mass_scale": 1.15, "actuation_noise": 0.05, "seed": 2}
    assert run(argv) == 0 and "Reality gap" not in capsys.readouterr().out, "the defaults are the nominal world"


@pytest.mark.parametrize(
    ("option", "value", "expected"),
    [("--world-friction-scale", "12", "a number from 0.1 to 10"), ("--world-mass-scale", "0.05", "a number from"),
     ("--actuation-noise", "1.5", "a number from 0 to 1"), ("--world-friction-scale", "0", "a number from 0.1 to 10"),
     ("--world-mass-scale", "nan", "a number from 0.1 to 10"), ("--actuation-noise", "-0.1", "a number from 0 to 1"),
     ("--actuation-noise", "inf", "a number from 0 to 1"), ("--world-seed", "-1", "a whole number from 0 to")],
)  # fmt: skip
def test_evaluate_refuses_worlds_out_of_bounds(option: str, value: str, expected: str, capsys) -> None:
    with pytest.raises(SystemExit):
        run(["terrain", "evaluate", "--count", "1", option, value])
    assert f"argument {option}: expected {expected}" in capsys.readouterr().err


def test_evaluate_refuses_to_film_a_world_it_cannot_film(tmp_path) -> None:
    with pytest.raises(OptionError, match="--video films the nominal world"):
        run(["terrain", "evaluate", "--count", "1", "--actuation-noise", "0.05", "--video", str(tmp_path / "v.mp4")])


def test_evaluate_takes_the_envisaging_rovers_settings_and_records_them(tmp_path, toy_fields) -> None:
    (field,) = toy_fields(tmp_path, 1)
    out = tmp_path / "envisage.json"
    argv = ["terrain", "evaluate", "--fields", field, "--controllers", "envisage", "--workers", "1", "--quiet",
            "--envisage-budget", "2", "--envisage-deadline-s", "30", "--envisage-unknown", "floor",
            "--envisage-prior", "none", "--envisage-act-k", "2", "--no-envisage-identify", "--json", str(out),
            "--envisage-goal-lookahead", "0", "--no-envisage-carve", "--envisage-partial-side-margin-m", "0.1",
            "--envisage-lazy", "--envisage-lazy-budget", "9", "--envisage-partial-side-heading",
            "--no-plots"]  # fmt: skip
    assert run(argv) == 0
    result = json.loads(out.read_text())
    settings = result["envisage"]
    assert (settings["budget"], settings["deadline_s"], settings["unknown"], settings["prior"], settings["act_k"]) == (
        2, 30.0, "floor", "none", 2)  # fmt: skip
    assert settings["identify"] is None
    assert settings["goal_lookahead"] == 0 and settings["map"]["carve"] is False
    assert settings["partial_side_margin_m"] == 0.1 and settings["partial_side_heading"] is True
    assert settings["lazy"] is True and settings["lazy_budget"] == 9
    (run_,) = [f["controllers"]["envisage"] for f in result["fields"]]
    assert run_["decisions"] >= 1 and max(run_["simulated_actions"]) <= 9, "the budget reached the rover"


def test_evaluate_without_envisage_records_no_envisage_settings(tmp_path, toy_fields) -> None:
    (field,) = toy_fields(tmp_path, 1)
    out = tmp_path / "forward.json"
    argv = ["terrain", "evaluate", "--fields", field, "--controllers", "always-forward", "--workers", "1", "--quiet"]
    assert run([*argv, "--json", str(out), "--no-plots"]) == 0
    assert "envisage" not in json.loads(out.read_text())
