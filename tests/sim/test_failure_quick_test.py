"""``Sim.failure``'s quick test (issue 11 §4) answers exactly what the full test answers: no warning counted since
the base and a finite state give ``None``; anything else (including a finite state whose sum overflows) is decided
by the full test."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planlearn.sim import Sim, model_from_string

PENDULUM = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom type="plane" size="2 2 0.1"/>
    <body pos="0 0 1"><joint type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03"/></body>
    <body pos="0.8 0 0.3"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>
  </worldbody>
</mujoco>
"""


def _both(sim: Sim) -> tuple[str | None, str | None]:
    return sim.failure(), sim._failure()


def test_a_clean_state_is_no_failure() -> None:
    sim = Sim(model_from_string(PENDULUM))
    sim.step(50)
    assert _both(sim) == (None, None)


def test_non_finite_state_found_by_the_quick_test_and_named_by_the_full_one() -> None:
    sim = Sim(model_from_string(PENDULUM))
    for field, value in (("qpos", np.nan), ("qvel", np.inf), ("qvel", -np.inf)):
        sim.reset()
        getattr(sim.data, field)[-1] = value  # written after the step: no MuJoCo warning yet
        assert _both(sim) == ("non-finite state", "non-finite state")


def test_a_finite_state_whose_sum_overflows_is_not_a_failure() -> None:
    sim = Sim(model_from_string(PENDULUM))
    sim.data.qvel[:2] = 1.5e308  # finite, but their sum is not
    assert _both(sim) == (None, None)


def test_warnings_counted_since_the_base_are_failures_until_the_next_reset(mujoco_log_here: Path) -> None:
    sim = Sim(model_from_string(PENDULUM))
    sim.data.qvel[:] = np.nan
    sim.step(2)  # MuJoCo warns (bad qvel) and resets the state, which is finite again
    assert np.isfinite(sim.data.qvel).all()
    assert _both(sim)[0] == _both(sim)[1] == "MuJoCo warning mjWARN_BADQVEL"
    snap = sim.snapshot()
    sim.restore(snap)  # a restore re-bases the counts
    assert _both(sim) == (None, None)
