"""The Gymnasium environments: registry, API conformance, determinism, reward terms, termination, and a short
Stable-Baselines3 run (skipped without torch / stable_baselines3)."""

from __future__ import annotations

import math
import os
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from planlearn.envs import REGISTRY, register_envs
from planlearn.envs.biped import BipedWalkEnv
from planlearn.envs.stepfield import StepFieldEnv
from planlearn.gait.robots.robot import JOINTS
from planlearn.terrain.world.stepfield import FieldConfig, generate

IDS = ("planlearn/StepField-v0", "planlearn/StepFieldRaw-v0", "planlearn/BipedWalk-v0")
REWARD_TERMS = {
    "planlearn/StepField-v0": ("reward_progress", "reward_success", "reward_failure"),
    "planlearn/StepFieldRaw-v0": ("reward_progress", "reward_success", "reward_failure"),
    "planlearn/BipedWalk-v0": ("reward_forward", "reward_alive", "reward_ctrl"),
}


def _rollout(env: gym.Env, seed: int, steps: int) -> tuple[list[np.ndarray], list[float], list[dict]]:
    """Observations, rewards and infos of a seeded run with seeded random actions (stops at the episode's end)."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    observations, rewards, infos = [obs], [], []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            break
    return observations, rewards, infos


# ---- registry --------------------------------------------------------------------------------------------------
def test_registry_ids_and_limits() -> None:
    assert tuple(REGISTRY) == IDS
    assert register_envs() == IDS
    for env_id, entry in REGISTRY.items():
        spec = gym.spec(env_id)
        assert spec.entry_point == entry.entry_point
        assert spec.max_episode_steps == entry.max_episode_steps
        assert spec.kwargs == dict(entry.kwargs)
    assert gym.spec("planlearn/BipedWalk-v0").max_episode_steps == 400
    assert gym.spec("planlearn/StepField-v0").max_episode_steps == 60
    assert gym.spec("planlearn/StepFieldRaw-v0").kwargs == {"observation": "range_image"}


def test_register_is_idempotent() -> None:
    specs = {env_id: gym.spec(env_id) for env_id in IDS}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Gymnasium warns when an id is overridden
        register_envs()
    assert all(gym.spec(env_id) is spec for env_id, spec in specs.items())


def test_registry_limit_truncates() -> None:
    env = gym.make("planlearn/BipedWalk-v0", action_mode="stand_offset", max_episode_steps=3)
    env.reset(seed=0)
    hold = np.zeros(12, dtype=np.float32)  # the standing pose: the robot stays up
    results = [env.step(hold)[2:4] for _ in range(3)]
    assert results == [(False, False), (False, False), (False, True)]


# ---- API conformance --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_check_env_unwrapped(env_id: str) -> None:
    cls = BipedWalkEnv if "Biped" in env_id else StepFieldEnv
    env = cls(**REGISTRY[env_id].kwargs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)  # rendering needs GL: test_render covers it
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_made(env_id: str) -> None:
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    # the only complaint allowed is that make() wrapped the env (TimeLimit, OrderEnforcing, PassiveEnvChecker)
    assert [str(w.message) for w in caught if "different from the unwrapped" not in str(w.message)] == []
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_observations_are_finite_and_in_space(env_id: str) -> None:
    env = gym.make(env_id)
    observations, _, _ = _rollout(env, seed=3, steps=10)
    for obs in observations:
        assert obs.dtype == np.float32
        assert np.isfinite(obs).all()
        assert env.observation_space.contains(obs)


# ---- determinism -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_episode(env_id: str) -> None:
    first = _rollout(gym.make(env_id), seed=11, steps=8)
    env = gym.make(env_id)
    _rollout(env, seed=5, steps=3)  # an unrelated episode first: reset(seed=) must not depend on history
    second = _rollout(env, seed=11, steps=8)
    assert len(first[0]) == len(second[0])
    for a, b in zip(first[0], second[0], strict=True):
        np.testing.assert_array_equal(a, b)
    assert first[1] == second[1]
    assert first[2] == second[2]


def test_stepfield_seed_draws_the_field() -> None:
    env = gym.make("planlearn/StepField-v0")
    _, info_a = env.reset(seed=1)
    field_a = env.unwrapped.field
    _, info_b = env.reset(seed=2)
    assert info_a["field_seed"] != info_b["field_seed"]
    assert field_a != env.unwrapped.field
    env.reset(seed=1)
    assert env.unwrapped.field == field_a
    assert env.unwrapped.field == generate(info_a["pattern"], info_a["field_seed"], FieldConfig())


def test_stepfield_fixed_field() -> None:
    field = generate("flat", 0, FieldConfig())
    env = gym.make("planlearn/StepField-v0", field=field)
    _, info_1 = env.reset(seed=1)
    rover = env.unwrapped.rover
    _, info_2 = env.reset(seed=2)
    assert env.unwrapped.field is field and env.unwrapped.rover is rover  # reused, not recompiled
    assert info_1["pattern"] == info_2["pattern"] == "fixed"


def test_biped_seeded_perturbation() -> None:
    env = gym.make("planlearn/BipedWalk-v0", mass_sd=0.1, friction_sd=0.1)
    _, a = env.reset(seed=1)
    _, b = env.reset(seed=2)
    _, c = env.reset(seed=1)
    assert a == c and a != b
    assert env.unwrapped.biped.mass_scale == a["mass_scale"]
    _, fixed = env.reset(seed=1, options={"mass_scale": 1.2, "friction_scale": 0.8})
    assert (fixed["mass_scale"], fixed["friction_scale"]) == (1.2, 0.8)


# ---- rewards and termination -----------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_reward_terms_sum_to_reward(env_id: str) -> None:
    _, rewards, infos = _rollout(gym.make(env_id), seed=2, steps=15)
    for reward, info in zip(rewards, infos, strict=True):
        terms = [info[k] for k in REWARD_TERMS[env_id]]
        assert all(math.isfinite(t) for t in terms)
        assert reward == pytest.approx(sum(terms), rel=1e-12, abs=1e-12)


def test_biped_action_modes_map_to_joint_goals() -> None:
    def ranges(env: BipedWalkEnv) -> np.ndarray:
        return env.biped.model.actuator_ctrlrange[env.biped.sim.actuator_index(JOINTS)]

    env = BipedWalkEnv(action_mode="normalized")
    env.reset(seed=0)
    env.step(np.ones(12, dtype=np.float32))  # +1 is each joint's upper limit
    assert list(env.biped.targets().values()) == pytest.approx(ranges(env)[:, 1].tolist())

    env = BipedWalkEnv(action_mode="radians")
    np.testing.assert_array_equal(env.action_space.low, ranges(env)[:, 0].astype(np.float32))
    np.testing.assert_array_equal(env.action_space.high, ranges(env)[:, 1].astype(np.float32))

    env = BipedWalkEnv(action_mode="stand_offset")
    env.reset(seed=0)
    stand = env.biped.targets()
    env.step(np.zeros(12, dtype=np.float32))  # zero holds the standing pose
    assert env.biped.targets() == stand


def test_biped_observation_names_match_the_robot() -> None:
    env = BipedWalkEnv()
    env.reset(seed=0)
    obs, *_ = env.step(env.action_space.sample())
    named = dict(zip(env.observation_names, obs.tolist(), strict=True))
    biped = env.biped
    assert named["torso.height_m"] == pytest.approx(biped.torso_height(), abs=1e-6)
    assert named["qpos.l_knee"] == pytest.approx(biped.joint_angle("l_knee"), abs=1e-6)
    assert named["setpoint.r_hip_pitch"] == pytest.approx(biped.setpoints()["r_hip_pitch"], abs=1e-6)
    for side, prefix in (("Left", "l"), ("Right", "r")):
        for corner, force in biped.corner_forces(side).items():
            assert named[f"force.{prefix}_{corner}"] == pytest.approx(force, rel=1e-6, abs=1e-6)


def test_biped_speed_limit_holds() -> None:
    env = BipedWalkEnv(action_mode="normalized")
    env.reset(seed=0)
    before = np.array(list(env.biped.setpoints().values()))
    env.step(np.ones(12, dtype=np.float32))  # every goal at its upper limit: far beyond one step's reach
    moved = np.abs(np.array(list(env.biped.setpoints().values())) - before)
    assert moved.max() <= env.config.robot.max_speed * env.dt * (1 + 1e-9)


def test_biped_terminates_on_a_forced_fall() -> None:
    env = gym.make("planlearn/BipedWalk-v0", action_mode="stand_offset")
    env.reset(seed=0)
    biped = env.unwrapped.biped
    biped.data.xfrc_applied[biped.sim.body_id("torso"), 0] = 15.0  # a steady forward shove of ~0.75 weights
    hold = np.zeros(12, dtype=np.float32)
    for _ in range(100):
        _, reward, terminated, truncated, info = env.step(hold)
        if terminated:
            break
    assert terminated and not truncated
    assert info["fallen"] and info["failure"] == ""
    assert info["reward_alive"] == 0.0
    assert reward == pytest.approx(info["reward_forward"] + info["reward_ctrl"])


def test_stepfield_flip_is_penalised() -> None:
    env = gym.make("planlearn/StepField-v0", field=generate("flat", 0, FieldConfig()))
    env.reset(seed=0)
    env.unwrapped.rover.place(-0.6, 0.0, roll_rad=1.3)  # on its side, before the field
    _, reward, terminated, truncated, info = env.step(1)
    assert terminated and not truncated
    assert info["status"] == "flipped"
    assert info["reward_failure"] == -env.unwrapped.config.failure_penalty
    assert reward == pytest.approx(sum(info[k] for k in REWARD_TERMS["planlearn/StepField-v0"]))


def test_stepfield_crossing_earns_the_bonus() -> None:
    env = gym.make("planlearn/StepField-v0", field=generate("flat", 0, FieldConfig()))
    env.reset(seed=0)
    rover = env.unwrapped.rover
    rover.place(rover.goal_x_m - 0.1, 0.0)  # just short of the goal line, facing it
    _, _, terminated, _, info = env.step(1)  # forward
    assert terminated and info["status"] == "success"
    assert info["reward_success"] == env.unwrapped.config.success_bonus
    assert info["reward_failure"] == 0.0
    with pytest.raises(RuntimeError, match="reset"):  # no second bonus for stepping a finished episode
        env.step(1)


def test_raw_image_fills_no_return() -> None:
    env = StepFieldEnv(observation="range_image", no_return_m=0.0)
    obs, _ = env.reset(seed=0)
    image = env.rover.range_image()
    assert obs.shape == image.range_m.shape
    assert (obs[~image.valid] == 0.0).all() and (~image.valid).any()
    np.testing.assert_allclose(obs[image.valid], image.range_m[image.valid], rtol=1e-6)


def test_features_mask_marks_missing_values() -> None:
    env = StepFieldEnv(observation="features")
    obs, _ = env.reset(seed=0)
    n = len(obs) // 2
    values, present = obs[:n], obs[n:]
    raw = env._extractor.extract(env.rover.range_image(), env.rover.attitude(), env.rover.pose(), None)
    np.testing.assert_array_equal(present, np.isfinite(raw).astype(np.float32))
    assert (values[present == 0] == env.config.missing_fill).all()
    assert env.observation_names[n + 3] == "present." + env.observation_names[3]


def test_bad_configuration_is_refused() -> None:
    with pytest.raises(ValueError, match="observation"):
        StepFieldEnv(observation="pixels")
    with pytest.raises(ValueError, match="pattern"):
        StepFieldEnv(patterns=("no-such-pattern",))
    with pytest.raises(ValueError, match="action_mode"):
        BipedWalkEnv(action_mode="torque")
    env = BipedWalkEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.full(12, np.nan, dtype=np.float32))


# ---- rendering: tests/sim/test_render.py renders every id headless (with no MUJOCO_GL set) and runs check_env ----


# ---- a standard RL library -------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_stable_baselines3_ppo_runs(env_id: str) -> None:
    torch = pytest.importorskip(
        "torch", reason="torch is not installed (optional: `pip install torch==2.13.0`, a CPU build on this machine)"
    )
    sb3 = pytest.importorskip(
        "stable_baselines3", reason="stable_baselines3 is not installed (optional: `pip install stable-baselines3`)"
    )
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    torch.set_num_threads(1)  # a few hundred steps: threads would only contend with the rest of the machine
    sb3_check_env(gym.make(env_id).unwrapped, warn=False)
    env = gym.make(env_id)
    model = sb3.PPO("MlpPolicy", env, n_steps=128, batch_size=64, n_epochs=1, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=256)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    env.close()


def test_vector_env_workers_make_the_ids(tmp_path) -> None:
    """Subprocess workers start fresh: a script that imports planlearn.envs has the ids in its spawned workers, and
    the "planlearn.envs:" prefix registers them in a worker whose main module imports nothing (``python -c``)."""
    import subprocess
    import sys

    script = tmp_path / "train.py"
    script.write_text(
        "import functools\nimport gymnasium as gym\nimport planlearn.envs  # registers the ids\n"
        "if __name__ == '__main__':\n"
        "    env = gym.vector.AsyncVectorEnv([functools.partial(gym.make, 'planlearn/StepField-v0')] * 2,"
        " context='spawn')\n"
        "    print(env.reset(seed=0)[0].shape)\n    env.close()\n"
    )
    bare = (
        "import functools, gymnasium as gym\n"
        "env = gym.vector.AsyncVectorEnv([functools.partial(gym.make, 'planlearn.envs:planlearn/StepField-v0')] * 2,"
        " context='spawn')\nprint(env.reset(seed=0)[0].shape)\nenv.close()\n"
    )
    env = {**os.environ, "MUJOCO_GL": "egl"}
    for argv in ([sys.executable, str(script)], [sys.executable, "-c", bare]):
        done = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=tmp_path, env=env)
        assert done.returncode == 0 and done.stdout.strip().startswith("(2, "), (argv[1], done.stderr[-2000:])
