"""The search-space registry: the plan-constrained space and its two ablations, each mapped back to every parameter."""

from __future__ import annotations

import numpy as np
import pytest

from planlearn.errors import OptionError
from planlearn.gait.learning.experiment import GaitProblem
from planlearn.gait.planning.search_spaces import SPACES, search_space, tie_pairs


def test_the_three_spaces_have_7_13_and_43_free_parameters(gait_problem: GaitProblem) -> None:
    c = gait_problem.constraints
    dims = {name: len(search_space(name, c).free) for name in SPACES}
    assert dims == {"constrained": 7, "symmetric": 13, "box": 43}
    for name in SPACES:
        space = search_space(name, c)
        x = space.sample_feasible(np.random.default_rng(0))
        assignment = space.to_assignment(x)
        assert set(assignment) == {v.name for v in c.parameters}, "every space gives the controller all 43"


def test_the_symmetric_space_keeps_the_ties_and_drops_the_plans_constraints(gait_problem: GaitProblem) -> None:
    c = gait_problem.constraints
    space = search_space("symmetric", c)
    points = space.sample_feasible(np.random.default_rng(1), 50)
    values = [space.to_assignment(p) for p in points]
    pairs = tie_pairs(c)
    assert len(pairs) >= 20 and all(v[a] == v[b] for v in values for a, b in pairs)
    # each free parameter ranges over its joint limits, not the plan's bounds
    joint = {v.name: (v.lower, v.upper) for v in c.parameters}
    assert all((lo, hi) == joint[n] for n, lo, hi in zip(space.free, space.lower, space.upper, strict=True))
    # and points the plan's constraints refuse are in it: the ablation is larger than the constrained space
    constrained = search_space("constrained", c)
    outside = [v for v in values if not constrained.is_feasible(constrained.from_assignment(v))]
    assert len(outside) > 25
    assert space.is_feasible(points[0]) and not space.is_feasible(space.upper + 1.0)


def test_an_unknown_space_is_one_line(gait_problem: GaitProblem) -> None:
    with pytest.raises(OptionError, match="unknown search space joints; known: constrained, symmetric, box"):
        search_space("joints", gait_problem.constraints)
