"""Frames per second of the renderer and of whole filmed runs at 640×480 (``--only video``)."""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import mujoco

from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.problem import problem
from planlearn.gait.robots.robot import Biped
from planlearn.sim.render import FollowCamera, Renderer, gl_backend, gl_renderer_name
from planlearn.terrain.control.controllers import AlwaysForward
from planlearn.terrain.world.rover import Rover
from planlearn.terrain.world.stepfield import generate
from planlearn.viz.filming import record_gait_trial
from planlearn.viz.terrain_film import record_terrain_run
from planlearn.viz.video import BIPED_CAMERA, ROVER_CAMERA, VideoConfig


def _render_rate(
    model: mujoco.MjModel, data: mujoco.MjData, camera: FollowCamera, config: VideoConfig, frames: int
) -> float:
    """Frames/s of render + read-back alone, the state advancing a little between frames."""
    with Renderer(model, camera, config.frame) as r:
        r.render(data)  # the first frame compiles shaders and uploads meshes
        t0 = time.perf_counter()
        for _ in range(frames):
            mujoco.mj_step(model, data, 2)
            r.render(data)
        return frames / (time.perf_counter() - t0)


def bench_video(frames: int = 60, trial_s: float = 4.0, actions: int = 4) -> str:
    """Markdown section: frames/s at 640×480 — MuJoCo's renderer alone per scene (against MuJoCo's default 4096²
    shadow map and with shadows off), and whole filmed runs, physics, captions and H.264 encoding included."""
    config = VideoConfig()
    biped = Biped()
    field = generate("random", 0)
    rover = Rover(field)
    scenes = {
        "biped (scene.xml)": (biped.model, biped.data, BIPED_CAMERA),
        "rover on a random step field": (rover.sim.model, rover.sim.data, ROVER_CAMERA),
    }
    variants = {
        "default: shadows (1024² map), reflections": config,
        "MuJoCo's default 4096² shadow map": replace(config, shadow_size=4096),
        "no shadows": replace(config, shadows=False),
    }
    rows = []
    for scene, (model, data, camera) in scenes.items():
        for variant, cfg in variants.items():
            rows.append(f"| {scene} | {variant} | {_render_rate(model, data, camera, cfg, frames):.1f} |")
    gait = GaitConfig(time_limit_s=trial_s)
    solved = problem(gait)  # planned before the clock starts: time the filming, not the planner
    video = replace(config, hold_end_s=0.0)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        info = record_gait_trial(Path(tmp) / "trial.mp4", config=gait, video=video, gait_problem=solved).video
        runs.append((f"gait trial, reference gait, {trial_s:g} s simulated", info, time.perf_counter() - t0))
        t0 = time.perf_counter()
        run = record_terrain_run(AlwaysForward(), field, Path(tmp) / "run.mp4", max_actions=actions, video=video)
        assert run.video is not None
        runs.append((f"terrain run, always-forward, {actions} actions", run.video, time.perf_counter() - t0))
    whole = "\n".join(
        f"| {what} | {i.frames} | {wall:.1f} | **{i.frames / wall:.1f}** | {i.render_fps:.1f} |"
        for what, i, wall in runs
    )
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    return (
        "## Video rendering (640×480)\n\n"
        "Command: `.venv/bin/python -m planlearn.bench --only video` "
        "(headless: EGL, which planlearn chooses when `MUJOCO_GL` is unset and there is no display)\n\n"
        f"GL: {gl_backend()} back-end, {gl_renderer_name()} (software rendering on "
        f"the CPU); load average during the run {load} on {os.cpu_count()} cores (a shared machine: the figures "
        "move with the load).\n\n"
        f"MuJoCo's renderer alone (scene update, draw, pixel read-back), {frames} frames after a warm-up frame:\n\n"
        "| scene | rendering | frames/s |\n|---|---|---|\n" + "\n".join(rows) + "\n\n"
        "Whole filmed runs (`record_gait_trial`, `record_terrain_run`): 30 frames per simulated second, captions "
        "on, H.264 by ffmpeg in its own process; wall time from the robot's construction to the closed file:\n\n"
        "| run | frames | wall (s) | frames/s end to end | frames/s rendering alone |\n|---|---|---|---|---|\n"
        + whole
        + "\n\nTarget: ≥ 10 frames/s at 640×480. Under software GL the shadow map is most of a frame's cost, so "
        "`VideoConfig` renders shadows with a 1024² map instead of MuJoCo's default 4096² (`shadow_size`); "
        "`--no-shadows` is faster still.\n"
    )
