"""Videos: real mp4/gif files with the right frame size and count, filmed runs equal to unfilmed ones, and a clear
error without a GL back-end.

MuJoCo fixes its GL back-end when first imported, and other test modules import it first in this process, so
everything that renders runs in a fresh interpreter with ``MUJOCO_GL=egl`` (or the one already set).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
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


def test_video_config_checks_and_frame_rates(monkeypatch: pytest.MonkeyPatch) -> None:
    from planlearn.viz.video import VideoConfig, gl_help

    assert VideoConfig().frame_rate("a.mp4") == 30.0
    assert VideoConfig().frame_rate("a.GIF") == 20.0  # GIF delays are whole centiseconds
    assert VideoConfig(fps=12.5).frame_rate("a.gif") == 12.5
    for bad in ({"width": 641}, {"height": 8}, {"fps": 0.0}, {"hold_end_s": -1.0}):
        with pytest.raises(ValueError):
            VideoConfig(**bad)
    for backend, package in (("egl", "libegl1"), ("osmesa", "libosmesa6")):
        monkeypatch.setenv("MUJOCO_GL", backend)
        msg = gl_help("boom")
        assert f"MUJOCO_GL={backend}" in msg and package in msg and "boom" in msg


# ---- rendering, in a fresh interpreter ---------------------------------------------------------------------
_FILM_SCRIPT = textwrap.dedent(
    """
    import json, sys
    from pathlib import Path
    from planlearn.viz.video import RenderUnavailableError, VideoConfig
    from planlearn.viz.filming import record_gait_trial, record_terrain_run
    from planlearn.gait.controller import PlanController
    from planlearn.gait.experiment import GaitConfig, problem
    from planlearn.gait.robot import Biped
    from planlearn.terrain.stepfield import generate
    from planlearn.viz.filming import reference_assignment

    out = Path(sys.argv[1])
    config = GaitConfig(time_limit_s=1.0)
    try:
        gait = record_gait_trial(out / "gait.mp4", config=config, video=VideoConfig(hold_end_s=0.5))
    except RenderUnavailableError as exc:
        print(exc)
        sys.exit(3)
    p = problem(config)
    plain = PlanController(Biped(), p.plan, p.constraints, time_limit_s=1.0).run(reference_assignment(config))
    field = generate("random", 0)
    small = VideoConfig(width=160, height=120, fps=10, hold_end_s=0.0)
    rover = record_terrain_run(field, "always-forward", out / "rover.gif", max_actions=2, video=small)
    traced = record_terrain_run(field, "always-forward", None, max_actions=2)
    print(json.dumps({
        "gait": [gait.video.frames, gait.video.width, gait.video.height, gait.video.fps, gait.video.sim_s],
        "gait_same": gait.outcome == plain,
        "rover": [rover.video.frames, rover.video.sim_s, len(rover.poses)],
        "rover_exact": rover.replay_exact,
        "rover_same": rover.poses == traced.poses and rover.outcome == traced.outcome,
    }))
    """
)


@pytest.fixture(scope="module")
def filmed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    pytest.importorskip("imageio_ffmpeg", reason="video writing needs imageio-ffmpeg (pip install imageio-ffmpeg)")
    out = tmp_path_factory.mktemp("videos")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"}
    proc = subprocess.run(
        [sys.executable, "-c", _FILM_SCRIPT, str(out)], env=env, capture_output=True, text=True, timeout=180
    )
    if proc.returncode == 3:
        pytest.skip(f"no off-screen OpenGL here: {proc.stdout.strip()}")
    assert proc.returncode == 0, proc.stderr
    return out, json.loads(proc.stdout.strip().splitlines()[-1])


def test_gait_trial_video_is_640x480_at_30_fps_of_simulated_time(filmed: tuple[Path, dict]) -> None:
    out, info = filmed
    frames, width, height, fps, sim_s = info["gait"]
    assert (width, height, fps) == (640, 480, 30.0)
    # one frame per 1/30 s of the trial from t = 0, then the last one held for 0.5 s
    assert sim_s == pytest.approx(1.0, abs=0.02)
    assert frames == int(sim_s * 30 + 1e-6) + 1 + 15
    assert _mp4_frames_and_size(out / "gait.mp4") == (frames, (640, 480))


def test_filming_does_not_change_the_trial(filmed: tuple[Path, dict]) -> None:
    _, info = filmed
    assert info["gait_same"]
    assert info["rover_exact"] and info["rover_same"]


def test_terrain_run_gif_has_frames_within_each_action(filmed: tuple[Path, dict]) -> None:
    out, info = filmed
    frames, sim_s, poses = info["rover"]
    assert poses == 3  # the start and after each of the two actions
    assert sim_s == pytest.approx(2.0)
    assert frames == 21  # 10 per simulated second over two one-second actions, plus frame 0
    assert _gif_frames_and_size(out / "rover.gif") == (21, (160, 120))


_NO_GL_SCRIPT = textwrap.dedent(
    """
    import mujoco  # first, with no MUJOCO_GL and no display: MuJoCo settles on GLFW
    from planlearn.gait.robot import Biped
    from planlearn.viz.video import BIPED_CAMERA, FrameRenderer, RenderUnavailableError
    try:
        FrameRenderer(Biped().model, BIPED_CAMERA)
    except RenderUnavailableError as exc:
        print(exc)
    else:
        print("RENDERED")
    """
)


def test_without_a_gl_back_end_the_error_says_what_to_do() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, "-c", _NO_GL_SCRIPT], env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    if "RENDERED" in proc.stdout:
        pytest.skip("GLFW made a context here (a display or a GLFW that renders headless): nothing to report")
    msg = proc.stdout
    for needed in ("MUJOCO_GL=egl", "MUJOCO_GL=osmesa", "libegl1", "libosmesa6", "before Python starts"):
        assert needed in msg, msg


def test_importing_the_video_module_first_chooses_egl_when_headless() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")}
    script = "import os, planlearn.viz.video; print(os.environ.get('MUJOCO_GL'))"
    proc = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=60)
    assert proc.stdout.strip() == "egl", proc.stderr
    filming = "import os, planlearn.viz.filming; print(os.environ.get('MUJOCO_GL'))"
    proc = subprocess.run([sys.executable, "-c", filming], env=env, capture_output=True, text=True, timeout=60)
    assert proc.stdout.strip() == "egl", "the filming module imports video.py before mujoco"
    late = "import os, mujoco, planlearn.viz.video; print(os.environ.get('MUJOCO_GL'))"
    proc = subprocess.run([sys.executable, "-c", late], env=env, capture_output=True, text=True, timeout=60)
    assert proc.stdout.strip() == "None", proc.stderr  # too late to change MuJoCo's choice: left alone


def test_render_error_lives_in_errors_and_its_old_names_still_import() -> None:
    import planlearn.envs._render as env_render
    import planlearn.viz.video as video
    from planlearn.errors import PlanlearnError, RenderUnavailableError

    # one class under every name, so `except` on any of them catches what either renderer raises
    assert env_render.RenderUnavailableError is RenderUnavailableError
    assert video.RenderUnavailableError is RenderUnavailableError
    assert issubclass(RenderUnavailableError, PlanlearnError)  # the CLI prints it as one line
    assert issubclass(RenderUnavailableError, RuntimeError)  # what the environments raised before the move
