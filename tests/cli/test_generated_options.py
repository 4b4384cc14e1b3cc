"""The commands whose options are generated from a config: every field is an option of its command (or omitted on
purpose), every option's help shows its default, and a value given on the command line reaches the config."""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Iterable
from pathlib import Path

import pytest

from parsers import subcommand
from planlearn.cli import interop
from planlearn.cli.config_options import ConfigOptions
from planlearn.cli.main import build_parser, shown_default
from planlearn.config import bounds_of
from planlearn.interop.heightmap import HeightMapConfig
from planlearn.interop.pointcloud import ReconstructConfig


def flags(options: ConfigOptions) -> dict[str, tuple[ConfigOptions, str]]:
    """The options a view of a config generates (its nested configs' too), each with its view and field."""
    out: dict[str, tuple[ConfigOptions, str]] = {}
    for f in dataclasses.fields(options.config):
        if f.name in options.omit:
            continue
        out |= flags(options.nested[f.name]) if f.name in options.nested else {options.flag(f.name): (options, f.name)}
    return out


def assert_generated(parser: argparse.ArgumentParser, views: Iterable[ConfigOptions], omitted: set[str]) -> None:
    """Every field of the views' config is an option of ``parser`` but those ``omitted`` (each view omits only those,
    or what another view has), and each option's help shows its default (an inherited one, where it comes from)."""
    views = list(views)
    config = views[0].config
    generated = {flag: where for v in views for flag, where in flags(v).items()}
    every = {v.flag(f.name) for v in views for f in dataclasses.fields(config) if f.name not in v.nested}
    expected = every - {views[0].flag(n) for n in omitted}
    assert expected <= set(generated), sorted(expected - set(generated))
    actions = {s: a for a in parser._actions for s in a.option_strings}
    assert set(generated) <= set(actions), sorted(set(generated) - set(actions))
    formatter = parser._get_formatter()
    for flag, (view, name) in sorted(generated.items()):
        action = actions[flag]
        text = formatter._get_help_string(action) or ""
        inherited = view.inherit_help if isinstance(view.inherit_help, str) else view.inherit_help.get(name)
        shown = inherited if name in view.inherit else shown_default(action)
        assert action.help and f"(default: {shown})" in text, (flag, text)


# ---- terrain import-png, export-png, import-ply ----------------------------------------------------------------
def test_every_height_map_and_reconstruction_setting_is_an_option() -> None:
    assert_generated(subcommand("terrain", "import-png"), [interop.HEIGHTMAP_OPTIONS], set())
    assert_generated(subcommand("terrain", "import-ply"), [interop.RECONSTRUCT_OPTIONS], set())
    # export-png writes an image: what reading one needs (the height range, the reduction, the unit) is not asked
    export = interop._only(interop.HEIGHTMAP_OPTIONS, *interop.EXPORT_FIELDS)
    assert_generated(subcommand("terrain", "export-png"), [export], set(export.omit))
    assert export.omit == {"min_height_m", "max_height_m", "unit_m", "reduce"}
    text = " ".join(subcommand("terrain", "export-png").format_help().split())
    assert "--height-scale-m X Metres per grey level." in text and "(default: 0.001)" in text


def test_the_height_map_options_reach_the_config() -> None:
    parser = subcommand("terrain", "import-png")
    given = ["m.png", "--out", "f.csv", "--max-height-m", "0.3", "--min-height-m", "0.05", "--pixels-per-post", "2",
             "--reduce", "max", "--orientation", "rows", "--unit-m", "0.05", "--post-width-m", "0.2"]  # fmt: skip
    assert interop.import_png_config(parser.parse_args(given)) == HeightMapConfig(
        post_width_m=0.2, pixels_per_post=2, min_height_m=0.05, max_height_m=0.3, unit_m=0.05, reduce="max",
        orientation="rows",
    )  # fmt: skip
    cubic = parser.parse_args(["m.png", "--out", "f.csv", "--height-scale-m", "0.002", "--cubic", "full"])
    assert interop.import_png_config(cubic) == HeightMapConfig(height_scale_m=0.002, unit_m=0.1)
    assert interop.import_png_config(parser.parse_args(["m.png", "--out", "f.csv", "--height-scale-m", "1"])) == (
        HeightMapConfig(height_scale_m=1.0)
    ), "unset options are the config's defaults"


@pytest.mark.parametrize(
    "argv",
    [["--out", "f.csv"], ["--out", "f.csv", "--height-scale-m", "1", "--max-height-m", "2"],
     ["--out", "f.csv", "--height-scale-m", "1", "--unit-m", "0.1", "--cubic", "half"]],
)  # fmt: skip
def test_one_height_scale_and_one_unit(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        subcommand("terrain", "import-png").parse_args(["m.png", *argv])
    assert "error: " in capsys.readouterr().err


def test_the_reconstruction_options_reach_the_config() -> None:
    parser = subcommand("terrain", "import-ply")
    base = ["c.ply", "--out", "f.csv", "--rows", "2", "--cols", "3"]
    given = ["--percentile", "90", "--inner-fraction", "0.8", "--min-points", "5", "--fill", "floor",
             "--unit-m", "0.05"]  # fmt: skip
    expected = ReconstructConfig(percentile=90.0, inner_fraction=0.8, min_points=5, fill="floor", unit_m=0.05)
    assert interop.reconstruct_config(parser.parse_args([*base, *given])) == expected
    cubic = interop.reconstruct_config(parser.parse_args([*base, "--cubic", "half", "--post-width-m", "0.2"]))
    assert cubic == ReconstructConfig(unit_m=0.1)
    assert interop.reconstruct_config(parser.parse_args(base)) == ReconstructConfig()


def test_the_export_options_reach_the_image(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from PIL import Image

    from planlearn.cli.main import main
    from planlearn.terrain.world.stepfield import generate, write_csv

    write_csv(generate("random", 0), tmp_path / "f.csv")
    argv = ["terrain", "export-png", str(tmp_path / "f.csv"), "--out", str(tmp_path / "f.png"), "--height-scale-m",
            "0.002", "--pixels-per-post", "2", "--orientation", "rows"]  # fmt: skip
    assert main(argv) == 0
    assert "0.002 m per grey level" in capsys.readouterr().out
    with Image.open(tmp_path / "f.png") as image:
        assert image.size == (24, 24)  # 12 × 12 posts of 2 × 2 pixels


@pytest.mark.parametrize(("config", "base"), [(HeightMapConfig, {"height_scale_m": 0.001}), (ReconstructConfig, {})])
def test_the_knob_bounds_are_what_the_config_refuses(config: type, base: dict[str, float]) -> None:
    """The bounds the options show and check are the config's own checks (which keep their own messages)."""
    for f in dataclasses.fields(config):
        bounds = bounds_of(f)
        if bounds is None or bounds.choices is not None:
            continue
        kwargs = {"max_height_m": 1.0} if f.name == "height_scale_m" else dict(base)
        outside = [v for v in (bounds.above, None if bounds.low is None else bounds.low - 1,
                               None if bounds.high is None else bounds.high + 1) if v is not None]  # fmt: skip
        assert outside, f.name
        for value in outside:
            with pytest.raises(ValueError):
                config(**{**kwargs, f.name: value})


# ---- the video options of every filming command -------------------------------------------------------------
FILMING = [("gait", "video"), ("gait", "learn"), ("gait", "experiment"), ("terrain", "video"), ("terrain", "evaluate")]


@pytest.mark.parametrize("names", FILMING)
def test_every_video_setting_is_an_option_of_every_filming_command(names: tuple[str, str]) -> None:
    from planlearn.cli.options import VIDEO_OPTIONS

    parser = subcommand(*names)
    assert_generated(parser, [VIDEO_OPTIONS], set())
    assert {"--video-size", "--video-fps", "--no-shadows", "--no-caption"} <= {
        s for a in parser._actions for s in a.option_strings
    }, "the spellings users' scripts have used"


def test_the_video_options_reach_the_config() -> None:
    from planlearn.cli.options import video_config
    from planlearn.viz.video import VideoConfig

    parser = subcommand("gait", "video")
    given = ["--out", "x.mp4", "--video-width", "320", "--video-height", "240", "--video-fps", "12", "--no-shadows",
             "--video-shadow-size", "512", "--no-video-reflections", "--no-caption", "--video-hold-end-s", "0.5",
             "--video-crf", "18"]  # fmt: skip
    assert video_config(parser.parse_args(given)) == VideoConfig(
        width=320, height=240, fps=12.0, shadows=False, shadow_size=512, reflections=False, caption=False,
        hold_end_s=0.5, crf=18,
    )  # fmt: skip
    assert video_config(parser.parse_args(["--out", "x.mp4"])) == VideoConfig()
    sized = video_config(parser.parse_args(["--out", "x.mp4", "--video-size", "800x600", "--video-fps", "5"]))
    assert sized == VideoConfig(width=800, height=600, fps=5.0), "--video-size: the width and the height at once"


# ---- gait compare ---------------------------------------------------------------------------------------------
def test_every_comparison_setting_is_an_option_of_gait_compare() -> None:
    from planlearn.cli.gait_compare import COMPARE_OPTIONS

    # the gait configuration's options are the gait commands' own (--robot, the plan's, the trial's)
    assert_generated(subcommand("gait", "compare"), [COMPARE_OPTIONS], {"gait"})
    assert COMPARE_OPTIONS.omit == {"gait"}
    text = " ".join(subcommand("gait", "compare").format_help().split())
    assert "(any of hill-climb, random, cma-es, tpe, gp, tpe-centred) (default: hill-climb random cma-es tpe" in text


def test_the_comparison_options_reach_the_config() -> None:
    from planlearn.cli.gait_compare import compare_config
    from planlearn.gait.learning.config import CompareConfig

    parser = subcommand("gait", "compare")
    given = ["--optimizers", "random", "tpe", "random", "--spaces", "box", "--max-trials", "40", "--target-m", "0.2"]
    config = compare_config(parser.parse_args(given))
    assert (config.optimizers, config.spaces, config.max_trials) == (("random", "tpe"), ("box",), 40), "each once"
    assert config.gait.hill.max_trials == 40 and config.gait.target_m == 0.2
    default = compare_config(parser.parse_args([]))
    declared = CompareConfig.__dataclass_fields__
    assert default.optimizers == declared["optimizers"].default and default.spaces == declared["spaces"].default
    assert default.max_trials == 150


# ---- terrain experiment -------------------------------------------------------------------------------------
def test_every_recipe_setting_is_an_option_of_terrain_experiment() -> None:
    from planlearn.cli.terrain_experiment import RECIPE_OPTIONS

    # the learners' hyperparameters (JSON objects) and the searches (configs of their own) are set in Python
    omitted = {"sklearn", "j48", "instructor", "dagger", "failure_dagger"}
    assert RECIPE_OPTIONS.omit == omitted
    parser = subcommand("terrain", "experiment")
    assert_generated(parser, [RECIPE_OPTIONS], omitted)
    text = " ".join(parser.format_help().split())
    assert "(default: 400; --quick 12, 11 with --pattern-mix)" in text and "--cv-folds INT" in text
    assert "Rows of posts in one pallet, along the course. [a whole number from 1 to 1000] (default: 12)" in text


def test_the_recipe_options_reach_the_recipe_on_its_base() -> None:
    from planlearn.cli.terrain_experiment import experiment_command, experiment_recipe
    from planlearn.terrain.cloning.experiment import QUICK, QUICK_MIX, Recipe, _by_hand
    from planlearn.terrain.world.sources import PatternMix
    from planlearn.terrain.world.stepfield import FieldConfig

    parser = subcommand("terrain", "experiment")
    args = parser.parse_args(["--work", "w", "--quick", "--train-fields", "20", "--cols", "10", "--cubic", "full",
                              "--cv-folds", "2", "--dagger-seed", "7", "--test-fields", "4"])  # fmt: skip
    recipe = experiment_recipe(args)
    assert recipe == dataclasses.replace(QUICK, train_fields=20, fields=FieldConfig(cols=10, cubic="full"), cv_folds=2,
                                         dagger_seed=7)  # fmt: skip
    command_line = "planlearn terrain experiment --work w --quick --cols 10 --cubic full --train-fields 20"
    assert experiment_command(args) == f"{command_line} --dagger-seed 7 --cv-folds 2", "what differs from --quick"
    assert all(" --cols 10 --cubic full" in line for line in _by_hand(recipe, 4)), "the stages by hand, the same fields"
    mixed = experiment_recipe(parser.parse_args(["--work", "w", "--quick", "--pattern-mix", "random=1,valley=1"]))
    assert mixed == dataclasses.replace(QUICK_MIX, mix=PatternMix.parse("random=1,valley=1"))
    assert experiment_recipe(parser.parse_args(["--work", "w"])) == Recipe()


@pytest.mark.parametrize(
    ("argv", "expected"),
    [(["--train-fields", "0"], "--train-fields: expected a whole number from 1 to 100000"),
     (["--dagger-rounds", "1001"], "--dagger-rounds: expected a whole number from 0 to 1000"),
     (["--cubic", "third"], "--cubic: invalid choice")],
)  # fmt: skip
def test_a_bad_recipe_value_is_refused_naming_the_option(
    argv: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        subcommand("terrain", "experiment").parse_args(["--work", "w", *argv])
    assert expected in capsys.readouterr().err


def test_recipe_fields_beyond_the_limits_are_one_line() -> None:
    from planlearn.cli.terrain_experiment import experiment_recipe
    from planlearn.errors import OptionError

    with pytest.raises(OptionError, match="--pallets, --rows-per-pallet"):
        experiment_recipe(subcommand("terrain", "experiment").parse_args(["--work", "w", "--pallets", "100"]))


# ---- the tree learners' hyperparameters (terrain train, terrain dagger) -------------------------------------------
@pytest.mark.parametrize("name", ["train", "dagger"])
def test_every_learner_setting_is_an_option_of_the_training_commands(name: str) -> None:
    from planlearn.cli.options import J48_OPTIONS, SKLEARN_OPTIONS

    parser = subcommand("terrain", name)
    assert_generated(parser, [SKLEARN_OPTIONS], set(SKLEARN_OPTIONS.omit))
    assert_generated(parser, [J48_OPTIONS], set(J48_OPTIONS.omit))


def test_the_learner_options_reach_the_learner() -> None:
    from planlearn.cli.options import learner_params
    from planlearn.terrain.learning.learners import LEARNERS

    base = ["terrain", "train", "--data", "x.csv", "--out", "m.json"]
    parser = build_parser()
    name, params = learner_params(parser.parse_args([*base, "--min-samples-leaf", "7", "--ccp-alpha", "0.01"]))
    assert (name, params) == ("sklearn", {"min_samples_leaf": 7, "ccp_alpha": 0.01})
    assert LEARNERS[name](**params).min_samples_leaf == 7
    # J48's -M is the shared --min-samples-leaf; its confidence its own option
    j48 = parser.parse_args([*base, "--learner", "j48", "--min-samples-leaf", "9", "--confidence", "0.1"])
    assert learner_params(j48) == ("j48", {"confidence": 0.1, "min_instances": 9})


@pytest.mark.parametrize(
    ("argv", "expected"),
    [(["--min-samples-leaf", "0"], "from 1 to"), (["--ccp-alpha", "-0.5"], "from 0 to 10"),
     (["--ccp-alpha", "1e300"], "from 0 to 10"), (["--confidence", "1"], "< 1")],
)  # fmt: skip
def test_a_learner_setting_out_of_range_is_one_line(
    argv: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(["terrain", "train", "--data", "x.csv", "--out", "m.json", *argv])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert argv[0] in err and expected in err, err


def test_a_learner_made_in_python_is_checked_too() -> None:
    from planlearn.terrain.learning.j48 import J48Learner
    from planlearn.terrain.learning.learners import SklearnTreeLearner

    with pytest.raises(ValueError, match="min_samples_leaf must be"):
        SklearnTreeLearner(min_samples_leaf=0)
    with pytest.raises(ValueError, match="class_weight must be"):
        SklearnTreeLearner(class_weight="heavy")
    with pytest.raises(ValueError, match="confidence must be"):
        J48Learner(confidence=1.5)


# ---- terrain scan-ply ----------------------------------------------------------------------------------------
def test_every_scan_setting_is_an_option_of_scan_ply() -> None:
    from planlearn.cli.interop import SCAN_OPTIONS

    assert_generated(subcommand("terrain", "scan-ply"), [SCAN_OPTIONS], set())


@pytest.mark.parametrize("argv", [["--per-side", "100000"], ["--standoff-m", "1e300"], ["--noise-sd-m", "-1"]])
def test_a_scan_setting_out_of_range_is_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(["terrain", "scan-ply", "f.csv", "--out", "c.ply", *argv])
    assert argv[0] in capsys.readouterr().err.strip().splitlines()[-1]


def test_a_scan_that_sees_none_of_the_field_is_refused_and_writes_nothing(tmp_path: Path) -> None:
    from planlearn.errors import PlanlearnError
    from planlearn.terrain.world.stepfield import FieldConfig, generate, write_csv

    src, out = tmp_path / "f.csv", tmp_path / "c.ply"
    write_csv(generate("random", 2, FieldConfig()), src)
    args = build_parser().parse_args(["terrain", "scan-ply", str(src), "--out", str(out), "--per-side", "1",
                                      "--standoff-m", "1.8", "--seed", "4"])  # fmt: skip
    with pytest.raises(PlanlearnError, match=r"saw none of the field from 4 poses 1\.8 m off"):
        args.handler(args)
    assert not out.exists()
