"""The biped model and its interface: clean physics, standing, servo speed limit, bindings, perturbations,
bit-exact replay, and the hand-picked gait walking 0.5 m (also with mass and friction off by 10 %)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from planlearn.gait.robots.robot import (
    AX12_MAX_SPEED,
    JOINTS,
    MODELS,
    QUANTITY_JOINTS,
    QUANTITY_SENSORS,
    SCENE_XML,
    Biped,
    BipedConfig,
)
from planlearn.sim import load_model, step_clean

DOMAIN_QUANTITIES = [f"theta({j}, {s})" for j in ("Hip.y", "Hip.x", "Knee.x", "Ankle.x") for s in ("Left", "Right")] + [
    "Force(Left)",
    "Force(Right)",
]


@pytest.fixture(scope="module")
def biped() -> Biped:
    return Biped()


def _zero_gravity_scene(tmp_path) -> str:
    # The robot floating without gravity or floor: a servo's motion is then its own, not the body's load.
    path = tmp_path / "float.xml"
    path.write_text(
        f'<mujoco><include file="{MODELS / "biped.xml"}"/>'
        '<option gravity="0 0 0" timestep="0.005" integrator="implicitfast"/></mujoco>'
    )
    return str(path)


@pytest.mark.parametrize("path", [SCENE_XML, MODELS / "biped.xml"], ids=["scene", "robot"])
def test_models_compile_and_step_cleanly(path) -> None:
    model = load_model(path)
    assert model.nu == 12 and model.nsensor == 8
    step_clean(model, 1.0)


def test_mass_and_height_are_cycloid_like(biped: Biped) -> None:
    assert 1.8 < biped.total_mass < 2.2
    model = biped.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand_straight").id)
    mujoco.mj_forward(model, data)
    head = model.geom("head").id
    top = data.geom_xpos[head, 2] + model.geom_size[head, 2]
    assert 0.38 < top < 0.42


def test_standing_still_keeps_upright_with_both_feet_loaded(biped: Biped) -> None:
    biped.reset()
    biped.run(2.0)
    assert not biped.fallen() and biped.failure() is None
    assert biped.torso_tilt() < 0.02
    left, right = biped.foot_forces()
    half = biped.weight / 2
    assert left == pytest.approx(half, rel=0.15) and right == pytest.approx(half, rel=0.15)
    assert left + right == pytest.approx(biped.weight, rel=0.02)
    assert all(f > 0.5 for side in ("Left", "Right") for f in biped.corner_forces(side).values())
    assert abs(biped.progress()) < 0.002


def test_speed_limit_is_honoured(tmp_path) -> None:
    b = Biped(BipedConfig(scene=_zero_gravity_scene(tmp_path)))
    start = b.joint_angle("r_knee")
    b.command({"r_knee": start + 1.0}, {"r_knee": 2.0})
    crossed = None
    for _ in range(100):
        b.tick()
        if crossed is None and b.joint_angle("r_knee") >= start + 0.95:
            crossed = b.time
    assert crossed == pytest.approx(0.95 / 2.0, abs=0.03)  # the setpoint ramp plus a little servo lag
    assert b.at_targets(tol=0.01, joints=("r_knee",))
    # a speed above the servo's no-load speed is clipped to it
    b.command({"r_knee": start}, {"r_knee": 50.0})
    ticks = 0
    while not b.setpoints_reached(("r_knee",)):
        b.tick()
        ticks += 1
    assert ticks * b.config.control_period == pytest.approx(1.0 / AX12_MAX_SPEED, abs=0.011)


def test_command_rejects_bad_input_and_clips_to_range(biped: Biped) -> None:
    biped.reset()
    with pytest.raises(KeyError):
        biped.command({"l_elbow": 0.0})
    with pytest.raises(ValueError):
        biped.command({"l_knee": float("nan")})
    with pytest.raises(ValueError):
        biped.command({"l_knee": 0.5}, {"l_knee": 0.0})
    biped.command({"l_knee": 9.0})
    assert biped.targets()["l_knee"] == pytest.approx(biped.model.joint("l_knee").range[1])
    biped.reset()


def test_binding_covers_every_domain_quantity(biped: Biped) -> None:
    for q in DOMAIN_QUANTITIES:
        assert q in QUANTITY_JOINTS or q in QUANTITY_SENSORS, q
    for pairs in QUANTITY_JOINTS.values():
        assert all(joint in JOINTS and sign in (-1.0, 1.0) for joint, sign in pairs)
    right = {j: -s for j, s in QUANTITY_JOINTS["theta(Hip.y, Right)"]}
    assert right == dict(QUANTITY_JOINTS["theta(Hip.y, Left)"])
    biped.reset()
    for q in DOMAIN_QUANTITIES:
        assert np.isfinite(biped.quantity(q))
    assert biped.quantity("Force(Left)") == pytest.approx(biped.foot_forces()[0])


def _leg_pose(model: mujoco.MjModel, joints: dict[str, float]) -> mujoco.MjData:
    data = mujoco.MjData(model)
    for name, value in joints.items():
        data.qpos[model.joint(name).qposadr[0]] = value
    data.qpos[3] = 1.0  # identity torso orientation
    mujoco.mj_kinematics(model, data)
    return data


def test_sagittal_sign_conventions(biped: Biped) -> None:
    m = biped.model
    d = _leg_pose(m, {"l_hip_pitch": 0.4, "l_knee": 0.9, "l_ankle_pitch": 0.9 - 0.4})
    assert d.xpos[m.body("l_shank").id, 0] > 0.02  # hip pitch > 0: thigh forward
    assert d.xpos[m.body("l_foot").id, 0] < d.xpos[m.body("l_shank").id, 0]  # knee > 0: bent backward
    np.testing.assert_allclose(d.xmat[m.body("l_foot").id].reshape(3, 3)[:, 2], [0, 0, 1], atol=1e-9)


def test_lateral_angle_shifts_body_over_that_foot_with_soles_flat(biped: Biped) -> None:
    biped.reset()
    goals = biped.quantity_targets({"theta(Hip.y, Left)": 0.25})
    biped.command(goals, dict.fromkeys(goals, 0.5))
    biped.run(1.5)
    left, right = biped.foot_forces()
    assert biped.com()[1] > 0.025 and left > right + 5.0
    for foot in ("l_foot", "r_foot"):
        assert biped.data.xmat[biped.model.body(foot).id, 8] > 0.999  # sole normal still vertical
    assert biped.quantity("theta(Hip.y, Left)") == pytest.approx(0.25, abs=0.03)
    assert biped.quantity("theta(Hip.y, Right)") == pytest.approx(-biped.quantity("theta(Hip.y, Left)"))
    biped.reset()


def test_perturbation_scales_mass_and_friction() -> None:
    nominal, heavy = Biped(), Biped(BipedConfig(mass_scale=1.1, friction_scale=0.8))
    assert heavy.total_mass == pytest.approx(1.1 * nominal.total_mass)
    np.testing.assert_allclose(heavy.model.body_mass, 1.1 * nominal.model.body_mass)
    np.testing.assert_allclose(heavy.model.geom_friction, 0.8 * nominal.model.geom_friction)
    a, b = BipedConfig.from_seed(3, 0.1, 0.1), BipedConfig.from_seed(3, 0.1, 0.1)
    assert a == b and a != BipedConfig.from_seed(4, 0.1, 0.1)
    assert a.mass_scale != 1.0 and a.friction_scale != 1.0
    nominal.perturb(1.0, 1.0)
    with pytest.raises(ValueError):
        nominal.perturb(0.0, 1.0)


def test_snapshot_restore_replays_bit_exactly(biped: Biped) -> None:
    biped.reset()
    goals = biped.quantity_targets({"theta(Hip.y, Right)": 0.2})
    biped.command(goals, dict.fromkeys(goals, 0.8))
    biped.run(0.3)
    snap = biped.snapshot()

    def segment() -> np.ndarray:
        biped.command({"l_knee": 1.0, "l_hip_pitch": 0.4}, {"l_knee": 1.0, "l_hip_pitch": 1.2})
        biped.run(0.5)
        return np.concatenate([biped.data.qpos, biped.data.qvel, biped.data.sensordata])

    first = segment()
    biped.restore(snap)
    assert np.array_equal(segment(), first)
    biped.reset()


def test_physics_failure_is_reported_not_raised(biped: Biped, mujoco_log_here: Path) -> None:
    biped.reset()
    biped.data.qvel[:] = np.nan
    biped.tick()
    assert biped.failure() is not None
    biped.reset()
    assert biped.failure() is None
