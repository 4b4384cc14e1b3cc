"""The terrain sub-commands, run through a parser built the way ``planlearn.cli`` builds its own."""

import pytest

from planlearn.cli.main import build_parser
from planlearn.errors import InputError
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
