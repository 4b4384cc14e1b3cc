"""Terrain figures: height map with paths, the learned tree, the evaluation summary, the region layout — real PNGs of
sensible size, paths read from evaluate's JSON form, fields rebuilt from their recorded sources or their ids."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.formats import FormatError
from planlearn.io import atomic_write_json
from planlearn.terrain.control.controllers import AlwaysForward
from planlearn.terrain.control.evaluation import Evaluation, FieldResult
from planlearn.terrain.learning.trees import model_to_json, save_model
from planlearn.terrain.world.stepfield import FieldConfig, generate, read_csv, write_csv
from planlearn.viz.region_plot import plot_region_layout
from planlearn.viz.terrain_plots import (
    evaluation_paths,
    field_of,
    map_png_path,
    plot_evaluation,
    plot_evaluation_summary,
    plot_height_map,
    trace_paths,
)
from planlearn.viz.tree_plots import plot_tree, write_tree_plot

DATA = Path(__file__).resolve().parents[1] / "data" / "fields"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_size(path: Path) -> tuple[int, int]:
    from PIL import Image

    assert path.read_bytes()[:8] == PNG_MAGIC
    with Image.open(path) as im:
        return im.size


def test_height_map_with_paths(tmp_path: Path) -> None:
    field = read_csv(DATA / "random_seed0.csv")
    paths = {
        "instructor": [(-0.6, 0.0, 0.0), (0.4, 0.1, 0.2), (1.5, 0.0, 0.0)],
        "tree": np.array([[-0.6, 0], [0.2, 0]]),
    }
    out = plot_height_map(field, tmp_path / "map.png", paths, outcomes={"instructor": "success", "tree": "stuck"})
    w, h = png_size(out)
    assert 700 <= w <= 1400 and 300 <= h <= 1200
    assert out.stat().st_size > 20_000
    # no paths at all is a plain height map
    assert png_size(plot_height_map(field, tmp_path / "bare.png"))[0] > 500


def test_paths_and_fields_from_an_evaluation(tmp_path: Path, evaluation_json) -> None:
    csv = str(DATA / "random_seed0.csv")
    found = evaluation_paths(Evaluation.from_json(evaluation_json(csv)))
    paths, outcomes = found[csv]
    assert set(paths) == {"tree", "instructor"} and paths["tree"].shape == (4, 3)
    assert outcomes == {"tree": "stuck", "instructor": "success"}


def test_evaluation_plots_beside_the_json(tmp_path: Path, evaluation_json) -> None:
    csv = str(DATA / "random_seed0.csv")
    result = Evaluation.from_json(evaluation_json(csv))
    written = plot_evaluation(result, tmp_path / "eval.json")
    assert written == [tmp_path / "eval.summary.png", map_png_path(tmp_path / "eval.json", csv)]
    assert written[1].name == "eval.random_seed0.map.png"
    for p in written:
        assert min(png_size(p)) > 300
    assert png_size(plot_evaluation_summary(result, tmp_path / "s.png"))[0] > 600


def test_fields_rebuilt_from_a_recorded_source(tmp_path: Path) -> None:
    # the record says where each field came from, options included: no guessing from the id
    def result(field_id: str, source: dict[str, object], sha: str = "") -> FieldResult:
        return FieldResult.from_json({"field": field_id, "source": source | {"field_sha256": sha}, "controllers": {}})

    two_pallets = {"pattern": "random", "seed": 3, "config": {"pallets": 2, "max_units": 3}}
    rebuilt = field_of(result("my-course", two_pallets))
    assert rebuilt == generate("random", 3, FieldConfig(pallets=2, max_units=3)) and rebuilt.rows == 24
    (tmp_path / "sub").mkdir()
    write_csv(read_csv(DATA / "random_seed0.csv"), tmp_path / "sub" / "f.csv")
    entry = result("f.csv", {"csv": "f.csv", "post_width_m": 0.1})
    assert field_of(entry, tmp_path / "sub") == read_csv(DATA / "random_seed0.csv")  # relative to the JSON
    assert field_of(entry, tmp_path) is None  # not there: skipped, not fatal
    with pytest.raises(FormatError, match=r"field 'x': source has no 'seed'"):
        result("x", {"pattern": "random"})
    with pytest.raises(FormatError, match=r"field 'x': source.*unexpected keyword"):
        result("x", {"pattern": "random", "seed": 1, "config": {"rows": 3}})
    stamped = result("random-s7", {"pattern": "random", "seed": 7}, generate("random", 7).fingerprint())
    assert field_of(stamped) == generate("random", 7)
    with pytest.raises(InputError, match=r"eval\.json: field 'random-s7': the terrain its source names now is not"):
        field_of(result("random-s7", {"pattern": "random", "seed": 7}, "0" * 16), where="eval.json")


def test_recorded_paths_are_drawn_as_they_are(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, evaluation_json,
                                              capsys) -> None:  # fmt: skip
    import planlearn.viz.terrain_plots as plots
    from planlearn.cli.main import main

    def no_rerun(*args: object, **kwargs: object) -> None:
        raise AssertionError("recorded paths must be drawn as they are, not re-run")

    recorded = Evaluation.from_json(evaluation_json("random-s0"))
    with monkeypatch.context() as m:
        m.setattr(plots, "trace_paths", no_rerun)
        written = plot_evaluation(recorded, tmp_path / "new.json")
    assert [p.name for p in written] == ["new.summary.png", "new.random-s0.map.png"]
    recorded.save(tmp_path / "new.json")
    assert main(["plot", "evaluation", str(tmp_path / "new.json"), "--trace"]) == 2
    assert "--trace is gone" in capsys.readouterr().err


def test_tree_figure_from_model_and_json(tmp_path: Path, small_tree) -> None:
    model = small_tree
    assert model.n_leaves >= 5
    out = plot_tree(model, tmp_path / "tree.png", max_depth=None)
    w, h = png_size(out)
    assert w >= 600 and h >= 300 and out.stat().st_size > 15_000
    save_model(model, tmp_path / "model.json")
    from_json = plot_tree(tmp_path / "model.json", tmp_path / "from_json.png", max_depth=None)
    assert png_size(from_json) == (w, h)  # the JSON form draws the same figure
    assert write_tree_plot(tmp_path / "model.json") == tmp_path / "model.tree.png"
    shallow = plot_tree(model_to_json(model), tmp_path / "shallow.png", max_depth=1)
    assert png_size(shallow)[0] < w  # cut at depth 1: at most two leaves wide


def test_trace_paths_runs_the_controllers(tmp_path: Path) -> None:
    traced = trace_paths(generate("random", 0), [AlwaysForward()], max_actions=3)
    assert set(traced.paths) == {"always-forward"}
    assert traced.paths["always-forward"].shape == (4, 3)
    assert np.all(np.diff(traced.paths["always-forward"][:, 0]) > 0)  # forward moves forward


def test_region_layout(tmp_path: Path) -> None:
    out = plot_region_layout(tmp_path / "regions.png")
    w, h = png_size(out)
    assert w > 500 and h > 500


def test_tree_figure_of_a_single_leaf(tmp_path: Path) -> None:
    leaf = {"class": "forward", "distribution": {"forward": 5.0}}
    obj = {"format": "planlearn.terrain.tree/1", "learner": "sklearn", "input_dtype": "float32", "feature_names": [],
           "classes": ["forward"], "tree": leaf}  # fmt: skip
    assert png_size(plot_tree(obj, tmp_path / "leaf.png"))[0] >= 500


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        ({}, r"m\.json: not a planlearn tree model"),
        ({"classes": ["forward"], "tree": {"class": "forward"}}, r"m\.json: not a planlearn tree model"),
        ({"format": "planlearn.terrain.evaluation/2", "fields": []}, r"m\.json: not a planlearn tree model"),
    ],
)
def test_tree_figure_of_something_else_is_refused(tmp_path: Path, bad: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        plot_tree(bad, tmp_path / "x.png", where="m.json")
    atomic_write_json(tmp_path / "m.json", bad)
    with pytest.raises(InputError, match=match):
        plot_tree(tmp_path / "m.json", tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_tree_figure_of_a_model_with_an_absurd_value_is_refused(tmp_path: Path, small_tree) -> None:
    obj = model_to_json(small_tree)
    obj["tree"]["missing"] = "sideways"
    atomic_write_json(tmp_path / "model.json", obj)
    with pytest.raises(InputError, match=r"model\.json: tree\.missing: expected \"left\" or \"right\""):
        plot_tree(tmp_path / "model.json", tmp_path / "x.png")


def test_a_tree_at_the_depth_limit_is_drawn_cut(tmp_path: Path) -> None:
    node: dict = {"class": "forward", "distribution": {"forward": 1.0}}
    for _ in range(500):  # the deepest a model may be: drawing it (recursively) stays within Python's stack
        node = {"class": "forward", "feature": "a", "threshold": 0.5, "missing": "left", "left": node,
                "right": {"class": "back", "distribution": {"back": 1.0}}, "distribution": {}}  # fmt: skip
    obj = {"format": "planlearn.terrain.tree/1", "learner": "sklearn", "input_dtype": "float32", "feature_names": ["a"],
           "classes": ["back", "forward"], "tree": node}  # fmt: skip
    assert png_size(plot_tree(obj, tmp_path / "deep.png", max_depth=3))[0] >= 500


def test_plot_commands_refuse_the_wrong_kind_of_json(tmp_path: Path, capsys, evaluation_json, small_tree) -> None:
    from planlearn.cli.main import main

    gait = {"config": {"target_m": 0.5}, "attempts": [{"seed": 0, "success": True, "trials": 1, "distances_m": [1.0]}]}
    atomic_write_json(tmp_path / "gait.json", gait)
    atomic_write_json(tmp_path / "eval.json", evaluation_json("random-s0"))
    save_model(small_tree, tmp_path / "model.json")
    cases = [
        (["plot", "evaluation", "gait.json"], r'gait\.json: is not an evaluation .*\(expected "format": '),
        (["plot", "evaluation", "model.json"], r"model\.json: is not an evaluation"),
        (["plot", "gait", "eval.json"], r'eval\.json: not a gait experiment JSON \(expected "config" and "attempts"'),
        (["plot", "gait", "model.json"], r"model\.json: not a gait experiment JSON"),
        (["plot", "tree", "eval.json"], r'eval\.json: not a planlearn tree model \(expected "format": '),
        (["plot", "tree", "gait.json"], r"gait\.json: not a planlearn tree model"),
    ]
    for args, match in cases:
        args[-1] = str(tmp_path / args[-1])
        assert main(args) != 0, args
        err = capsys.readouterr().err
        assert re.search(match, err) and "Traceback" not in err, (args, err)
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda r: r.pop("fields"), r"e\.json: is not an evaluation .*missing key 'fields'"),
        (lambda r: r["fields"][0].pop("controllers"), r"e\.json: is not an evaluation .*missing key 'controllers'"),
        (lambda r: r["fields"][0]["controllers"]["tree"].update(path=[1, 2]),
         r"e\.json: is not an evaluation .*field 'random-s0': a pose is \[x, y, yaw\], got 1"),
        (lambda r: r["fields"][0]["controllers"]["tree"].update(actions=-1),
         r"e\.json: is not an evaluation .*field 'random-s0': actions is a whole number ≥ 0, got -1"),
        (lambda r: r["fields"][0]["controllers"].pop("tree"),
         r"e\.json: is not an evaluation .*field 'random-s0' has no run of tree"),
    ],
)  # fmt: skip
def test_evaluation_json_without_what_the_figures_read(tmp_path: Path, evaluation_json, mutate, match: str) -> None:
    result = evaluation_json("random-s0")
    atomic_write_json(tmp_path / "ok.json", result)
    Evaluation.load(tmp_path / "ok.json")  # valid as the fixture has it
    mutate(result)
    atomic_write_json(tmp_path / "e.json", result)
    with pytest.raises(InputError, match=match):
        Evaluation.load(tmp_path / "e.json")


def test_files_planlearn_wrote_with_nan_still_plot(tmp_path: Path, evaluation_json, capsys) -> None:
    """atomic_write_json writes NaN as ``NaN`` (a pose after a physics failure, an attempt that ran no trials): the
    plot commands read planlearn's own files as written, while foreign JSON stays strict (tests/test_io.py)."""
    from planlearn.cli.main import main

    record = evaluation_json("random-s0")
    record["fields"][0]["controllers"]["tree"]["path"][-1] = [float("nan")] * 3
    record["summary"]["tree"]["mean_distance_m"] = float("nan")
    atomic_write_json(tmp_path / "eval.json", record)
    assert "NaN" in (tmp_path / "eval.json").read_text()
    assert main(["plot", "evaluation", str(tmp_path / "eval.json")]) == 0, capsys.readouterr().err
    no_trial = {"seed": 0, "success": False, "trials": 0, "distances_m": [], "best_distance_m": float("-inf"),
                "best_params": {}, "mass_scale": 1.0, "friction_scale": 1.0, "wall_time_s": 0.0}  # fmt: skip
    gait = {"config": {"target_m": 0.5}, "attempts": [no_trial]}
    atomic_write_json(tmp_path / "gait.json", gait)
    assert main(["plot", "gait", str(tmp_path / "gait.json")]) == 0, capsys.readouterr().err
