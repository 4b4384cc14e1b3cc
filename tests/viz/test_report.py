"""The run report: one self-contained HTML file with embedded images and the numbers of the run's tables; the CLI
pieces wire up on a parser of their own."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import pytest

from planlearn.cli.main import build_parser
from planlearn.gait.learning.config import GaitConfig
from planlearn.io import atomic_write_json
from planlearn.viz.report import write_report


def test_report_is_one_self_contained_html_file(run_dir: Path) -> None:
    before = set(run_dir.iterdir())
    out = write_report(run_dir)
    assert out == run_dir / "report.html"
    assert set(run_dir.iterdir()) == before | {out}  # nothing else written: figures live inside the page
    page = out.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    # every image is a data: URI, and nothing is fetched from elsewhere
    sources = re.findall(r'src="([^"]*)"', page)
    assert sources and all(s.startswith("data:") for s in sources)
    assert "http://" not in page and "https://" not in page
    pngs = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    # gait: curves + histogram; attempt: curve; evaluation: summary + one map; tree: figure
    assert len(pngs) >= 6
    for b64 in pngs:
        assert base64.b64decode(b64)[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_tables_hold_the_runs_numbers(run_dir: Path) -> None:
    page = write_report(run_dir).read_text(encoding="utf-8")
    # gait experiment: the summary row beside the paper's, per-attempt rows
    assert "paper (Cycloid II, §6)" in page and "42.0" in page  # the paper's mean
    assert "0.512" in page and "0.037" in page  # best distances of the attempts
    assert "<td>3</td>" in page  # trials of the successful attempt (also the min/max/mean row)
    # single attempt
    assert "seed 7" in page and "0.679" in page
    # evaluation: summary per controller and per field
    assert "instructor" in page and "1.000" in page and "stuck 1" in page and "2.100" in page
    # tree: learner, rules text
    assert "sklearn" in page and "→ forward" in page
    # leftovers and problems are listed, not fatal
    assert "12345" in page and "broken.json" in page and "not readable JSON" in page


def test_report_embeds_existing_figures_and_videos(run_dir: Path) -> None:
    from PIL import Image

    Image.new("RGB", (40, 30), (10, 200, 10)).save(run_dir / "extra.png")
    frames = [Image.new("RGB", (32, 24), (i * 40, 0, 0)) for i in range(3)]
    frames[0].save(run_dir / "clip.gif", save_all=True, append_images=frames[1:], duration=50)
    (run_dir / "big.mp4").write_bytes(b"\0" * 2000)
    page = write_report(run_dir, embed_video_mb=0.001).read_text(encoding="utf-8")
    assert "data:image/gif;base64," in page
    assert 'href="big.mp4"' in page  # above the embedding limit: linked, relative to the page
    assert page.count('alt="extra.png"') == 1


def test_report_of_an_empty_or_missing_directory(tmp_path: Path) -> None:
    page = write_report(tmp_path).read_text(encoding="utf-8")
    assert "Nothing planlearn wrote was found" in page
    from planlearn.errors import InputError

    with pytest.raises(InputError, match="not a directory"):
        write_report(tmp_path / "missing")


def test_cli_pieces_wire_up(run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    parser = build_parser()
    out = run_dir / "elsewhere" / "r.html"
    args = parser.parse_args(["report", str(run_dir), "--out", str(out)])
    assert args.handler(args) == 0 and out.is_file()
    args = parser.parse_args(["plot", "tree", str(run_dir / "model.json")])
    assert args.handler(args) == 0 and (run_dir / "model.tree.png").is_file()
    args = parser.parse_args(["plot", "evaluation", str(run_dir / "eval.json")])
    assert args.handler(args) == 0 and (run_dir / "eval.summary.png").is_file()
    assert (run_dir / "eval.field.map.png").is_file()
    for argv in (
        ["gait", "video", "--out", "x.mp4", "--video-size", "320x240"],
        ["terrain", "video", "--out", "x.gif", "--controller", "always-forward"],
    ):
        assert parser.parse_args(argv).handler is not None
    capsys.readouterr()


def test_an_experiments_config_round_trips_for_filming() -> None:
    from planlearn.gait.learning.hillclimb import HillClimbConfig

    config = GaitConfig(time_limit_s=12.0, perturb_sd=0.05, hill=HillClimbConfig(max_trials=40, restart_after=9))
    assert GaitConfig.from_json(json.loads(json.dumps(config.to_json()))) == config


def test_an_evaluation_in_a_reality_gap_says_so(run_dir: Path, evaluation_json) -> None:
    nominal = {"friction_scale": 1.0, "mass_scale": 1.0, "actuation_noise": 0.0, "seed": 0}
    atomic_write_json(run_dir / "eval.json", evaluation_json("field.csv") | {"world": nominal})
    assert "planners do not know" not in write_report(run_dir).read_text(encoding="utf-8")
    gap = nominal | {"friction_scale": 0.8, "actuation_noise": 0.05}
    atomic_write_json(run_dir / "eval.json", evaluation_json("field.csv") | {"world": gap})
    page = write_report(run_dir).read_text(encoding="utf-8")
    assert "Driven in a world the planners do not know: world friction × 0.8" in page
    assert "actuation noise 5% per wheel per action" in page


def test_the_empty_locks_of_outputs_are_not_listed(run_dir: Path) -> None:
    (run_dir / "gait.json.lock").touch()  # as an earlier version left beside every output
    (run_dir / "notes.lock").write_text("not empty: someone's file")
    page = write_report(run_dir).read_text()
    assert "gait.json.lock" not in page and "notes.lock" in page
