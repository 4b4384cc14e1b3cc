"""The MuJoCo layer: compile errors, named access, bit-exact snapshots, failures as values."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.sim import Sim, load_model, model_from_string, step_clean

PENDULUM = """
<mujoco model="pendulum">
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="arm" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.01"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="1"/>
    </body>
    <body name="box" pos="0.8 0 0.3">
      <freejoint/>
      <geom type="box" size="0.05 0.05 0.05" mass="0.2"/>
    </body>
  </worldbody>
  <actuator><motor name="torque" joint="hinge" ctrlrange="-1 1"/></actuator>
  <sensor><jointpos name="angle" joint="hinge"/></sensor>
</mujoco>
"""


def make_sim() -> Sim:
    return Sim(model_from_string(PENDULUM))


def test_compiles_and_steps_clean() -> None:
    sim = step_clean(model_from_string(PENDULUM), seconds=1.0)
    assert sim.time == pytest.approx(1.0, abs=1e-9)


def test_bad_xml_names_the_file(tmp_path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body><geom type='nosuch'/></body></worldbody></mujoco>")
    with pytest.raises(InputError, match=r"bad\.xml"):
        load_model(bad)
    with pytest.raises(InputError, match="no such MJCF file"):
        load_model(tmp_path / "missing.xml")


def test_named_access_and_missing_names() -> None:
    sim = make_sim()
    (adr,) = sim.joint_qpos_index(["hinge"])
    sim.data.qpos[adr] = 0.3
    mujoco.mj_forward(sim.model, sim.data)
    assert sim.sensor("angle")[0] == pytest.approx(0.3)
    assert sim.sensor_index(["angle"]).shape == (1,)
    with pytest.raises(InputError, match="no joint named 'elbow'"):
        sim.joint_qpos_index(["elbow"])


def test_snapshot_restore_replays_bit_exactly() -> None:
    sim = make_sim()
    (act,) = sim.actuator_index(["torque"])
    sim.data.ctrl[act] = 0.5
    sim.step(100)
    snap = sim.snapshot()
    sim.step(300)
    first = sim.data.qpos.copy(), sim.data.qvel.copy()
    sim.data.ctrl[act] = -1.0  # the control is part of the integration state and must come back
    sim.restore(snap)
    assert sim.data.ctrl[act] == 0.5
    sim.step(300)
    assert np.array_equal(first[0], sim.data.qpos) and np.array_equal(first[1], sim.data.qvel)
    with pytest.raises(ValueError):
        snap.state[0] = 1.0  # snapshots are immutable


def test_failure_is_reported_not_raised(mujoco_log_here: Path) -> None:
    sim = make_sim()
    assert sim.failure() is None
    sim.data.qvel[:] = np.nan
    sim.step(2)
    assert sim.failure() is not None  # MuJoCo resets on a bad state and warns; we surface it
    sim.reset()
    assert sim.failure() is None
