import copy
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from planlearn.errors import PlanlearnError
from planlearn.gait.language.expr import Term
from planlearn.gait.learning.experiment import GaitConfig, problem
from planlearn.gait.planning.constraints import solve_plan
from planlearn.gait.planning.domains import load_domain
from planlearn.gait.planning.planner import find_loop_plan

ROOT = Path(__file__).resolve().parents[3]
WALKING = ROOT / "src/planlearn/gait/language/domains/walking.domain"
DATA = Path(__file__).resolve().parents[2] / "data" / "domains"
M = 1e-3  # the default margin for strict inequalities


def _solve(path: Path, margin: float = M, **ties):
    domain = load_domain(path)
    return solve_plan(domain, find_loop_plan(domain), margin=margin, **ties)


@cache
def _walking(tie_prefix: bool, symmetric: bool):  # call positionally: the cache keys keywords apart
    default = GaitConfig()
    if (tie_prefix, symmetric, M) == (default.tie_prefix, default.symmetric, default.margin):
        return problem(default).constraints  # the experiment's own, solved once per process for every test
    return _solve(WALKING, tie_prefix=tie_prefix, symmetric=symmetric)  # a few seconds each: solve once


@pytest.fixture(scope="module")
def walking():
    return _walking(False, False)  # every instance with its own parameters


@pytest.fixture(scope="module")
def tied():
    # The experiment's space: the run-up reuses the loop's parameters, a right step the left step's.
    assert GaitConfig().tie_prefix and GaitConfig().symmetric
    return _walking(True, True)


@pytest.fixture(scope="module")
def toy():
    return _solve(DATA / "toy_lp.domain")


def _bounds(result, name):
    b = result.final_bounds[name]
    return b.lower, b.upper


def test_toy_bounds_equal_the_hand_computed_ones(toy):
    # Plan: 1:Up, then the loop 2:Down, 3:Up.  q1 > p1 + eps, p1 >= 0.25 (state 1); p1 > q2 (state 2);
    # q3 > p3 + eps, p3 >= 0.25 (state 3); p3 > q2 (state 4, the second pass); q <= 1, p <= 2, eps >= 0.
    expected = {
        "1:Up(A).q(A)": (0.25 + M, 1.0),
        "1:Up(A).p(A)": (0.25, 1.0 - M),
        "eps": (0.0, 0.75 - M),
        "2:Down(A).q(A)": (0.0, 1.0 - 2 * M),
        "3:Up(A).q(A)": (0.25 + M, 1.0),
        "3:Up(A).p(A)": (0.25, 1.0 - M),
    }
    assert {v.name for v in toy.parameters} == set(expected)
    for name, (lo, hi) in expected.items():
        assert _bounds(toy, name) == pytest.approx((lo, hi), abs=1e-9), name
    assert toy.space.free == tuple(v.name for v in toy.parameters)  # no equalities: all free


def test_toy_bounds_are_propagated_state_by_state(toy):
    by_state = {s.index: s.bounds for s in toy.states}
    assert set(by_state[0]) == {"init.q(A)", "init.p(A)"}
    assert (by_state[1]["eps"].lower, by_state[1]["eps"].upper) == pytest.approx((0.0, 0.75 - M))
    assert "2:Down(A).q(A)" not in by_state[1]
    assert by_state[2]["2:Down(A).q(A)"].upper == pytest.approx(1 - 2 * M)
    for earlier, later in zip(toy.states, toy.states[1:], strict=False):  # bounds only ever tighten
        for name, b in earlier.bounds.items():
            assert later.bounds[name].lower >= b.lower - 1e-9 and later.bounds[name].upper <= b.upper + 1e-9


def test_margin_is_configurable():
    wide = _solve(DATA / "toy_lp.domain", margin=0.05)
    assert _bounds(wide, "1:Up(A).q(A)")[0] == pytest.approx(0.30)
    assert _bounds(wide, "2:Down(A).q(A)")[1] == pytest.approx(0.90)


def test_infeasible_plan_lists_exactly_the_conflicting_literals():
    with pytest.raises(PlanlearnError) as info:
        _solve(DATA / "toy_wrap.domain")
    msg = str(info.value)
    assert "toy_wrap.domain" in msg and "infeasible at state 5" in msg
    listed = [line.strip() for line in msg.splitlines()[1:]]
    assert listed == [
        # each names the domain line of the add list it comes from (toy_wrap.domain lines 19 and 12)
        "state 4: 4:SetP(A).p(A) > 3:SetQ(A).q(A)    [p(A) > q(A), added by 4:SetP(A) (line 19)]",
        "state 5: 3:SetQ(A).q(A) > 4:SetP(A).p(A)    [q(A) > p(A), added by 3:SetQ(A) (line 12) (repeat)]",
    ]


def test_walking_bounds_are_finite_and_non_empty(walking):
    for v in walking.parameters:
        lo, hi = _bounds(walking, v.name)
        assert np.isfinite(lo) and np.isfinite(hi) and lo <= hi, v.name
        assert v.lower - 1e-9 <= lo and hi <= v.upper + 1e-9  # inside the joint limits
    space = walking.space
    assert np.all(space.lower < space.upper)  # every learned parameter has room to move
    # Table 2 only says theta(Hip.y, a) > 0 (solved as >= margin) and nothing later bounds the sway, so its
    # upper bound is the hip roll range, +-0.5 rad. The mirrored sway's parameter theta(Hip.y, Right)
    # commands theta(Hip.y, Left) = -p, which must be < 0: the same interval.
    for sway in ("1:SwaySideways(Left,Right).theta(Hip.y, Left)", "5:SwaySideways(Right,Left).theta(Hip.y, Right)"):
        assert _bounds(walking, sway) == pytest.approx((M, 0.5)), sway
    assert _bounds(walking, "eps") == pytest.approx((0.0, 20 - 2 * M))  # Force(L) > Force(R) + eps > eps
    # The lifted knee is not bounded by its own range [0, 2.3] but by the ankle's: after LiftFwd the foot
    # is level, ankle = knee - swing hip <= 1.2, and the swing hip is at most 0.5 - margin (it and the
    # stance hip, > 0, add up to the crouch knee 0.5 when PlaceLeg levels both feet).
    assert _bounds(walking, "2:LiftLeg(Right,Left).theta(Knee.x, Right)") == pytest.approx((M, 1.2 + 0.5 - M))
    assert _bounds(walking, "2:LiftLeg(Right,Left).theta(Hip.x, Right)") == pytest.approx((M, 1.6))
    # Stance hip at the end of LiftFwd: > 0, and 2 hip < knee = 0.5 (the body has passed over the foot).
    assert _bounds(walking, "3:LiftFwd(Right,Left).theta(Hip.x, Left)") == pytest.approx((M, 0.25 - M))
    # Table 3's rate ordering lifts the hip rate's floor and lowers the knee rate's ceiling by the margin.
    assert _bounds(walking, "2:LiftLeg(Right,Left).rate(theta(Hip.x, Right))") == pytest.approx((0.2 + M, 6))
    assert _bounds(walking, "2:LiftLeg(Right,Left).rate(theta(Knee.x, Right))") == pytest.approx((0.2, 6 - M))


def test_walking_free_parameters(walking):
    space = walking.space
    kinds = {v.name: v.kind for v in walking.parameters}
    free_kinds = [kinds[n] for n in space.free]
    # 43 parameters: 4 sways (1), 4 LiftLegs (3 joints + 2 rates), 3 LiftFwds (2 hips, 2 ankles),
    # 3 PlaceLegs (knee, ankle) and eps.
    assert len(space.names) == len(walking.parameters) == 4 + 4 * 5 + 3 * 4 + 3 * 2 + 1
    # PlaceLeg sets the knee equal to the stance knee, which is the crouch's 0.5 in s4 (nothing has set
    # the left knee yet) and, by induction, after every PlaceLeg: all three PlaceLeg knees are 0.5.
    for place in ("4:PlaceLeg(Right,Left).theta(Knee.x, Right)", "8:PlaceLeg(Left,Right).theta(Knee.x, Left)"):
        assert str(space.dependent[place]) == "0.5"
    # So hip(x) + hip(y) = 0.5 at every PlaceLeg: each LiftFwd has one free hip.
    values = space.to_assignment(space.sample_feasible(np.random.default_rng(1)))
    for k, x, y in ((3, "Right", "Left"), (7, "Left", "Right"), (11, "Right", "Left")):
        fwd = f"{k}:LiftFwd({x},{y}).theta(Hip.x, "
        assert values[fwd + x + ")"] + values[fwd + y + ")"] == pytest.approx(0.5), k
        assert sum(n.startswith(fwd) for n in space.free) == 1, k
    # Wrap-around: the loop starts with 7:LiftFwd(Left,Right), whose one ankle parameter levels the left
    # foot after the prefix's 6:LiftLeg and after the loop's 14:LiftLeg alike, so their knees are equal.
    assert (
        str(space.dependent["14:LiftLeg(Left,Right).theta(Knee.x, Left)"])
        == "6:LiftLeg(Left,Right).theta(Knee.x, Left)"
    )
    ankle = space.dependent["2:LiftLeg(Right,Left).theta(Ankle.x, Right)"]
    assert str(ankle) == "2:LiftLeg(Right,Left).theta(Knee.x, Right) - 2:LiftLeg(Right,Left).theta(Hip.x, Right)"
    # 23 learned: eps, 4 sways, 4 x LiftLeg (hip, knee, two rates) less the one knee above, 3 LiftFwd hips.
    assert len(space.free) == 1 + 4 + (4 * 4 - 1) + 3
    assert free_kinds.count("rate") == 8 and free_kinds.count("global") == 1


@pytest.mark.slow
@pytest.mark.parametrize(
    ("tie_prefix", "symmetric", "free"),
    [
        (False, False, 23),
        # The prefix is the loop's tail (9..14): only the loop's 8 instances are left: eps, 2 sways,
        # 2 x LiftLeg (4 each, the wrap-around knee tie is now a prefix tie) and 2 LiftFwd hips.
        (True, False, 1 + 2 + 2 * 4 + 2),
        # 11..14 reuse 7..10; the prefix keeps its own: sways 1 and 5, LiftLeg 2 (4) and 6 (3: its knee
        # equals 14's by wrap-around, which is 10's), LiftFwd 3 (1); the loop adds 7, 9 and 10 (1 + 1 + 4).
        (False, True, 1 + 2 + 4 + 3 + 1 + 1 + 1 + 4),
        (True, True, 7),
    ],
)
def test_free_parameter_counts_of_the_tie_options(tie_prefix, symmetric, free):
    result = _walking(tie_prefix, symmetric)
    assert len(result.space.free) == free
    assert len(result.parameters) == 43  # ties add equalities, never remove a parameter


def test_tying_the_prefix_to_the_loop_leaves_13_free_parameters():
    space = _walking(True, False).space
    prefix = tuple(f"{k}:" for k in range(1, 7))
    assert len(space.free) == 13 and all(not n.startswith(prefix) for n in space.free)
    assert (
        str(space.dependent["2:LiftLeg(Right,Left).theta(Knee.x, Right)"])
        == "10:LiftLeg(Right,Left).theta(Knee.x, Right)"
    )
    values = space.to_assignment(space.sample_feasible(np.random.default_rng(2)))
    assert (
        values["1:SwaySideways(Left,Right).theta(Hip.y, Left)"]
        == values["9:SwaySideways(Left,Right).theta(Hip.y, Left)"]
    )
    # Without symmetry the two sways of the loop are independent.
    sways = space.sample_feasible(np.random.default_rng(2), 2)
    index = [space.free.index(f"{k}:SwaySideways({a}).theta(Hip.y, {b})") for k, a, b in
             ((9, "Left,Right", "Left"), (13, "Right,Left", "Right"))]  # fmt: skip
    assert not np.allclose(sways[:, index[0]], sways[:, index[1]])
    toy = load_domain(DATA / "toy_entail.domain")  # prefix Lower, Prepare is not the tail Go, Prepare
    with pytest.raises(PlanlearnError, match="cannot tie the prefix"):
        solve_plan(toy, find_loop_plan(toy), tie_prefix=True)


# The free parameter's role (action, the part of its name after the action) -> the instance indices it may
# belong to. Which of two tied names the elimination keeps is its business; the role is the contract.
def _role(name: str) -> str:
    if name == "eps":
        return "eps"
    action = name.split(":", 1)[1].split("(", 1)[0]
    quantity = name.split(").", 1)[1].split(",", 1)[0]  # "theta(Hip.x" or "rate(theta(Knee.x"
    return f"{action}.{quantity}"


def test_experiment_space_has_7_free_parameters(tied):
    space = tied.space
    assert sorted(_role(n) for n in space.free) == sorted(
        [
            "eps",
            "SwaySideways.theta(Hip.y",
            "LiftLeg.theta(Hip.x",
            "LiftLeg.theta(Knee.x",
            "LiftLeg.rate(theta(Hip.x",
            "LiftLeg.rate(theta(Knee.x",
            "LiftFwd.theta(Hip.x",
        ]
    )
    prefix = tuple(f"{k}:" for k in range(1, 7))
    assert not any(n.startswith(prefix) for n in space.free)  # the prefix is always the dependent twin
    # The four LiftLeg parameters belong to one instance: a step has one shape.
    assert len({n.split(".", 1)[0] for n in space.free if "LiftLeg" in n}) == 1


def test_symmetric_ties_mirror_instances(tied):
    space = tied.space
    values = space.to_assignment(space.sample_feasible(np.random.default_rng(4)))
    sway9, sway13 = "9:SwaySideways(Left,Right).theta(Hip.y, Left)", "13:SwaySideways(Right,Left).theta(Hip.y, Right)"
    assert values[sway9] == pytest.approx(values[sway13]) and values[sway9] > 0
    # One parameter, mirrored commands: 13 leans the body the other way by the same angle.
    by_label = {a.label: a for a in tied.plan.actions}
    (cmd9,), (cmd13,) = by_label["9:SwaySideways(Left,Right)"].sets, by_label["13:SwaySideways(Right,Left)"].sets
    assert cmd9.target == cmd13.target == Term("theta", ("Hip.y", "Left"))
    assert cmd13.target_value(values) == pytest.approx(-cmd9.target_value(values))
    # Set commands are matched by position: 14:LiftLeg(Left,Right)'s left hip is 10:LiftLeg(Right,Left)'s
    # right hip, and so on; 11:LiftFwd(Right,Left)'s stance (left) hip is 7:LiftFwd(Left,Right)'s (right).
    pairs = [
        ("10:LiftLeg(Right,Left).theta(Hip.x, Right)", "14:LiftLeg(Left,Right).theta(Hip.x, Left)"),
        ("10:LiftLeg(Right,Left).rate(theta(Knee.x, Right))", "14:LiftLeg(Left,Right).rate(theta(Knee.x, Left))"),
        ("7:LiftFwd(Left,Right).theta(Hip.x, Right)", "11:LiftFwd(Right,Left).theta(Hip.x, Left)"),
        ("8:PlaceLeg(Left,Right).theta(Ankle.x, Left)", "12:PlaceLeg(Right,Left).theta(Ankle.x, Right)"),
    ]
    for a, b in pairs:
        assert values[a] == pytest.approx(values[b]), (a, b)
    # The ties are constraints of the state where the mirror instance acts, once: the repeat pass reuses
    # the same variables, so it needs no second copy.
    ties = [(st.index, c.source) for st in tied.states for c in st.constraints if c.source.startswith("symmetry")]
    assert {k for k, _ in ties} == {11, 12, 13, 14}
    assert "symmetry tie: 13:SwaySideways(Right,Left) reuses 9:SwaySideways(Left,Right)'s parameters" in {
        src for _, src in ties
    }


def test_symmetric_ties_that_cannot_hold_are_reported():
    # The legs differ in reach, so the mirror step cannot share the first step's parameters.
    assert len(_solve(DATA / "toy_asymmetric.domain").space.free) == 6  # feasible without the ties
    with pytest.raises(PlanlearnError) as info:
        _solve(DATA / "toy_asymmetric.domain", symmetric=True)
    msg = str(info.value)
    assert "toy_asymmetric.domain" in msg and "infeasible at state 3" in msg
    listed = [line.strip() for line in msg.splitlines()[1:]]
    # 0.8 < x(Left) of step 3 = x(Right) of step 2 < 0.2 + 0.1: minimal, and the tie is part of it.
    assert listed == [
        # the initial state is line 10 of the toy domain, Step's add list line 15
        "state 0: init.w(Left) = 0.8    [w(Left) = 0.8, initial state (line 10)]",
        "state 0: init.w(Right) = 0.2    [w(Right) = 0.2, initial state (line 10)]",
        "state 2: init.w(Right) > 2:Step(Right,Left).x(Right) - 0.1    [w(Right) > x(Right) - 0.1, added by "
        "2:Step(Right,Left) (line 15)]",
        "state 3: 3:Step(Left,Right).x(Left) > init.w(Left)    [x(Left) > w(Left), added by 3:Step(Left,Right)"
        " (line 15)]",
        "state 3: 2:Step(Right,Left).x(Right) = 3:Step(Left,Right).x(Left)    [symmetry tie: 3:Step(Left,Right) "
        "reuses 2:Step(Right,Left)'s parameters]",
    ]


# A gait picked by hand (docs/biped.md): sway 0.28 rad, eps 5 N, lift hip 0.30 and knee 1.10 rad at 1.5 and
# 1.2 rad/s, stance hip 0.10 rad at the end of LiftFwd (so the swing hip is 0.5 - 0.10, see above).
HAND_GAIT = {
    "eps": 5.0,
    "SwaySideways.theta(Hip.y": 0.28,
    "LiftLeg.theta(Hip.x": 0.30,
    "LiftLeg.theta(Knee.x": 1.10,
    "LiftLeg.rate(theta(Hip.x": 1.5,
    "LiftLeg.rate(theta(Knee.x": 1.2,
}


def _hand_point(space, **changes) -> np.ndarray:
    gait = {**HAND_GAIT, **changes}
    x = []
    for name in space.free:
        if _role(name) == "LiftFwd.theta(Hip.x":
            stance = name.split("(", 2)[1].split(")")[0].split(",")[1]  # LiftFwd(x, y): y is the stance leg
            x.append(0.10 if name.endswith(f"Hip.x, {stance})") else 0.40)
        else:
            x.append(gait[_role(name)])
    return np.array(x)


def test_hand_picked_gait_is_feasible_and_table_3_orders_the_rates(tied):
    space = tied.space
    x = _hand_point(space)
    assert space.is_feasible(x) and _exact_feasible(space, x)
    values = space.to_assignment(x)
    assert values["11:LiftFwd(Right,Left).theta(Hip.x, Left)"] == pytest.approx(0.10)  # stance
    assert values["11:LiftFwd(Right,Left).theta(Hip.x, Right)"] == pytest.approx(0.40)  # swing
    assert values["10:LiftLeg(Right,Left).theta(Ankle.x, Right)"] == pytest.approx(1.10 - 0.30)  # foot level
    assert values["12:PlaceLeg(Right,Left).theta(Knee.x, Right)"] == pytest.approx(0.5)
    # The knee turning faster than the hip breaks only Table 3's rate constraint, and equal rates break
    # it too (it is strict).
    for knee_rate in (1.6, 1.5):
        y = _hand_point(space, **{"LiftLeg.rate(theta(Knee.x": knee_rate})
        assert not space.is_feasible(y) and not _exact_feasible(space, y), knee_rate
    # A stance hip of 0.25 leaves the stance foot under its hip, so LiftFwd's 2 hip < knee fails (and the
    # swing hip, 0.5 - 0.25, no longer reaches ahead of it). Stance and swing are both 0.25, so it does not
    # matter which of them is the free one.
    fwd = next(i for i, n in enumerate(space.free) if _role(n) == "LiftFwd.theta(Hip.x")
    y = x.copy()
    y[fwd] = 0.25
    assert not space.is_feasible(y)


def test_propagated_bounds_equal_one_lp_over_the_whole_system(walking):
    space = walking.space
    n = len(space.columns)
    lp = {"A_ub": space.A_ub, "b_ub": space.b_ub, "A_eq": space.A_eq, "b_eq": space.b_eq, "bounds": (None, None)}
    for i in range(0, len(space.names), 5):  # a sample of parameters keeps the test quick
        name = space.columns[i]
        cost = np.zeros(n)
        cost[i] = 1.0
        lo = linprog(cost, method="highs", **lp).fun
        hi = -linprog(-cost, method="highs", **lp).fun
        assert (lo, hi) == pytest.approx(_bounds(walking, name), abs=1e-7), name


def _exact_feasible(space, x) -> bool:
    """The definition: some sensor/initial values satisfy the whole system with the parameters fixed."""
    params = space.map_matrix @ x + space.map_offset
    k = len(space.names)
    a_ub, a_eq = space.A_ub, space.A_eq
    res = linprog(
        np.zeros(a_ub.shape[1] - k),
        A_ub=a_ub[:, k:],
        b_ub=space.b_ub - a_ub[:, :k] @ params + 1e-9,
        A_eq=a_eq[:, k:],
        b_eq=space.b_eq - a_eq[:, :k] @ params,
        bounds=(None, None),
        method="highs",
    )
    return res.status == 0


def test_is_feasible_is_exact(walking):
    space = walking.space
    rng = np.random.default_rng(3)
    points = np.vstack([rng.uniform(space.lower, space.upper, size=(60, space.dimension)),
                        space.sample_feasible(rng, 60)])  # fmt: skip
    verdicts = space.is_feasible(points)
    assert 0 < verdicts.sum() < len(points)
    for x, ok in zip(points, verdicts, strict=True):
        assert _exact_feasible(space, x) == ok
    assert space.is_feasible(points[-1]) is True


def test_assignment_includes_dependent_parameters_and_eps(walking):
    space = walking.space
    x = space.sample_feasible(np.random.default_rng(0))
    values = space.to_assignment(x)
    assert set(values) == set(space.names)
    knee, hip = (
        values["2:LiftLeg(Right,Left).theta(Knee.x, Right)"],
        values["2:LiftLeg(Right,Left).theta(Hip.x, Right)"],
    )
    assert values["2:LiftLeg(Right,Left).theta(Ankle.x, Right)"] == pytest.approx(knee - hip)
    assert values["4:PlaceLeg(Right,Left).theta(Knee.x, Right)"] == 0.5  # the crouch's knee, as the stance leg's
    assert 0 <= values["eps"] <= 20
    assert np.allclose(space.from_assignment(values), x)


def test_sampling_is_seeded(walking):
    space = walking.space
    a = space.sample_feasible(np.random.default_rng(42), 5)
    b = space.sample_feasible(np.random.default_rng(42), 5)
    c = space.sample_feasible(np.random.default_rng(43), 5)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert space.is_feasible(a).all()


def test_hit_and_run_samples_are_feasible_and_seeded(walking):
    space = walking.space
    a = space._hit_and_run(np.random.default_rng(1), 20)
    assert a.shape == (20, space.dimension) and space.is_feasible(a).all()
    assert np.array_equal(a, space._hit_and_run(np.random.default_rng(1), 20))


def test_ablation_box_is_larger_than_the_constrained_region(walking):
    space, box = walking.space, walking.space.box_space()
    assert box.names == box.free == space.names and box.dimension > space.dimension
    rng = np.random.default_rng(5)
    fraction, stderr = space.volume_fraction(20_000, rng)
    assert 0 < fraction < 1e-3 and 0 < stderr < fraction
    assert box.volume_fraction(1000, rng) == (1.0, 0.0)
    inside = [box.is_feasible(box.from_assignment(space.to_assignment(x))) for x in space.sample_feasible(rng, 20)]
    assert all(inside)  # every constrained gait is in the box ...
    outside = box.sample_feasible(rng, 200)  # ... but box samples mostly violate the plan
    assert not all(space.is_feasible(space.from_assignment(box.to_assignment(x))) for x in outside)


def test_volume_fraction_matches_direct_sampling_of_the_joint_box(toy):
    space = toy.space
    rng = np.random.default_rng(11)
    fraction, stderr = space.volume_fraction(100_000, rng)
    direct = space.is_feasible(rng.uniform(space.joint_lower, space.joint_upper, size=(400_000, space.dimension)))
    p = direct.mean()
    assert abs(fraction - p) < 4 * (stderr + np.sqrt(p * (1 - p) / len(direct)))


def test_controller_steps_rewrite_preconditions(walking):
    steps = walking.steps
    assert [s.phase for s in steps] == ["prefix"] * 6 + ["loop"] * 8 + ["repeat"] * 8
    lift = walking.steps_for("prefix")[1]
    assert lift.action.label == "2:LiftLeg(Right,Left)"
    assert [str(g) for g in lift.sensor_gates] == ["Force(Left) > Force(Right) + eps"]
    assignment = walking.space.to_assignment(walking.space.sample_feasible(np.random.default_rng(0)))
    forces = {Term("Force", ("Left",)): assignment["eps"] + 1.0, Term("Force", ("Right",)): 0.5}
    assert lift.gate_holds(forces, assignment)
    assert not lift.gate_holds({**forces, Term("Force", ("Left",)): 0.5}, assignment)
    assert lift.gate_holds({"Force(Left)": assignment["eps"] + 0.9, "Force(Right)": 1.0}, assignment, tolerance=0.2)
    swing = walking.steps_for("prefix")[2]
    assert [str(g) for g in swing.sensor_gates] == ["Force(Right) = 0", "Force(Left) > Force(Right) + eps"]
    # From the crouch 2 * 0.25 >= 0.5 holds for the initial values, so that literal is gone from the gate.
    assert [str(g) for g in swing.precondition] == [
        "Force(Right) = 0",
        "2:LiftLeg(Right,Left).theta(Knee.x, Right) > 0",
        "Force(Left) > Force(Right) + eps",
    ]
    # The loop's first step reads each quantity from its last setter: the prefix's in the first pass,
    # the loop's own in every later one.
    first, repeat = walking.steps_for("loop")[0], walking.steps_for("repeat")[0]
    assert first.action.label == repeat.action.label == "7:LiftFwd(Left,Right)"
    assert str(first.precondition[1]) == "6:LiftLeg(Left,Right).theta(Knee.x, Left) > 0"
    assert str(repeat.precondition[1]) == "14:LiftLeg(Left,Right).theta(Knee.x, Left) > 0"
    assert (
        str(first.precondition[2])
        == "3:LiftFwd(Right,Left).theta(Hip.x, Right) >= 0.5 * 4:PlaceLeg(Right,Left).theta(Knee.x, Right)"
    )
    assert (
        str(repeat.precondition[2])
        == "11:LiftFwd(Right,Left).theta(Hip.x, Right) >= 0.5 * 12:PlaceLeg(Right,Left).theta(Knee.x, Right)"
    )
    # The initial values are pinned by the initial state, so no init. variable is left in a gate.
    assert all(not t.functor.startswith("init.") for s in steps for lit in s.precondition for t in lit.symbols)


def test_results_are_plain_data(walking):
    # The experiment runs attempts in worker processes: the results must copy (and pickle) cleanly.
    clone = copy.deepcopy(walking)
    x = walking.space.sample_feasible(np.random.default_rng(9))
    assert clone.space.to_assignment(x) == walking.space.to_assignment(x)
    assert clone.final_bounds == walking.final_bounds


def test_format_shows_states_and_parameter_bounds(walking):
    text = walking.format()
    assert "state 22 (= plan state s14, after 14:LiftLeg(Left,Right), repeat)" in text
    assert "Parameter bounds (23 free, learned):" in text
    assert "  eps in [0, 19.998]  (free)" in text
