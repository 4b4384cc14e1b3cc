"""The one renderer and its GL back-end choice: frames as MuJoCo's own renderer draws them, a headless default
with no ``MUJOCO_GL`` set, and a clear, repeatable error (never an aborted interpreter) without a back-end.

The back-end is chosen once per process, so each choice is tested in a fresh interpreter.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from planlearn.errors import PlanlearnError, RenderUnavailableError
from planlearn.sim.render import FollowCamera, FrameConfig, gl_help

HEADLESS = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")}


def _run(script: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(script)], env=env, capture_output=True, text=True,
                          timeout=120)  # fmt: skip


_TWO_ENVS = """
    import sys
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env
    import planlearn.envs
    from planlearn.errors import RenderUnavailableError
    from planlearn.sim.render import gl_backend
    try:
        gl_backend()
    except RenderUnavailableError as exc:
        print(exc)
        sys.exit(3)
    for attempt in range(2):  # a second env of each kind, and a second round, after the first were closed
        for env_id in planlearn.envs.REGISTRY:
            env = gym.make(env_id, render_mode="rgb_array", camera={"width": 160, "height": 120})
            env.reset(seed=attempt)
            frame = env.render()
            assert frame.shape == (120, 160, 3) and frame.dtype.name == "uint8", (frame.shape, frame.dtype)
            assert frame.std() > 1.0, "blank frame"
            check_env(env.unwrapped)  # with its render checks
            env.close()
    print(gl_backend())
"""


def test_envs_render_and_pass_check_env_headless_with_no_mujoco_gl() -> None:
    proc = _run(_TWO_ENVS, HEADLESS)
    if proc.returncode == 3:
        pytest.skip(f"no headless GL back-end on this machine: {proc.stdout.strip()}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip().splitlines()[-1] in ("egl", "osmesa")


_NO_BACKEND = """
    import gymnasium as gym
    import planlearn.envs
    from planlearn.errors import RenderUnavailableError
    env = gym.make("planlearn/BipedWalk-v0", render_mode="rgb_array")
    env.reset(seed=0)
    messages = []
    for _ in range(3):  # every attempt fails the same way; none may take the interpreter down
        try:
            env.render()
        except RenderUnavailableError as exc:
            messages.append(str(exc))
    env.close()
    assert len(messages) == 3 and len(set(messages)) == 1, messages
    print(messages[0])
"""


@pytest.mark.parametrize("backend", ["glfw", "disable"])
def test_without_a_back_end_render_fails_clearly_and_repeatably(backend: str) -> None:
    proc = _run(_NO_BACKEND, {**HEADLESS, "MUJOCO_GL": backend})
    assert proc.returncode == 0, proc.stderr[-3000:]
    msg = proc.stdout
    assert "MUJOCO_GL=egl" in msg and "MUJOCO_GL=osmesa" in msg and "libegl1" in msg and "check-gl" in msg, msg


_SAME_FRAME = """
    import mujoco, numpy as np
    from planlearn.sim.render import FollowCamera, FrameConfig, Renderer
    from planlearn.gait.robots.robot import Biped
    biped = Biped()
    model, data = biped.model, biped.data
    theirs = mujoco.Renderer(model, 120, 160)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.elevation, cam.azimuth = 0.9, -12.0, 65.0
    cam.lookat[:] = data.xpos[model.body("torso").id]
    theirs.update_scene(data, camera=cam)
    expected = theirs.render()
    frame = FrameConfig(160, 120, shadow_size=int(model.vis.quality.shadowsize))
    with Renderer(model, FollowCamera("torso", 0.9, -12.0, 65.0), frame) as ours:
        got = ours.render(data)
    print(np.array_equal(got, expected), float(np.abs(got.astype(int) - expected).max()))
"""


def test_frames_are_mujocos_own_renderers_bit_for_bit() -> None:
    proc = _run(_SAME_FRAME, {**HEADLESS, "MUJOCO_GL": os.environ.get("MUJOCO_GL") or "egl"})
    if proc.returncode != 0 and "OpenGL" in proc.stderr:
        pytest.skip(f"no EGL here: {proc.stderr.strip().splitlines()[-1]}")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.split()[0] == "True", proc.stdout


def test_the_error_says_what_to_set_and_install() -> None:
    for backend, package in (("egl", "libegl1"), ("osmesa", "libosmesa6")):
        msg = gl_help("boom", backend)
        assert f"GL back-end: {backend}" in msg and package in msg and "boom" in msg
    assert issubclass(RenderUnavailableError, PlanlearnError)  # the CLI prints it as one line
    with pytest.raises(ValueError, match="even"):
        FrameConfig(161, 120)
    assert FollowCamera("torso").smoothing_s == 0.0
