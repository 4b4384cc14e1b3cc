"""Terrain figures: height map with paths, the learned tree, the evaluation summary, the region layout — real PNGs of
sensible size, paths read from evaluate's JSON form, fields rebuilt from their recorded sources or their ids."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.learning.trees import model_to_json, save_model
from planlearn.terrain.world.stepfield import FieldConfig, generate, read_csv, write_csv
from planlearn.viz.region_plot import plot_region_layout
from planlearn.viz.terrain_plots import (
    field_from_id,
    field_of_entry,
    map_png_path,
    paths_from_evaluation,
    plot_evaluation_summary,
    plot_height_map,
    trace_paths,
    write_evaluation_plots,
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
    found = paths_from_evaluation(evaluation_json(csv))
    paths, outcomes = found[csv]
    assert set(paths) == {"tree", "instructor"} and paths["tree"].shape == (4, 3)
    assert outcomes == {"tree": "stuck", "instructor": "success"}
    assert field_from_id(csv) == read_csv(csv)
    assert field_from_id("random-s7") == generate("random", 7)
    assert field_from_id("perpendicular-hill-s2") == generate("perpendicular-hill", 2)
    assert field_from_id("no-such-thing") is None


def test_evaluation_plots_beside_the_json(tmp_path: Path, evaluation_json) -> None:
    csv = str(DATA / "random_seed0.csv")
    result = evaluation_json(csv)
    written = write_evaluation_plots(tmp_path / "eval.json", result)
    assert written == [tmp_path / "eval.summary.png", map_png_path(tmp_path / "eval.json", csv)]
    assert written[1].name == "eval.random_seed0.map.png"
    for p in written:
        assert min(png_size(p)) > 300
    assert png_size(plot_evaluation_summary(result, tmp_path / "s.png"))[0] > 600


def test_fields_rebuilt_from_a_recorded_source(tmp_path: Path) -> None:
    # format /2 records where each field came from, options included: no guessing from the id
    two_pallets = {"pattern": "random", "seed": 3, "config": {"pallets": 2, "max_units": 3}}
    rebuilt = field_of_entry({"field": "my-course", "source": two_pallets})
    assert rebuilt == generate("random", 3, FieldConfig(pallets=2, max_units=3)) and rebuilt.rows == 24
    (tmp_path / "sub").mkdir()
    write_csv(read_csv(DATA / "random_seed0.csv"), tmp_path / "sub" / "f.csv")
    entry = {"field": "f.csv", "source": {"csv": "f.csv", "post_width_m": 0.1}}
    assert field_of_entry(entry, tmp_path / "sub") == read_csv(DATA / "random_seed0.csv")  # relative to the JSON
    assert field_of_entry(entry, tmp_path) is None  # not there: skipped, not fatal
    assert field_of_entry({"field": "random-s7"}) == generate("random", 7)  # format /1: from the id
    with pytest.raises(InputError, match=r"eval\.json: field 'x': source has no 'seed'"):
        field_of_entry({"field": "x", "source": {"pattern": "random"}}, where="eval.json")
    with pytest.raises(InputError, match=r"field 'x': source.*unexpected keyword"):
        field_of_entry({"field": "x", "source": {"pattern": "random", "seed": 1, "config": {"rows": 3}}})
    stamped = {"pattern": "random", "seed": 7, "field_sha256": generate("random", 7).fingerprint()}
    assert field_of_entry({"field": "random-s7", "source": stamped}) == generate("random", 7)
    with pytest.raises(InputError, match=r"field 'random-s7': the terrain its source names now is not"):
        field_of_entry({"field": "random-s7", "source": stamped | {"field_sha256": "0" * 16}}, where="eval.json")


def test_recorded_paths_are_drawn_and_old_files_re_traced(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, evaluation_json
) -> None:
    import planlearn.viz.terrain_plots as plots
    from planlearn.cli import main
    from planlearn.io import atomic_write_json

    def no_rerun(*args: object, **kwargs: object) -> None:
        raise AssertionError("recorded paths must be drawn as they are, not re-run")

    recorded = evaluation_json("random-s0")
    with monkeypatch.context() as m:
        m.setattr(plots, "trace_paths", no_rerun)
        written = write_evaluation_plots(tmp_path / "new.json", recorded, trace=True)
    assert [p.name for p in written] == ["new.summary.png", "new.random-s0.map.png"]
    # a /1 file without paths: maps only with --trace, which re-runs the controllers it names
    old = evaluation_json("random-s0")
    old["fields"][0]["controllers"] = {
        name: {k: v for k, v in run.items() if k != "path"} | {"outcome": "failure", "reason": "stuck"}
        for name, run in (("always-forward", old["fields"][0]["controllers"]["tree"]),)
    }
    atomic_write_json(tmp_path / "old.json", old)
    assert [p.name for p in write_evaluation_plots(tmp_path / "old.json", old)] == ["old.summary.png"]
    assert main(["plot", "evaluation", str(tmp_path / "old.json"), "--trace"]) == 0
    assert png_size(tmp_path / "old.random-s0.map.png")[0] > 500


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
    traced = trace_paths(generate("random", 0), ("always-forward", "tree"), max_actions=3)
    assert set(traced.paths) == {"always-forward"}  # the tree needs a model: left out
    assert traced.paths["always-forward"].shape == (4, 3)
    assert np.all(np.diff(traced.paths["always-forward"][:, 0]) > 0)  # forward moves forward


def test_region_layout(tmp_path: Path) -> None:
    out = plot_region_layout(tmp_path / "regions.png")
    w, h = png_size(out)
    assert w > 500 and h > 500


@pytest.mark.parametrize("bad", [{"tree": {"class": "forward"}}, {}])
def test_tree_figure_of_a_single_leaf_or_nothing(tmp_path: Path, bad: dict) -> None:
    if not bad:
        with pytest.raises(KeyError):
            plot_tree(bad, tmp_path / "x.png")
        return
    obj = {"classes": ["forward"], **bad}
    obj["tree"]["distribution"] = {"forward": 5.0}
    assert png_size(plot_tree(obj, tmp_path / "leaf.png"))[0] >= 500
