"""instruct → train → evaluate through the command line, on toy fields; the evaluation's JSON schema, its recorded
paths (which replay to the same outcomes), the figures beside it and the videos of --video."""

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from planlearn.cli.main import build_parser
from planlearn.errors import InputError, OptionError
from planlearn.terrain.control.controllers import DEFAULT_CONTROLLERS
from planlearn.terrain.control.evaluation import FORMAT
from planlearn.terrain.learning.trees import load_model
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.stepfield import read_csv


def run(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)
    return int(args.handler(args))


@pytest.fixture(scope="module")
def trained(tmp_path_factory, toy_fields):
    d = tmp_path_factory.mktemp("pipeline")
    fields = toy_fields(d, 4)
    examples, model = d / "examples.csv", d / "model.json"
    assert run(["terrain", "instruct", "--fields", *fields, "--out", str(examples), "--budget", "40", "--quiet"]) == 0
    assert run(["terrain", "train", "--data", str(examples), "--out", str(model), "--cv", "2"]) == 0
    return d, fields, examples, model


def test_train_prints_rules_and_saves_json(trained, capsys) -> None:
    d, _, examples, model = trained
    run(["terrain", "train", "--data", str(examples), "--out", str(d / "again.json"), "--cv", "0"])
    out = capsys.readouterr().out
    assert "→ forward" in out and "sklearn tree:" in out and "leaves" in out and "depth" in out
    first, again = load_model(model), load_model(d / "again.json")
    assert first.feature_names == again.feature_names and first.n_leaves == again.n_leaves, "training is seeded"
    bad = d / "bad.csv"
    bad.write_text(examples.read_text().splitlines()[0] + "\nfield,0,1\n")
    with pytest.raises(InputError, match=r"bad\.csv:2:"):
        run(["terrain", "train", "--data", str(bad), "--out", str(d / "x.json")])


@pytest.fixture(scope="module")
def evaluated(trained):
    """One evaluate run of every controller on two toy fields, figures included: (JSON path, its data, stdout)."""
    d, fields, _, model = trained
    results = d / "results.json"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = run(["terrain", "evaluate", "--model", str(model), "--fields", *fields[:2], "--json", str(results),
                    "--budget", "40", "--workers", "1", "--quiet"])  # fmt: skip
    assert code == 0
    return results, json.loads(results.read_text()), out.getvalue()


def test_evaluate_writes_the_schema(trained, evaluated) -> None:
    _, fields, _, _ = trained
    _, data, table = evaluated
    assert "| controller | success |" in table and "| tree |" in table and "| random |" in table
    assert data["format"] == FORMAT == "planlearn.terrain.evaluation/2"
    assert data["controllers"] == list(DEFAULT_CONTROLLERS)
    assert [f["field"] for f in data["fields"]] == fields[:2]
    for f in data["fields"]:
        sha = read_csv(f["field"]).fingerprint()
        assert f["source"] == {"csv": f["field"], "post_width_m": 0.1, "field_sha256": sha}
        for name in DEFAULT_CONTROLLERS:
            r = f["controllers"][name]
            assert r["outcome"] in ("success", "failure") and isinstance(r["reason"], str)
            assert isinstance(r["actions"], int) and isinstance(r["distance_m"], float)
    assert data["fields"][0]["controllers"]["instructor"]["outcome"] == "success"
    assert "decision_ms" in data["fields"][0]["controllers"]["tree"]
    for name in DEFAULT_CONTROLLERS:
        s = data["summary"][name]
        assert {"success_rate", "failures", "mean_actions", "successes", "fields"} <= set(s)


def _rounded(pose) -> list[float]:
    return [round(pose.x_m, 4), round(pose.y_m, 4), round(pose.yaw_rad, 4)]


def test_evaluate_records_paths_that_replay_to_the_same_outcome(evaluated) -> None:
    _, data, _ = evaluated
    moved = 0
    for f in data["fields"]:
        rover = Rover(read_csv(f["source"]["csv"]))
        start = rover.reset()
        for name, r in f["controllers"].items():
            path, actions = r["path"], r["action_sequence"]
            assert path[0] == _rounded(start.pose), f"{name} on {f['field']}: the path starts at the start pose"
            assert len(path) == r["actions"] + 1 == len(actions) + 1
            assert all(len(p) == 3 for p in path)
            rover.reset()
            replayed = [rover.apply(a) for a in actions]
            assert [_rounded(o.pose) for o in replayed] == path[1:], f"{name} on {f['field']}: replay differs"
            final = replayed[-1] if replayed else start
            if r["reason"] == "no-path":  # the instructor drove nothing
                assert actions == [] and not final.done
                continue
            assert (final.status.value, final.success) == (r["reason"], r["outcome"] == "success")
            assert (final.actions, round(final.progress_m, 4)) == (r["actions"], r["distance_m"])
            moved += len(actions)
    assert moved > 8, "the runs drove somewhere (the checks above are not about empty paths)"


def _is_png(path: Path) -> bool:
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_evaluate_writes_figures_beside_the_json_unless_told_not_to(trained, evaluated) -> None:
    d, fields, _, _ = trained
    _, _, stdout = evaluated
    expected = [d / f"results.{name}.png" for name in ("summary", "toy0.map", "toy1.map", "tree")]
    assert all(_is_png(p) for p in expected), sorted(p.name for p in d.glob("results.*"))
    assert "figures: " in stdout and all(str(p) in stdout for p in expected)
    quiet = d / "quiet.json"
    assert run(["terrain", "evaluate", "--fields", fields[0], "--controllers", "always-forward", "--json", str(quiet),
                "--no-plots", "--workers", "1", "--quiet"]) == 0  # fmt: skip
    assert quiet.is_file() and not list(d.glob("quiet.*.png"))
    assert run(["terrain", "evaluate", "--fields", *fields[:3], "--controllers", "always-forward", "--json",
                str(d / "capped.json"), "--plot-fields", "1", "--workers", "1", "--quiet"]) == 0  # fmt: skip
    assert sorted(p.name for p in d.glob("capped.*.png")) == ["capped.summary.png", "capped.toy0.map.png"]


@pytest.mark.slow
def test_evaluate_films_each_controller_on_the_first_field(trained, tmp_path) -> None:
    pytest.importorskip("imageio_ffmpeg", reason="video writing needs imageio-ffmpeg (pip install imageio-ffmpeg)")
    from PIL import Image

    _, fields, _, _ = trained
    results, video = tmp_path / "v.json", tmp_path / "run.gif"
    # a fresh interpreter: MuJoCo fixes its GL back-end when first imported, and this process imported it already
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"}
    proc = subprocess.run(
        [sys.executable, "-m", "planlearn", "terrain", "evaluate", "--fields", *fields[:2], "--controllers",
         "always-forward", "random", "--json", str(results), "--no-plots", "--workers", "1", "--quiet",
         "--video", str(video), "--video-size", "160x120", "--video-fps", "5"],
        env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    if proc.returncode == 2 and "OpenGL" in proc.stderr:
        pytest.skip(f"no off-screen OpenGL here: {proc.stderr.strip()}")
    assert proc.returncode == 0, proc.stderr
    first = json.loads(results.read_text())["fields"][0]
    for name in ("always-forward", "random"):
        r = first["controllers"][name]
        gif = tmp_path / f"run.{name}.gif"
        with Image.open(gif) as im:
            assert im.size == (160, 120) and im.n_frames >= 5 * r["actions"]  # 5 frames per one-second action
        # the filmed run is the evaluated one: same outcome and length
        assert f"video {gif}: {name} on {first['field']}: {r['reason']}, {r['actions']} actions" in proc.stdout
    assert not list(tmp_path.glob("run.gif")) and not list(tmp_path.glob("*.png"))


def test_source_options_are_exclusive(trained) -> None:
    _, fields, _, model = trained
    with pytest.raises(OptionError, match="give either --fields"):
        run(["terrain", "evaluate", "--model", str(model), "--fields", *fields, "--count", "2"])
