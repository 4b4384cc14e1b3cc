"""Videos: real mp4/gif files with the right frame size and count, filmed runs equal to unfilmed ones, and a clear
error without a GL back-end.

MuJoCo fixes its GL back-end when first imported, and other test modules import it first in this process, so
everything that renders runs in a fresh interpreter with ``MUJOCO_GL=egl`` (or the one already set).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planlearn.viz.writer import VideoWriter


def _mp4_frames_and_size(path: Path) -> tuple[int, tuple[int, int]]:
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)  # the first item is the stream's metadata
    frames = sum(1 for _ in reader)
    return frames, tuple(meta["size"])


def _gif_frames_and_size(path: Path) -> tuple[int, tuple[int, int]]:
    from PIL import Image

    with Image.open(path) as im:
        return im.n_frames, im.size


# ---- the writer alone (no GL) ------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_writer_writes_every_frame_at_its_size(tmp_path: Path, suffix: str) -> None:
    pytest.importorskip("imageio_ffmpeg", reason="video writing needs imageio-ffmpeg (pip install imageio-ffmpeg)")
    path = tmp_path / f"ramp{suffix}"
    writer = VideoWriter(path, 64, 48, fps=20)
    for k in range(12):
        frame = np.zeros((48, 64, 3), dtype=np.uint8)
        frame[:, : 5 * (k + 1)] = (200, 40, 40)  # a bar that grows: no two frames alike, nothing dropped
        writer.write(frame)
    assert not path.exists()  # only the partial file until close
    assert writer.close() == path
    count, size = (_mp4_frames_and_size if suffix == ".mp4" else _gif_frames_and_size)(path)
    assert (count, size) == (12, (64, 48))
    assert not list(tmp_path.glob(".*partial*"))


def test_writer_rejects_bad_frames_and_names(tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg", reason="video writing needs imageio-ffmpeg")
    with pytest.raises(ValueError, match=r"\.mp4 or \.gif"):
        VideoWriter(tmp_path / "x.avi", 64, 48, 30)
    writer = VideoWriter(tmp_path / "x.mp4", 64, 48, 30)
    with pytest.raises(ValueError, match="uint8"):
        writer.write(np.zeros((48, 64, 3), dtype=np.float32))
    writer.abort()
    assert not list(tmp_path.iterdir())


def test_video_config_checks_and_frame_rates() -> None:
    from planlearn.viz.video import VideoConfig

    assert VideoConfig().frame_rate("a.mp4") == 30.0
    assert VideoConfig().frame_rate("a.GIF") == 20.0  # GIF delays are whole centiseconds
    assert VideoConfig(fps=12.5).frame_rate("a.gif") == 12.5
    for bad in ({"width": 641}, {"height": 8}, {"fps": 0.0}, {"hold_end_s": -1.0}):
        with pytest.raises(ValueError):
            VideoConfig(**bad)


# ---- filming (skipped where no GL back-end renders) -------------------------------------------------------------
@pytest.fixture(scope="module")
def filmed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    pytest.importorskip("imageio_ffmpeg", reason="video writing needs imageio-ffmpeg (pip install imageio-ffmpeg)")
    from planlearn.errors import RenderUnavailableError
    from planlearn.gait.learning.controller import PlanController
    from planlearn.gait.learning.experiment import GaitConfig, problem
    from planlearn.gait.robots.robot import Biped
    from planlearn.terrain.control.controllers import AlwaysForward, EnvisageController
    from planlearn.terrain.control.envisage import EnvisageConfig
    from planlearn.terrain.world.stepfield import generate
    from planlearn.viz.filming import record_gait_trial, reference_assignment
    from planlearn.viz.terrain_film import record_terrain_run
    from planlearn.viz.video import VideoConfig

    out = tmp_path_factory.mktemp("videos")
    config = GaitConfig(time_limit_s=1.0)
    try:
        gait = record_gait_trial(out / "gait.mp4", config=config, video=VideoConfig(hold_end_s=0.5))
    except RenderUnavailableError as exc:
        pytest.skip(f"no off-screen OpenGL here: {exc}")
    p = problem(config)
    plain = PlanController(Biped(), p.plan, p.constraints, time_limit_s=1.0).run(reference_assignment(config))
    field = generate("random", 0)
    small = VideoConfig(width=160, height=120, fps=10, hold_end_s=0.0)
    rover = record_terrain_run(AlwaysForward(), field, out / "rover.gif", max_actions=2, video=small)
    traced = record_terrain_run(AlwaysForward(), field, None, max_actions=2)
    quick = EnvisageController(EnvisageConfig(lazy_budget=8))
    envisaged = record_terrain_run(quick, field, out / "envisage.gif", max_actions=1, video=small)
    assert rover.video is not None and envisaged.video is not None
    return out, {
        "gait": [gait.video.frames, gait.video.width, gait.video.height, gait.video.fps, gait.video.sim_s],
        "gait_same": gait.outcome == plain,
        "rover": [rover.video.frames, rover.video.sim_s, len(rover.poses)],
        "rover_exact": rover.replay_exact,
        "rover_same": rover.poses == traced.poses and rover.outcome == traced.outcome,
        "rover_json": rover.run.path == traced.run.path and rover.run.action_sequence == traced.run.action_sequence,
        "envisage": envisaged.video.frames,
    }


@pytest.mark.slow
def test_gait_trial_video_is_640x480_at_30_fps_of_simulated_time(filmed: tuple[Path, dict]) -> None:
    out, info = filmed
    frames, width, height, fps, sim_s = info["gait"]
    assert (width, height, fps) == (640, 480, 30.0)
    # one frame per 1/30 s of the trial from t = 0, then the last one held for 0.5 s
    assert sim_s == pytest.approx(1.0, abs=0.02)
    assert frames == int(sim_s * 30 + 1e-6) + 1 + 15
    assert _mp4_frames_and_size(out / "gait.mp4") == (frames, (640, 480))


@pytest.mark.slow
def test_filming_does_not_change_the_trial(filmed: tuple[Path, dict]) -> None:
    _, info = filmed
    assert info["gait_same"]
    assert info["rover_exact"] and info["rover_same"] and info["rover_json"]


@pytest.mark.slow
def test_terrain_run_gif_has_frames_within_each_action(filmed: tuple[Path, dict]) -> None:
    out, info = filmed
    frames, sim_s, poses = info["rover"]
    assert poses == 3  # the start and after each of the two actions
    assert sim_s == pytest.approx(2.0)
    assert frames == 21  # 10 per simulated second over two one-second actions, plus frame 0
    assert _gif_frames_and_size(out / "rover.gif") == (21, (160, 120))


@pytest.mark.slow
def test_the_envisaging_rover_is_filmed_with_its_own_map_as_an_inset(filmed: tuple[Path, dict]) -> None:
    from PIL import Image

    out, info = filmed
    assert info["envisage"] == 11  # one one-second action at 10 frames a second, plus frame 0
    with Image.open(out / "envisage.gif") as gif:
        gif.seek(10)
        frame = np.asarray(gif.convert("RGB"))
    # the inset's white border at the top right, the map's cells inside it (not the sky behind): at 160 × 120 the
    # 12 × 12 field is 3 px a post, in a 36 px square 8 px + the border from the corner
    assert (frame[9, -45:-11] > 230).all(), "the inset's border"
    inside = frame[10:46, -46:-10].reshape(-1, 3)
    assert len({tuple(p) for p in inside}) >= 2, "the map: seen posts and unseen ones"


def test_a_terrain_run_is_the_evaluations_run(tmp_path: Path) -> None:
    """Filming drives the controllers through evaluate's drive loop: same actions, same path."""
    from planlearn.terrain.control.controllers import AlwaysForward, RandomController
    from planlearn.terrain.control.evaluate import run_controller
    from planlearn.terrain.world.rover import Rover
    from planlearn.terrain.world.stepfield import generate
    from planlearn.viz.terrain_film import record_terrain_run

    field = generate("random", 3)
    for controller in (AlwaysForward(), RandomController(5)):
        traced = record_terrain_run(controller, field, None, field_id="random-s3")
        scored = run_controller(controller, Rover(field), "random-s3").run
        assert traced.run.action_sequence == scored.action_sequence and traced.run.path == scored.path
