from pathlib import Path

import pytest

from planlearn.errors import PlanlearnError
from planlearn.gait.language.expr import LinearExpr, Literal, Term
from planlearn.gait.planning.domains import load_domain, parse_domain
from planlearn.gait.planning.planner import (
    Reasoner,
    State,
    find_loop_plan,
    ground_actions,
    initial_state,
)

ROOT = Path(__file__).resolve().parents[3]
WALKING = ROOT / "src/planlearn/gait/language/domains/walking.domain"
DATA = Path(__file__).resolve().parents[2] / "data" / "domains"


@pytest.fixture(scope="module")
def walking():
    return load_domain(WALKING)


@pytest.fixture(scope="module")
def walking_plan(walking):
    return find_loop_plan(walking)


def _theta(joint: str, side: str) -> LinearExpr:
    return LinearExpr.var(Term("theta", (joint, side)))


def test_walking_plan_is_the_quasi_static_gait(walking_plan):
    plan = walking_plan
    # The run-up from the crouch is one stride and a half: the loop can only close once every literal of
    # the initial stance is gone, and theta(Knee.x, Left) = 0.5 holds until 6:LiftLeg(Left,Right) sets that
    # knee (see test_frame_axiom_and_set_quantities_in_the_walking_plan).
    assert [a.signature for a in plan.prefix] == [
        "SwaySideways(Left,Right)",
        "LiftLeg(Right,Left)",
        "LiftFwd(Right,Left)",
        "PlaceLeg(Right,Left)",
        "SwaySideways(Right,Left)",
        "LiftLeg(Left,Right)",
    ]
    assert [a.signature for a in plan.loop] == [
        "LiftFwd(Left,Right)",
        "PlaceLeg(Left,Right)",
        "SwaySideways(Left,Right)",
        "LiftLeg(Right,Left)",
        "LiftFwd(Right,Left)",
        "PlaceLeg(Right,Left)",
        "SwaySideways(Right,Left)",
        "LiftLeg(Left,Right)",
    ]
    assert [a.index for a in plan.actions] == list(range(1, 15))
    assert len(plan.states) == len(plan.actions) + 1
    assert plan.states[-1] == plan.states[plan.loop_start]
    assert [a.signature for a in plan.loop if a.forward] == ["LiftFwd(Left,Right)", "LiftFwd(Right,Left)"]
    # The prefix is the loop's tail, which is what tie_prefix=True relies on.
    assert [a.signature for a in plan.prefix] == [a.signature for a in plan.loop[-len(plan.prefix) :]]


def test_walking_plan_replays_under_the_state_semantics(walking, walking_plan):
    reasoner = Reasoner(walking)
    state = initial_state(walking)
    assert state == walking_plan.states[0]
    templates = {a.signature: a for a in ground_actions(walking)}
    for action, expected in zip(walking_plan.actions, walking_plan.states[1:], strict=True):
        assert reasoner.entails(state, action.pre)
        state = reasoner.apply(state, templates[action.signature])
        assert state == expected
    # Once more round the loop: the same states again, so the loop really repeats.
    for action, expected in zip(walking_plan.loop, walking_plan.states[walking_plan.loop_start + 1 :], strict=True):
        state = reasoner.apply(state, templates[action.signature])
        assert state == expected


def _strs(state: State) -> set[str]:
    return {str(lit) for lit in state.literals}


def test_frame_axiom_and_set_quantities_in_the_walking_plan(walking, walking_plan):
    states = [_strs(s) for s in walking_plan.states]
    # 1:SwaySideways(Left,Right) sets the hip roll: its old value goes, the new one is described.
    assert "theta(Hip.y, Left) > 0" in states[1] and "theta(Hip.y, Left) = 0" not in states[1]
    # 2:LiftLeg(Right,Left): Force(Right) > 0 conflicts with the add list's Force(Right) = 0 (a sensor is
    # never set, so only the conflict removes it).
    assert "Force(Right) = 0" in states[2] and "Force(Right) > 0" not in states[2]
    # The lifted leg's crouch values do *not* conflict with "hip > 0 and knee > 0", yet they go: LiftLeg
    # sets both joints, and a literal about the old value says nothing about the new one.
    crouch = ("theta(Hip.x, Right) = 0.25", "theta(Knee.x, Right) = 0.5")
    assert all(lit in states[0] and lit not in states[2] for lit in crouch)
    dropped = tuple(lit for lit in walking_plan.states[0].literals if str(lit) in crouch)
    assert len(dropped) == 2 and Reasoner(walking).satisfiable((*dropped, *walking_plan.actions[1].add))
    # Frame axiom: the stance leg is not set by LiftLeg(Right,Left), so its literals carry over ...
    assert {"theta(Hip.x, Left) = 0.25", "theta(Knee.x, Left) = 0.5", "theta(Hip.y, Left) > 0"} <= states[2]
    # ... and the stance knee keeps its crouch value through five actions, until 6:LiftLeg(Left,Right) sets it.
    assert [("theta(Knee.x, Left) = 0.5" in s) for s in states[:7]] == [True] * 6 + [False]


def test_grounding_applies_aliases_and_where_clauses(walking):
    actions = {a.signature: a for a in ground_actions(walking)}
    assert "SwaySideways(Left,Left)" not in actions and len(actions) == 8
    sway_right = actions["SwaySideways(Right,Left)"]
    assert str(sway_right.add[0]) == "theta(Hip.y, Left) < 0"  # theta(Hip.y, Right) = -theta(Hip.y, Left)
    instance = sway_right.instantiate(5)
    (cmd,) = instance.sets
    assert cmd.quantity == Term("theta", ("Hip.y", "Right")) and cmd.target == Term("theta", ("Hip.y", "Left"))
    assert cmd.variable == "5:SwaySideways(Right,Left).theta(Hip.y, Right)"
    assert cmd.target_value({cmd.variable: 0.2}) == pytest.approx(-0.2)


def test_instances_name_their_parameters_and_rates(walking):
    lift = next(a for a in ground_actions(walking) if a.signature == "LiftLeg(Right,Left)").instantiate(3)
    assert [c.variable for c in lift.sets] == [
        "3:LiftLeg(Right,Left).theta(Hip.x, Right)",
        "3:LiftLeg(Right,Left).theta(Knee.x, Right)",
        "3:LiftLeg(Right,Left).theta(Ankle.x, Right)",
    ]
    assert [c.rate_variable for c in lift.sets] == [
        "3:LiftLeg(Right,Left).rate(theta(Hip.x, Right))",
        "3:LiftLeg(Right,Left).rate(theta(Knee.x, Right))",
        None,
    ]
    (rate,) = lift.rate_constraints
    assert (
        str(rate)
        == "3:LiftLeg(Right,Left).rate(theta(Hip.x, Right)) > 3:LiftLeg(Right,Left).rate(theta(Knee.x, Right))"
    )
    assert lift.label == "3:LiftLeg(Right,Left)" and not lift.forward


def test_precondition_must_be_entailed_not_just_consistent():
    plan = find_loop_plan(load_domain(DATA / "toy_entail.domain"))
    # Go (x > 0.5) is consistent with x > 0.2 but not entailed: only Lower may start.
    assert [a.signature for a in plan.prefix] == ["Lower(A)", "Prepare(A)"]
    assert [a.signature for a in plan.loop] == ["Go(A)", "Prepare(A)"]


TWO_D = """\
domain two_d
type Leg = {A}
quantity q(Leg) u in [0, 1]
quantity p(Leg) u in [0, 1]
sensor f(Leg) u in [0, 1]
sensor g(Leg) u in [0, 1]
initial: q(A) >= 0
action Split(l) forward
  where l in Leg
  pre: q(l) >= 0
  add: f(l) + g(l) = 1 and q(l) > 0.5
  implementation:
    set q(l)
"""


def _lit(name: str, op: str, value: float = 0) -> Literal:
    return Literal(LinearExpr.var(Term(name, ("A",))) - LinearExpr.const(value), op)


def test_delete_conflicting_keeps_the_newest_of_conflicting_literals():
    domain = parse_domain(TWO_D)
    (split,) = ground_actions(domain)
    old = _lit("f", ">=", 0.8)  # each is consistent with f + g = 1 on its own,
    new = _lit("g", ">=", 0.8)  # but not both together; neither sensor is set
    frame = _lit("p", ">=", 0.3)  # p is not set and conflicts with nothing: kept
    stale = _lit("q", ">=", 0)  # q is set by Split: dropped although q > 0.5 agrees with it
    reasoner = Reasoner(domain)
    after = reasoner.apply(State((frame, stale, old, new)), split)
    assert after is not None and after.literals == (frame, new, *split.add)
    after = reasoner.apply(State((frame, stale, new, old)), split)
    assert after is not None and after.literals == (frame, old, *split.add)


def test_setting_a_quantity_drops_its_old_literals_even_without_a_conflict():
    domain = load_domain(DATA / "toy_delete.domain")
    reset, raise_ = ground_actions(domain)
    reasoner = Reasoner(domain)
    start = initial_state(domain)
    q_above_1, r_above_1 = _lit("q", ">", 1), _lit("r", ">", 1)
    assert start.literals == (q_above_1, r_above_1)
    # q > 1 is consistent with Reset's add list (q >= 0.5), so a conflict-only rule would keep it ...
    assert reasoner.satisfiable((q_above_1, *reset.add))
    after = reasoner.apply(start, reset)
    # ... but Reset sets q: the old literal goes, r > 1 (r is never set) survives.
    assert after is not None and after.literals == (r_above_1, _lit("q", ">=", 0.5))
    assert reasoner.apply(after, reset) is None  # so Reset's own precondition q > 1 is no longer entailed
    # A literal that mentions a set quantity goes too, whatever else it mentions.
    q_above_r = Literal(LinearExpr.var(Term("q", ("A",))) - LinearExpr.var(Term("r", ("A",))), ">")
    after = reasoner.apply(State((q_above_r, r_above_1, q_above_1)), raise_)
    assert after is not None and after.literals == (r_above_1, q_above_1)
    # The plan must Raise q between two Resets (a conflict-only rule would loop on Reset alone).
    plan = find_loop_plan(domain)
    assert plan.prefix == () and [a.signature for a in plan.loop] == ["Reset(A)", "Raise(A)"]
    assert all(r_above_1 in state.key for state in plan.states)  # frame axiom, in every state


def test_no_applicable_action_is_diagnosed():
    text = TWO_D.replace("pre: q(l) >= 0", "pre: q(l) > 0.5")
    with pytest.raises(PlanlearnError) as info:
        find_loop_plan(parse_domain(text, "two_d.domain"))
    msg = str(info.value)
    assert msg.startswith("two_d.domain: no action applies in the initial state")
    assert "Split(A): the initial state does not entail q(A) > 0.5" in msg


def test_walking_on_the_spot_is_not_a_plan():
    with pytest.raises(PlanlearnError) as info:
        find_loop_plan(load_domain(DATA / "toy_on_the_spot.domain"))
    msg = str(info.value)
    assert "toy_on_the_spot.domain" in msg and "no loop containing a forward action within depth 24" in msg
    assert "loops rejected without a forward action" in msg
    with pytest.raises(PlanlearnError, match="no action is flagged 'forward'"):
        find_loop_plan(parse_domain(TWO_D.replace(" forward", ""), "two_d.domain"))


def test_depth_bound_is_respected_and_reported(walking):
    with pytest.raises(PlanlearnError) as info:
        find_loop_plan(walking, max_depth=13)  # the gait needs 6 + 8 actions
    assert str(WALKING) in str(info.value) and "within depth 13" in str(info.value)
    assert len(find_loop_plan(walking, max_depth=14).actions) == 14


def test_plain_depth_first_search_also_finds_a_valid_gait(walking):
    plan = find_loop_plan(walking, iterative=False)
    assert len(plan.actions) <= 24 and plan.states[-1] == plan.states[plan.loop_start]
    assert sum(a.forward for a in plan.loop) >= 2  # both legs swing forward in the loop
    assert len(plan.actions) >= 14  # iterative deepening's plan is a shortest one


def test_plan_format_lists_actions_and_states(walking_plan):
    text = walking_plan.format()
    assert "6 prefix + 8 loop actions" in text
    assert " 3. LiftFwd(Right,Left)  [forward]" in text and " 7. LiftFwd(Left,Right)  [forward]" in text
    assert " 4. PlaceLeg(Right,Left)\n" in text  # not forward
    assert "-- loop: repeats from s6 --" in text
    assert "s14 = s6: the loop closes" in text
