"""The unit cube that names a polytope's feasible points, on a toy polytope whose answers are known."""

from __future__ import annotations

import numpy as np
import pytest

from fake_gait import polytope
from planlearn.errors import PlanlearnError
from planlearn.gait.planning.cube_map import CubeMap

# the triangle x >= 0, y >= 0, x + y <= 1 in the box [0, 1]^2: half the box
TRIANGLE = polytope(np.array([[1.0, 1.0]]), np.array([1.0]), np.zeros(2), np.ones(2))
BOX = polytope(np.zeros((0, 2)), np.zeros(0), np.zeros(2), np.array([2.0, 3.0]))


def test_every_cube_point_names_a_feasible_point_and_the_faces_map_near_the_faces() -> None:
    cube = CubeMap(TRIANGLE, margin=0.0)
    rng = np.random.default_rng(0)
    points = np.array([cube.point(u) for u in rng.uniform(size=(200, 2))])
    assert TRIANGLE.is_feasible(points).all()
    # x first: its range is [0, 1]; then y in [0, 1 - x]
    assert np.allclose(cube.point(np.array([0.0, 1.0])), [0.0, 1.0])
    assert np.allclose(cube.point(np.array([0.5, 1.0])), [0.5, 0.5])
    assert np.allclose(cube.point(np.array([1.0, 0.7])), [1.0, 0.0])
    inner = CubeMap(TRIANGLE, margin=0.01).point(np.array([0.0, 1.0]))
    assert inner[0] > 0 and inner[0] + inner[1] < 1, "the margin keeps a proposal off the faces"


def test_the_map_is_onto_every_feasible_point_comes_back() -> None:
    cube = CubeMap(TRIANGLE)
    rng = np.random.default_rng(1)
    for x in TRIANGLE.sample_feasible(rng, 50):
        u = cube.cube(x)
        assert np.all((u >= 0) & (u <= 1))
        assert np.allclose(cube.point(u), x, atol=1e-9)


def test_on_a_box_the_map_is_the_bounds_affine_scale() -> None:
    cube = CubeMap(BOX, margin=0.0)
    assert BOX.is_box and not TRIANGLE.is_box
    assert np.allclose(cube.point(np.array([0.25, 0.5])), [0.5, 1.5])


def test_bad_input_is_refused_in_one_line() -> None:
    with pytest.raises(ValueError, match="2 coordinates"):
        CubeMap(TRIANGLE).point(np.zeros(3))
    with pytest.raises(ValueError, match="margin"):
        CubeMap(TRIANGLE, margin=0.5)
    empty = polytope(np.array([[1.0, 1.0]]), np.array([-1.0]), np.zeros(2), np.ones(2))
    with pytest.raises(PlanlearnError, match="no feasible value for free parameter 1"):
        CubeMap(empty).point(np.full(2, 0.5))
