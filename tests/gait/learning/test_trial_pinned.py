"""Trial outcomes pinned to the figures the controller gave before its hot loop was optimised, per MuJoCo version.

The optimisation must not change the gait: the reference gait and seeded random feasible points give the same
distance, end reason, simulated time, number of actions started and number of control ticks as the original
per-tick Python controller (values recorded with it, rounded to 1e-9). The long trials are ``slow``.

Three random-point distances (plain 1, 6 and 7) were re-recorded when the plan's bounds moved from scipy's
``linprog`` to one warm-started ``highspy`` model: the bounds differ by at most 2.3e-16, so the seeded points move
by a few ulps and those trials by 9e-8, 8e-6 and 1.1e-3 m (the last a 60-s trial); every end reason, time and
action count stayed the same, and so did every other pin.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from planlearn.gait.learning.analysis import reference_point
from planlearn.gait.learning.controller import PlanController
from planlearn.gait.learning.hillclimb import TrialOutcome
from planlearn.gait.robots.realism import AX12_REALISM
from planlearn.gait.robots.robot import Biped, BipedConfig

_CONFIGS = {
    "plain": BipedConfig(),
    "perturbed": BipedConfig(mass_scale=0.9, friction_scale=1.1),
    "ax12": BipedConfig(realism=AX12_REALISM),  # the realism's own per-tick path
}
# (config, point, distance m, reason, simulated time s, actions started); point is "reference" or a seed of
# ``space.sample_feasible(np.random.default_rng(seed))``. Recorded per MuJoCo version: its contact solver's
# floating point decides the last digits. A version not recorded here skips the exact pins and runs the checks that
# hold on every version (the same end, actions and ticks; the distance within 5 mm and the time within 0.05 s of
# the first record).
_SLOW = {
    "4.0.1": [
        ("plain", "reference", 0.511625593, "target", 49.60, 60),
        ("plain", 2, 0.509106361, "target", 50.46, 48),
        ("plain", 6, 0.505485277, "target", 52.56, 71),
        ("plain", 7, 0.212271760, "time limit", 60.00, 41),
        ("perturbed", "reference", 0.514298306, "target", 49.46, 59),
        ("ax12", "reference", 0.510217823, "target", 59.82, 72),
    ],
    "4.2.0": [
        ("plain", "reference", 0.511709465, "target", 49.60, 60),
        ("plain", 2, 0.509108411, "target", 50.46, 48),
        ("plain", 6, 0.505457644, "target", 52.56, 71),
        ("plain", 7, 0.212219950, "time limit", 60.00, 41),
        ("perturbed", "reference", 0.514262170, "target", 49.46, 59),
        ("ax12", "reference", 0.510189375, "target", 59.82, 72),
    ],
}
_FAST = {
    "4.0.1": [
        ("plain", 0, 0.047716259, "fall", 5.31, 7),
        ("plain", 1, 0.009015797, "fall", 1.49, 3),
        ("plain", 3, 0.0, "fall", 3.12, 3),
        ("plain", 4, 0.082233027, "fall", 5.67, 8),
        ("plain", 5, 0.0, "fall", 3.85, 3),
        ("perturbed", 0, 0.048093195, "fall", 5.40, 7),
        ("perturbed", 1, 0.013334527, "fall", 1.47, 3),
        ("ax12", 0, 0.025013696, "fall", 3.42, 4),
        ("ax12", 1, 0.015957628, "fall", 1.77, 3),
    ],
    "4.2.0": [
        ("plain", 0, 0.047503451, "fall", 5.32, 7),
        ("plain", 1, 0.009013923, "fall", 1.49, 3),
        ("plain", 3, 0.0, "fall", 3.12, 3),
        ("plain", 4, 0.084007150, "fall", 5.67, 8),
        ("plain", 5, 0.0, "fall", 3.85, 3),
        ("perturbed", 0, 0.048093214, "fall", 5.40, 7),
        ("perturbed", 1, 0.013334752, "fall", 1.47, 3),
        ("ax12", 0, 0.025010741, "fall", 3.42, 4),
        ("ax12", 1, 0.015966771, "fall", 1.77, 3),
    ],
}
FIRST = "4.0.1"  # the record the checks of an unrecorded version compare with
PINNED = mujoco.__version__ in _SLOW
_NOT_PINNED = (
    f"outcomes pinned for MuJoCo {', '.join(_SLOW)}; this is {mujoco.__version__}: the cross-version checks run"
)
_IS_PINNED = f"MuJoCo {mujoco.__version__}'s outcomes are pinned exactly"


@pytest.fixture(scope="module")
def runners(gait_problem) -> dict[str, PlanController]:
    plan, constraints = gait_problem.plan, gait_problem.constraints
    return {name: PlanController(Biped(cfg), plan, constraints) for name, cfg in _CONFIGS.items()}


def _run(runners, gait_problem, config: str, point: str | int) -> tuple[TrialOutcome, int, float]:
    """A case's outcome, its actions started and its control ticks."""
    space = gait_problem.constraints.space
    x = reference_point(space.free) if point == "reference" else space.sample_feasible(np.random.default_rng(point))
    runner = runners[config]
    runner.biped.reseed(0)  # the realism's draws: trial 0 of stream 0 whatever ran before
    outcome = runner.run(space.to_assignment(x))
    return outcome, len(runner.log), outcome.sim_time_s / runner.biped.config.control_period


def _check(runners, gait_problem, case: tuple, distance_tol: float = 1e-9, time_tol: float = 1e-9) -> None:
    config, point, distance, reason, time, actions = case
    outcome, started, ticks = _run(runners, gait_problem, config, point)
    assert (outcome.reason, started) == (reason, actions)
    assert outcome.distance_m == pytest.approx(distance, abs=distance_tol)
    assert outcome.sim_time_s == pytest.approx(time, abs=time_tol)
    assert ticks == pytest.approx(round(ticks), abs=1e-6)  # a whole number of control ticks


def _cases(table: dict[str, list[tuple]]) -> list[tuple]:
    return table.get(mujoco.__version__, table[FIRST])


@pytest.mark.skipif(not PINNED, reason=_NOT_PINNED)
@pytest.mark.parametrize("case", _cases(_FAST), ids=lambda c: f"{c[0]}-{c[1]}")
def test_short_trials_match_the_recorded_outcomes(runners, gait_problem, case: tuple) -> None:
    _check(runners, gait_problem, case)


@pytest.mark.slow
@pytest.mark.skipif(not PINNED, reason=_NOT_PINNED)
@pytest.mark.parametrize("case", _cases(_SLOW), ids=lambda c: f"{c[0]}-{c[1]}")
def test_long_trials_match_the_recorded_outcomes(runners, gait_problem, case: tuple) -> None:
    _check(runners, gait_problem, case)


@pytest.mark.skipif(PINNED, reason=_IS_PINNED)
@pytest.mark.parametrize("case", _FAST[FIRST] + _SLOW[FIRST], ids=lambda c: f"{c[0]}-{c[1]}")
def test_trials_end_as_on_every_recorded_version(runners, gait_problem, case: tuple) -> None:
    _check(runners, gait_problem, case, distance_tol=0.005, time_tol=0.05)


def test_the_recorded_versions_agree_within_the_cross_version_tolerance() -> None:
    """What the cross-version check allows holds between the versions recorded (it can fail: a new record that
    ends otherwise, or walks more than 5 mm farther, breaks it)."""
    for table in (_FAST, _SLOW):
        for version, cases in table.items():
            for got, first in zip(cases, table[FIRST], strict=True):
                assert got[:2] == first[:2] and (got[3], got[5]) == (first[3], first[5]), (version, got)
                assert abs(got[2] - first[2]) <= 0.005 and abs(got[4] - first[4]) <= 0.05, (version, got)


def test_a_trial_is_the_same_whatever_ran_before(runners, gait_problem) -> None:
    # The fast path's cached state (views, ramps) must not leak between trials: the same point twice,
    # with another point between, gives bit-identical outcomes and logs.
    space = gait_problem.constraints.space
    runner = runners["plain"]
    a, b = (space.to_assignment(space.sample_feasible(np.random.default_rng(s))) for s in (0, 4))
    first, log = runner.run(a), list(runner.log)
    runner.run(b)
    assert runner.run(a) == first and runner.log == log
