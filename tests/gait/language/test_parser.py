from fractions import Fraction
from pathlib import Path

import pytest

from planlearn.errors import InputError
from planlearn.gait.language.expr import LinearExpr, Literal, Term
from planlearn.gait.planning.domains import load_domain, parse_domain

WALKING = Path(__file__).resolve().parents[3] / "src/planlearn/gait/language/domains/walking.domain"

BASE = """\
domain toy
type Side = {Left, Right}
quantity theta(Hip.x, Side) rad in [-1, 1]
sensor Force(Side) N in [0, 20]
rate rad/s in [0.2, 6]
parameter eps N in [0, 20]
initial: Force(Left) > 0 and theta(Hip.x, Left) = 0
action Step(a, b) forward
  where a in Side, b in Side, a != b
  pre: Force(a) > Force(b) + eps
  add: theta(Hip.x, a) > 0 and Force(a) > 0
  delete: conflicting
  implementation:
    set theta(Hip.x, a)
"""


def _error(text: str) -> InputError:
    with pytest.raises(InputError) as info:
        parse_domain(text, "toy.domain")
    return info.value


def _mutate(old: str, new: str) -> str:
    assert old in BASE
    return BASE.replace(old, new)


def test_base_text_parses():
    domain = parse_domain(BASE, "toy.domain")
    (step,) = domain.actions
    assert step.params == ("a", "b") and step.param_types == ("Side", "Side") and step.forward
    assert [str(lit) for lit in step.pre] == ["Force(a) > Force(b) + eps"]
    assert step.sets == (Term("theta", ("Hip.x", "a")),)


def test_walking_domain_reads_like_tables_2_and_3():
    domain = load_domain(WALKING)
    actions = {a.name: a for a in domain.actions}
    assert list(actions) == ["SwaySideways", "LiftLeg", "LiftFwd", "PlaceLeg"]
    sway, lift = actions["SwaySideways"], actions["LiftLeg"]
    assert [str(x) for x in sway.pre] == ["Force(a) > 0", "Force(b) > 0"]
    assert [str(x) for x in sway.add] == ["theta(Hip.y, a) > 0", "Force(a) > Force(b) + eps"]
    assert [str(x) for x in sway.sets] == ["theta(Hip.y, a)"]
    assert [str(x) for x in lift.pre] == ["theta(Hip.y, y) > 0", "Force(y) > Force(x) + eps"]
    assert [str(x) for x in lift.add] == [
        "theta(Hip.x, x) > 0",
        "theta(Knee.x, x) > 0",
        "theta(Ankle.x, x) = theta(Knee.x, x) - theta(Hip.x, x)",
        "Force(x) = 0",
    ]
    assert [str(x) for x in lift.sets] == ["theta(Hip.x, x)", "theta(Knee.x, x)", "theta(Ankle.x, x)"]
    assert [str(x) for x in lift.rate_constraints] == ["rate theta(Hip.x, x) > rate theta(Knee.x, x)"]
    assert [a.forward for a in domain.actions] == [False, False, True, False]
    hip_y = {d.term: d.value for d in domain.defines}
    assert hip_y == {Term("theta", ("Hip.y", "Right")): -LinearExpr.var(Term("theta", ("Hip.y", "Left")))}
    # The global constraints of §4.2 are the biped's joint ranges (models/biped.xml), read exactly.
    limits = {(q.functor, q.params): (q.lower, q.upper) for q in domain.quantities}
    assert limits[("theta", ("Hip.y", "Side"))] == (Fraction("-0.5"), Fraction("0.5"))
    assert limits[("theta", ("Hip.x", "Side"))] == (-1, Fraction("1.6"))
    assert limits[("theta", ("Knee.x", "Side"))] == (0, Fraction("2.3"))
    assert limits[("theta", ("Ankle.x", "Side"))] == (Fraction("-1.2"), Fraction("1.2"))
    assert domain.rate is not None and (domain.rate.lower, domain.rate.upper) == (Fraction("0.2"), 6)


def test_walking_domain_starts_in_the_crouch_and_adds_the_stride_actions():
    domain = load_domain(WALKING)
    # Both feet down, knees bent 0.5, hips 0.25: with equal thigh and shank the feet are under the hips
    # (2 hip = knee) and level (ankle = knee - hip).
    assert [str(x) for x in domain.initial] == [
        "Force(Left) > 0",
        "Force(Right) > 0",
        "theta(Hip.y, Left) = 0",
        "theta(Hip.x, Left) = 0.25",
        "theta(Hip.x, Right) = 0.25",
        "theta(Knee.x, Left) = 0.5",
        "theta(Knee.x, Right) = 0.5",
        "theta(Ankle.x, Left) = theta(Knee.x, Left) - theta(Hip.x, Left)",
        "theta(Ankle.x, Right) = theta(Knee.x, Right) - theta(Hip.x, Right)",
    ]
    actions = {a.name: a for a in domain.actions}
    fwd, place = actions["LiftFwd"], actions["PlaceLeg"]
    assert fwd.params == place.params == ("x", "y")
    # "2 * theta(Hip.x, y) >= theta(Knee.x, y)" is normalised to a leading coefficient of 1.
    assert "theta(Hip.x, y) >= 0.5 * theta(Knee.x, y)" in [str(x) for x in fwd.pre]
    assert "0.5 * theta(Knee.x, y) > theta(Hip.x, y)" in [str(x) for x in fwd.add]
    assert [str(x) for x in fwd.sets] == [
        "theta(Hip.x, x)",
        "theta(Ankle.x, x)",
        "theta(Hip.x, y)",
        "theta(Ankle.x, y)",
    ]
    assert [str(x) for x in place.add][:2] == [
        "theta(Knee.x, x) = theta(Knee.x, y)",
        "theta(Hip.x, x) = theta(Knee.x, x) - theta(Hip.x, y)",  # hip(x) + hip(y) = knee(x)
    ]
    assert [str(x) for x in place.sets] == ["theta(Knee.x, x)", "theta(Ankle.x, x)"]
    assert not fwd.rate_constraints and not place.rate_constraints


def test_comments_continuation_lines_and_unicode_relations():
    text = _mutate(
        "  pre: Force(a) > Force(b) + eps\n",
        "  # weight on a\n  pre: Force(a) > Force(b) + eps and   # trailing comment\n\n      Force(b) ≥ 0\n",
    )
    (step,) = parse_domain(text).actions
    assert step.pre[1] == Literal(LinearExpr.var(Term("Force", ("b",))), ">=")


@pytest.mark.parametrize(
    ("old", "new", "line", "column", "words"),
    [
        ("pre: Force(a) > Force(b) + eps", "pre: Force(a) > > Force(b)", 10, 19, "syntax error: unexpected '>'"),
        ("pre: Force(a) > Force(b) + eps", "pre: Force(a) $ Force(b)", 10, 17, "unexpected character '$'"),
        ("pre: Force(a) > Force(b) + eps", "pre: Forse(a) > 0", 10, 8, "unknown quantity, sensor or parameter 'Forse'"),
        ("pre: Force(a) > Force(b) + eps", "pre: Force(z) > 0", 10, 14, "undeclared action parameter 'z'"),
        ("pre: Force(a) > Force(b) + eps", "pre: theta(Hip.x) > 0", 10, 8, "theta takes 2 argument(s), not 1"),
        ("pre: Force(a) > Force(b) + eps", "pre: theta(Left, a) > 0", 10, 8, "type error: theta(Left, a) (a: Side)"),
        ("pre: Force(a) > Force(b) + eps", "pre: theta(Knee.x, a) > 0", 10, 14, "unknown constant 'Knee.x'"),
        ("pre: Force(a) > Force(b) + eps", "pre: Force(Hip.x) > 0", 10, 8, "matches no declaration"),
        ("  where a in Side, b in Side, a != b", "  where a in Side, a != b", 8, 16, "parameter b of Step has no type"),
        ("  where a in Side,", "  where a in Sides,", 9, 14, "unknown type 'Sides'"),
        ("    set theta(Hip.x, a)\n", "    set Force(a)\n", 14, 5, "cannot set Force(a): it is a sensor"),
        ("initial: Force(Left) > 0", "initial: Force(Middle) > 0", 7, 16, "unknown constant 'Middle'"),
        ("rate rad/s in [0.2, 6]\n", "", 14, 5, "rate constraints need a global 'rate"),
    ],
)
def test_errors_name_file_line_column_and_cause(old, new, line, column, words):
    text = _mutate(old, new)
    if "rate constraints" in words:
        text += "    rate theta(Hip.x, a) > 1\n"
    err = _error(text)
    assert err.location.path == "toy.domain"
    assert (err.location.line, err.location.column) == (line, column), str(err)
    assert words in err.message


def test_duplicate_action_is_refused_at_its_second_definition():
    second = BASE[BASE.index("action Step") :]
    err = _error(BASE + second)
    assert err.location.line == 15 and "action Step is defined twice" in err.message


def test_rate_constraints_may_only_name_rates_of_set_quantities():
    err = _error(BASE + "    rate theta(Hip.x, b) > 1\n")
    assert err.location.line == 15 and "is not set by an earlier 'set'" in err.message
    err = _error(BASE + "    rate theta(Hip.x, a) > theta(Hip.x, a)\n")
    assert "may only mention rates" in err.message
    err = _error(_mutate("pre: Force(a) > Force(b) + eps", "pre: rate theta(Hip.x, a) > 0"))
    assert "'rate' may only appear" in err.message


def test_unsatisfiable_add_list_and_initial_state_are_refused():
    err = _error(_mutate("add: theta(Hip.x, a) > 0", "add: theta(Hip.x, a) > 1"))
    assert (err.location.line, err.location.column) == (11, 3)
    assert "add list of Step is unsatisfiable with the global bounds" in err.message
    err = _error(_mutate("initial: Force(Left) > 0", "initial: Force(Left) > 20"))
    assert err.location.line == 7 and "initial state is unsatisfiable" in err.message


def test_declaration_errors():
    assert "missing 'domain NAME' line" in _error(BASE.replace("domain toy\n", "")).message
    err = _error(_mutate("parameter eps N in [0, 20]", "parameter eps N in [3, 2]"))
    assert err.location.line == 6 and "empty bounds" in err.message
    err = _error(_mutate("quantity theta(Hip.x, Side)", "quantity theta(Hip.x, Sid)"))
    assert err.location.line == 3 and "unknown type 'Sid'" in err.message
    err = _error(BASE.replace("rate rad/s", "quantity theta(Hip.x, Side) rad in [0, 1]\nrate rad/s"))
    assert err.location.line == 5 and "repeats the declaration" in err.message
    err = _error(_mutate("initial:", "define theta(Hip.x, Right) = Force(Left)\ninitial:"))
    assert "a define must alias one other term of the same kind" in err.message


def test_declarations_must_come_before_actions():
    err = _error(BASE + "parameter delta N in [0, 1]\n")
    assert err.location.line == 15 and "syntax error" in err.message


def test_unreadable_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as info:
        load_domain(tmp_path / "missing.domain")
    assert "cannot read domain file" in info.value.message


@pytest.mark.parametrize("number", ["1e999", "1e999999999", "1" * 5000, "0." + "0" * 12 + "1", "1e13", "1e-13"])
def test_numbers_out_of_range_are_refused_where_they_stand(number):
    err = _error(_mutate("in [-1, 1]", f"in [-1, {number}]"))
    assert (err.location.line, err.location.column) == (3, 41) and "out of range" in err.message


def test_numbers_in_range_are_exact():
    domain = parse_domain(_mutate("in [-1, 1]", "in [-1e12, 0.000000000001]"), "toy.domain")
    assert domain.quantities[0].upper == Fraction(1, 10**12) and domain.quantities[0].lower == -(10**12)


@pytest.mark.parametrize("expression", [" + ".join(["0"] * 600) + " - theta(Hip.y, Left)",
                                        "- " * 1001 + "theta(Hip.y, Left)"])  # fmt: skip
def test_an_expression_nested_too_deep_is_one_line_not_a_recursion_error(expression: str, tmp_path: Path) -> None:
    from planlearn.gait.language.parser import build_domain
    from planlearn.gait.language.syntax import MAX_NESTING

    text = WALKING.read_text().replace("define   theta(Hip.y, Right) = -theta(Hip.y, Left)",
                                       f"define   theta(Hip.y, Right) = {expression}")  # fmt: skip
    with pytest.raises(InputError, match=rf"d\.domain:16:\d+: an expression nested more than {MAX_NESTING} deep"):
        build_domain(text, str(tmp_path / "d.domain"))
    sum_of_150 = " + ".join(["0"] * 150) + " - theta(Hip.y, Left)"  # long, but within the limit
    build_domain(text.replace(expression, sum_of_150), "d.domain")


def test_parentheses_add_no_nesting() -> None:
    from planlearn.gait.language.parser import build_domain

    deep = "-" + "(" * 400 + "theta(Hip.y, Left)" + ")" * 400
    build_domain(WALKING.read_text().replace("= -theta(Hip.y, Left)", f"= {deep}"), "d.domain")
