"""The servo ramp: ``ramp_tick`` is the ``np.clip`` rule bit for bit, ``ramp_ticks`` never claims a
ramp needs more ticks than it does (a controller skips its "reached?" test until then), and the biped keeps its
per-tick step in line with its speeds."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.gait.robots.robot import JOINTS, Biped
from planlearn.gait.robots.servos import ramp_tick, ramp_ticks


def _clip_rule(setpoint: np.ndarray, target: np.ndarray, step: np.ndarray) -> None:
    setpoint += np.clip(target - setpoint, -step, step)  # the rule as Biped.tick wrote it before


def _case(rng: np.random.Generator, n: int = 12) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    scale = rng.choice([1e-12, 1e-3, 1.0, 3.0, 1e6])
    setpoint, target = rng.uniform(-scale, scale, n), rng.uniform(-scale, scale, n)
    target[rng.random(n) < 0.2] = 0.0
    target[rng.random(n) < 0.1] = -0.0
    same = rng.random(n) < 0.2
    target[same] = setpoint[same]
    step = 10.0 ** rng.uniform(-17, 0, n) * rng.choice([1.0, scale])
    return setpoint, target, step


def test_ramp_tick_is_the_clip_rule_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        setpoint, target, step = _case(rng)
        mine, theirs, scratch = setpoint.copy(), setpoint.copy(), np.empty_like(setpoint)
        for _ in range(50):
            ramp_tick(mine, target, -step, step, scratch)
            _clip_rule(theirs, target, step)
            assert mine.tobytes() == theirs.tobytes()


def _first_reached(setpoint: np.ndarray, target: np.ndarray, step: np.ndarray, limit: int) -> int:
    sp = setpoint.copy()
    for k in range(limit):
        if np.all(sp == target):
            return k
        _clip_rule(sp, target, step)
    return limit


def test_ramp_ticks_is_a_lower_bound_and_nearly_tight() -> None:
    rng = np.random.default_rng(1)
    for _ in range(150):
        setpoint, target, step = _case(rng, n=int(rng.integers(1, 5)))
        bound = ramp_ticks(setpoint, target, step)
        limit = min(bound + 3, 300)
        assert _first_reached(setpoint, target, step, limit) >= min(bound, limit), (setpoint, target, step)
    for _ in range(150):  # steps of the order of an ulp: each addition's rounding is as large as the step
        setpoint = rng.uniform(-3, 3, 3)
        ulp = np.spacing(np.abs(setpoint))
        target, step = setpoint + rng.integers(1, 60, 3) * ulp, rng.uniform(0.3, 3.0, 3) * ulp
        bound = ramp_ticks(setpoint, target, step)
        assert _first_reached(setpoint, target, step, bound + 3) >= bound, (setpoint, target, step)
    for _ in range(60):  # the controller's ramps: angles of a few tenths of a rad at 1e-3 .. 6 rad/s
        setpoint, target = rng.uniform(-1.5, 1.5, 6), rng.uniform(-1.5, 1.5, 6)
        step = rng.uniform(1e-3, 0.062, 6)
        bound = ramp_ticks(setpoint, target, step)
        assert bound <= _first_reached(setpoint, target, step, bound + 5) <= bound + 3


def test_ramp_ticks_of_nothing_is_zero() -> None:
    empty = np.empty(0)
    assert ramp_ticks(empty, empty, empty) == 0
    one = np.array([0.3])
    assert ramp_ticks(one, one, np.array([0.01])) == 0


def test_a_rejected_command_keeps_the_speeds_it_had_set() -> None:
    b = Biped()
    start = b.setpoints()
    with pytest.raises(ValueError):
        b.command({"l_knee": start["l_knee"] + 0.5, "r_knee": float("nan")}, {"l_knee": 1.0})
    b.tick()  # l_knee was set before the bad joint: it ramps at its new speed, 1 rad/s for 10 ms
    assert b.setpoints()["l_knee"] == start["l_knee"] + 1.0 * b.config.control_period
    assert 45 <= b.ramp_ticks(("l_knee",)) <= 49  # 0.49 rad left at 0.01 rad a tick, less a tick of margin
    assert set(b.setpoints()) == set(JOINTS)
