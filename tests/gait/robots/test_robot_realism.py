"""Servo and sensor realism: each effect does what it says and nothing else, is seeded per trial,
refuses bad values, and with every effect at zero the realism's tick path is the plain servo model bit for bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from planlearn.cli.gait_options import realism_config
from planlearn.gait.robots.realism import AX12_REALISM, AX12_UNIT, REALISM_PRESETS, RealismConfig, servo_law
from planlearn.gait.robots.robot import JOINTS, MODELS, Biped, BipedConfig


def _float_scene(tmp_path) -> str:
    # The robot floating without gravity or floor: a servo's motion is then its own, not the body's load.
    path = tmp_path / "float.xml"
    path.write_text(
        f'<mujoco><include file="{MODELS / "biped.xml"}"/>'
        '<option gravity="0 0 0" timestep="0.005" integrator="implicitfast"/></mujoco>'
    )
    return str(path)


def _floating(tmp_path, **realism: float) -> Biped:
    return Biped(BipedConfig(scene=_float_scene(tmp_path), realism=RealismConfig(**realism)))  # type: ignore[arg-type]


def _ticks(b: Biped, n: int) -> None:
    for _ in range(n):
        b.tick()


def test_defaults_build_no_realism_and_the_null_realism_path_is_bit_identical() -> None:
    assert Biped().realism is None
    # a push scheduled after the ticks below runs every tick through the realism path without changing anything
    late = RealismConfig(push_dv_mps=0.05, push_start_s=100.0, push_end_s=100.0)
    plain, realistic = Biped(), Biped(BipedConfig(realism=late))
    assert realistic.realism is not None
    for b in (plain, realistic):
        b.command({"l_hip_roll": 0.2, "r_hip_roll": 0.2, "l_ankle_roll": -0.2, "r_ankle_roll": -0.2}, None)
        _ticks(b, 60)
    assert np.array_equal(plain.data.qpos, realistic.data.qpos)
    assert plain.foot_forces() == realistic.foot_forces()


def test_goals_are_whole_ax12_units_inside_the_joint_range() -> None:
    b = Biped(BipedConfig(realism=RealismConfig(goal_step_rad=AX12_UNIT)))
    rng = np.random.default_rng(0)
    for name, value in zip(JOINTS, rng.uniform(-3.0, 3.0, len(JOINTS)), strict=True):
        b.command({name: float(value)})
    lo, hi = b.model.actuator_ctrlrange[b._act].T
    units = np.array(list(b.targets().values())) / AX12_UNIT
    assert np.allclose(units, np.round(units), atol=1e-9)  # multiples of 0.293 deg
    assert np.all((units * AX12_UNIT >= lo - 1e-12) & (units * AX12_UNIT <= hi + 1e-12))
    assert math.degrees(AX12_UNIT) == pytest.approx(0.2933, abs=1e-4)


def test_read_back_is_rounded_noisy_with_the_documented_sd_and_seeded(tmp_path) -> None:
    b = _floating(tmp_path, read_step_rad=AX12_UNIT)
    _ticks(b, 3)
    read = np.array(list(b.joint_angles().values()))
    assert np.allclose(read / AX12_UNIT, np.round(read / AX12_UNIT), atol=1e-9)
    assert np.all(np.abs(read - b.data.qpos[b._qadr]) <= AX12_UNIT / 2 + 1e-12)

    sd = 0.002
    errors = []
    noisy = _floating(tmp_path, read_noise_sd_rad=sd, seed=3)
    for _ in range(100):
        noisy.tick()
        errors.append(np.array(list(noisy.joint_angles().values())) - noisy.data.qpos[noisy._qadr])
    assert np.std(errors) == pytest.approx(sd, rel=0.1)
    assert noisy.joint_angle("l_knee") == noisy.joint_angles()["l_knee"]  # one sample per tick, every reader
    again = _floating(tmp_path, read_noise_sd_rad=sd, seed=3)
    _ticks(again, 100)
    assert again.joint_angles() == noisy.joint_angles()


def test_deadband_leaves_errors_within_the_compliance_margin_uncorrected(tmp_path) -> None:
    margin = math.radians(1.0)
    for offset, moves in ((0.7 * margin, False), (3.0 * margin, True)):
        b = _floating(tmp_path, deadband_rad=margin)
        start = float(b.data.qpos[b._qadr[0]])
        b.command({"l_hip_yaw": start + offset})
        _ticks(b, 40)
        travelled = float(b.data.qpos[b._qadr[0]]) - start
        if moves:  # corrected until the error is inside the margin, and no further
            assert offset - margin - 1e-3 <= travelled <= offset + 1e-3
        else:
            assert abs(travelled) < 1e-4
    _, engaged = servo_law(np.zeros(3), np.array([0.0, -0.5, -2.0]) * margin, np.zeros(3), 0.0, margin)
    assert engaged.tolist() == [False, False, False]  # the servo's own reading says within: no torque


def test_backlash_is_free_play_of_half_the_band_each_way(tmp_path) -> None:
    play = math.radians(1.0)
    for offset in (0.4 * play, 4.0 * play):
        b = _floating(tmp_path, backlash_rad=play)
        start = float(b.data.qpos[b._qadr[0]])
        b.command({"l_hip_yaw": start + offset})
        _ticks(b, 60)
        travelled = float(b.data.qpos[b._qadr[0]]) - start
        if offset < play / 2:  # within half the play the gears never engage: the joint does not move
            assert abs(travelled) < 1e-4
        else:  # pushed to the band's near edge; it may coast on into the play, never past the band's far side
            assert offset - play / 2 - 1e-3 <= travelled <= offset + play / 2
    # the law: torque kp * (e - b/2) beyond the band edge, none inside it
    ctrl, engaged = servo_law(np.zeros(2), np.array([-0.2, -2.0]) * play, np.zeros(2), play, 0.0)
    assert engaged.tolist() == [False, True]
    assert ctrl[1] - (-2.0 * play) == pytest.approx(1.5 * play)


def test_foot_sensor_noise_has_the_documented_sd_drift_and_threshold() -> None:
    b = Biped(BipedConfig(realism=RealismConfig(force_noise_frac=0.05, seed=1)))
    ratios = []
    for _ in range(60):
        b.tick()
        truth = b.data.sensordata[np.concatenate([b._pad_adr["Left"], b._pad_adr["Right"]])]
        read = np.array(list(b.corner_forces("Left").values()) + list(b.corner_forces("Right").values()))
        ratios.append(read / truth - 1.0)
        assert b.foot_forces() == (pytest.approx(read[:4].sum()), pytest.approx(read[4:].sum()))
        assert b.quantity("Force(Left)") == b.foot_force("Left") == b.foot_forces()[0]
    assert np.std(ratios) == pytest.approx(0.05, rel=0.15)
    assert abs(np.mean(ratios)) < 0.01

    drift = Biped(BipedConfig(realism=RealismConfig(force_drift_sd=0.05, seed=1)))
    gains = []
    for _ in range(3):
        drift.reset()
        truth = drift.data.sensordata[drift._pad_adr["Left"]]
        gains.append(np.array(list(drift.corner_forces("Left").values())) / truth)
        drift.tick()
        later = np.array(list(drift.corner_forces("Left").values())) / drift.data.sensordata[drift._pad_adr["Left"]]
        assert np.allclose(later, gains[-1])  # a gain per sensor and trial, constant through the trial
    assert not np.allclose(gains[0], gains[1])  # a new one each trial

    dead = Biped(BipedConfig(realism=RealismConfig(force_min_n=5.0)))
    assert set(dead.corner_forces("Left").values()) == {0.0}  # each corner carries ~2.4 N standing
    assert not dead.in_contact("Left")


def test_one_push_per_trial_of_the_documented_impulse_seeded_per_trial() -> None:
    cfg = RealismConfig(push_dv_mps=0.05, push_duration_s=0.05, push_start_s=0.05, push_end_s=0.25, seed=2)
    b = Biped(BipedConfig(realism=cfg))
    r = b.realism
    assert r is not None
    b.reseed(7)
    draws = []
    for _ in range(2):
        b.reset()
        pushed_ticks, impulse = 0, np.zeros(3)
        for _ in range(40):
            b.tick()
            if r.pushed > pushed_ticks:  # this tick's physics ran with the push on
                pushed_ticks = r.pushed
                impulse += r.push_force * b.config.control_period
                if r.pushed < 5:
                    assert np.array_equal(b.data.xfrc_applied[b._torso, :3], r.push_force)
        assert pushed_ticks == 5  # once, 0.05 s of 10 ms ticks
        assert not b.data.xfrc_applied.any()  # and then off
        assert 0.05 <= r.push_at_s <= 0.25
        assert np.linalg.norm(impulse) == pytest.approx(b.total_mass * 0.05)
        assert impulse[2] == 0.0
        draws.append((r.push_at_s, tuple(r.push_force)))
    assert draws[0] != draws[1]
    again = Biped(BipedConfig(realism=cfg))
    again.reseed(7)
    again.reset()
    assert again.realism is not None and (again.realism.push_at_s, tuple(again.realism.push_force)) == draws[0]


def test_floor_tilt_is_per_trial_within_the_bound_and_seeded() -> None:
    cfg = RealismConfig(tilt_max_deg=2.0, seed=4)
    b = Biped(BipedConfig(realism=cfg, settle_time=0.1))
    tilts = []
    for _ in range(3):
        b.reset()
        g = b.model.opt.gravity
        angle = math.degrees(math.acos(-g[2] / np.linalg.norm(g)))
        assert angle <= 2.0 + 1e-9 and b.time == 0.0
        assert angle == pytest.approx(math.degrees(b.realism.tilt_rad))  # type: ignore[union-attr]
        tilts.append(tuple(g))
        _ticks(b, 5)
        assert tuple(b.model.opt.gravity) == tilts[-1]  # one incline for the whole trial
    assert len(set(tilts)) == 3
    assert np.linalg.norm(tilts[0]) == pytest.approx(9.81)


def test_same_seed_same_trial_and_snapshots_replay_with_realism() -> None:
    def run(seed: int) -> tuple[np.ndarray, tuple[float, float]]:
        b = Biped(BipedConfig(realism=dataclasses.replace(AX12_REALISM, seed=seed, push_start_s=0.1, push_end_s=0.3)))
        b.reseed(1)
        b.reset()
        b.command({"l_hip_roll": 0.2, "r_hip_roll": 0.2, "l_ankle_roll": -0.2, "r_ankle_roll": -0.2})
        _ticks(b, 30)
        return b.data.qpos.copy(), b.foot_forces()

    first, second, other = run(0), run(0), run(1)
    assert np.array_equal(first[0], second[0]) and first[1] == second[1]
    assert not np.array_equal(first[0], other[0])

    b = Biped(BipedConfig(realism=AX12_REALISM))
    _ticks(b, 10)
    snap = b.snapshot()
    _ticks(b, 20)
    ahead = (b.data.qpos.copy(), b.foot_forces(), b.joint_angles())
    b.restore(snap)
    _ticks(b, 20)
    assert np.array_equal(ahead[0], b.data.qpos) and ahead[1] == b.foot_forces() and ahead[2] == b.joint_angles()


@pytest.mark.parametrize(
    "bad",
    [{"backlash_rad": -0.01}, {"deadband_rad": 1.0}, {"force_noise_frac": float("nan")}, {"tilt_max_deg": 45.0},
     {"push_duration_s": 0.0}, {"push_start_s": 5.0, "push_end_s": 1.0}, {"seed": -1}],
)  # fmt: skip
def test_bad_values_are_refused_in_one_line(bad: dict[str, float]) -> None:
    with pytest.raises(ValueError, match="RealismConfig") as err:
        RealismConfig(**bad)  # type: ignore[arg-type]
    assert "\n" not in str(err.value)


def test_cli_preset_and_overrides() -> None:
    import argparse

    from planlearn.cli.gait_options import add_realism_options
    from planlearn.errors import OptionError

    assert not REALISM_PRESETS["off"].enabled and AX12_REALISM.enabled
    p = argparse.ArgumentParser()
    add_realism_options(p)
    assert realism_config(p.parse_args([])) == RealismConfig()
    assert realism_config(p.parse_args(["--robot-noise", "ax12"])) == AX12_REALISM
    got = realism_config(p.parse_args(["--robot-noise", "ax12", "--backlash-deg", "2", "--tilt-deg", "0"]))
    assert got == dataclasses.replace(AX12_REALISM, backlash_rad=math.radians(2.0), tilt_max_deg=0.0)
    with pytest.raises(SystemExit):
        p.parse_args(["--backlash-deg", "50"])  # refused by the option itself: "expected a number from 0 to 11.5"
    with pytest.raises(OptionError, match="push window must start before it ends"):
        realism_config(p.parse_args(["--push-start-s", "30", "--push-end-s", "10"]))


def test_experiment_records_the_realism_only_when_on() -> None:
    from planlearn.gait.learning.experiment import GaitConfig

    assert "realism" not in GaitConfig().to_json()  # files written before the realism existed still resume
    on = GaitConfig(realism=dataclasses.replace(AX12_REALISM, seed=5))
    assert on.to_json()["realism"]["seed"] == 5
    assert GaitConfig.from_json(on.to_json()) == on
