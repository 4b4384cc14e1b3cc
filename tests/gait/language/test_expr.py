from fractions import Fraction

import pytest

from planlearn.gait.language.expr import LinearExpr, Literal, Term, rate_of

HIP = Term("theta", ("Hip.x", "Left"))
KNEE = Term("theta", ("Knee.x", "Left"))
ANKLE = Term("theta", ("Ankle.x", "Left"))
FL, FR, EPS = Term("Force", ("Left",)), Term("Force", ("Right",)), Term("eps")


def v(t: Term) -> LinearExpr:
    return LinearExpr.var(t)


def test_term_rendering_and_argument_substitution():
    schema = Term("theta", ("Hip.x", "x"))
    assert str(schema) == "theta(Hip.x, x)"
    assert schema.substitute_args({"x": "Left"}) == HIP
    assert str(EPS) == "eps"
    r = rate_of(schema)
    assert str(r) == "rate theta(Hip.x, x)"
    assert r.is_rate and r.rated == schema
    assert r.substitute_args({"x": "Left"}) == rate_of(HIP)


def test_expressions_are_normalised_and_hashable():
    a = v(FL) - v(FR) - v(EPS)
    b = LinearExpr.of({EPS: -1, FR: -1, FL: 1})
    assert a == b and hash(a) == hash(b)
    assert (v(HIP) - v(HIP)).is_constant
    assert (2 * v(HIP) + 1).coefficients == {HIP: Fraction(2)}
    assert LinearExpr.const(0.35).constant == Fraction(7, 20)  # decimal, not the binary neighbour
    assert (1 - v(HIP)).constant == 1


@pytest.mark.parametrize(
    ("lhs", "op", "rhs"),
    [
        (v(FR) + v(EPS), "<", v(FL)),  # flipped relation
        (2 * v(FL), ">", 2 * v(FR) + 2 * v(EPS)),  # scaled
        (v(FL) - v(EPS), ">", v(FR)),  # terms moved across
    ],
)
def test_equal_literals_compare_equal(lhs, op, rhs):
    reference = Literal.compare(v(FL), ">", v(FR) + v(EPS))
    lit = Literal.compare(lhs, op, rhs)
    assert lit == reference and hash(lit) == hash(reference)
    assert str(lit) == "Force(Left) > Force(Right) + eps"


def test_equalities_normalise_sign_and_render_readably():
    a = Literal.compare(v(ANKLE), "=", v(KNEE) - v(HIP))
    b = Literal.compare(v(KNEE) - v(HIP), "=", v(ANKLE))
    c = Literal.compare(-2 * v(ANKLE), "=", 2 * v(HIP) - 2 * v(KNEE))
    assert a == b == c
    assert str(a) == "theta(Ankle.x, Left) = theta(Knee.x, Left) - theta(Hip.x, Left)"


def test_strictness_and_direction_are_kept_apart():
    assert Literal(v(HIP), ">") != Literal(v(HIP), ">=")
    assert Literal(v(HIP), ">") != Literal(-v(HIP), ">")
    assert str(Literal(-v(HIP), ">")) == "theta(Hip.x, Left) < 0"
    assert str(Literal(0.35 - v(HIP), ">=")) == "theta(Hip.x, Left) <= 0.35"
    assert len({Literal(v(HIP), ">"), Literal.compare(LinearExpr.const(0), "<", v(HIP))}) == 1


def test_substitution_applies_aliases_and_reaches_constants():
    right_sway = Term("theta", ("Hip.y", "Right"))
    left_sway = Term("theta", ("Hip.y", "Left"))
    lit = Literal(v(right_sway), ">").substitute({right_sway: -v(left_sway)})
    assert lit == Literal(v(left_sway), "<")
    pinned = Literal.compare(v(HIP), ">=", LinearExpr.const(0)).substitute({HIP: LinearExpr.const(0)})
    assert pinned.truth is True
    assert Literal.compare(v(HIP), ">", v(KNEE)).substitute({HIP: v(KNEE)}).truth is False
    assert Literal(v(HIP), ">").truth is None


def test_map_terms_and_evaluation():
    lit = Literal.compare(v(FL), ">", v(FR) + v(EPS))
    mapped = lit.map_terms(lambda t: Term(f"{t}@3") if t.functor == "Force" else None)
    assert {str(t) for t in mapped.symbols} == {"Force(Left)@3", "Force(Right)@3", "eps"}
    values = {FL: 10.0, FR: 4.0, EPS: 5.0}
    assert lit.holds(values)
    assert not lit.holds({**values, EPS: 6.0})
    assert lit.holds({**values, EPS: 6.0}, tolerance=0.1)
    assert Literal(v(FR), "=").holds({FR: 0.05}, tolerance=0.1)
    assert not Literal(v(FR), "=").holds({FR: 0.05})


def test_nonlinear_scaling_is_refused():
    with pytest.raises(TypeError):
        v(HIP) * v(KNEE)  # type: ignore[operator]


def test_a_literal_pickled_into_another_process_hashes_as_that_process_hashes_it() -> None:
    # str hashes differ between processes (PYTHONHASHSEED): a hash carried along in the pickle would miss there
    import pickle
    import subprocess
    import sys

    lit = Literal.compare(LinearExpr.var(Term("theta", ("Hip.x", "Left"))), ">=", LinearExpr.const(Fraction(7, 20)))
    hash(lit)  # computed (and kept) here first
    code = (
        "import pickle, sys\n"
        "from fractions import Fraction\n"
        "from planlearn.gait.language.expr import LinearExpr, Literal, Term\n"
        "lit = pickle.loads(sys.stdin.buffer.read())\n"
        "theta = LinearExpr.var(Term('theta', ('Hip.x', 'Left')))\n"
        "same = Literal.compare(theta, '>=', LinearExpr.const(Fraction(7, 20)))\n"
        "print(lit in {same}, hash(lit) == hash(same))\n"
    )
    for seed in ("1", "2"):
        out = subprocess.run([sys.executable, "-c", code], input=pickle.dumps(lit), capture_output=True, check=True,
                             env={"PYTHONHASHSEED": seed, "PATH": ""})  # fmt: skip
        assert out.stdout.decode().split() == ["True", "True"]
