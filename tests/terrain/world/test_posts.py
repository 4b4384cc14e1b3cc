"""Binning points into post cells: the one rule the map, the rays' ceilings and the point-cloud reader share."""

from __future__ import annotations

import numpy as np

from planlearn.terrain.world.posts import post_cells


def test_points_land_on_their_post_row_major_from_the_leading_edge_and_the_right_side() -> None:
    # a 2 × 3 grid of 0.1 m posts spans x 0 … 0.2 and y −0.15 … 0.15
    x = np.array([0.05, 0.15, 0.05, 0.199, 0.05])
    y = np.array([-0.10, -0.10, 0.10, 0.149, 0.0])
    keep, cells = post_cells(x, y, (2, 3), 0.1)
    assert keep.all()
    assert cells.tolist() == [0, 3, 2, 5, 1]


def test_points_off_the_grid_or_not_finite_fall_on_no_post() -> None:
    x = np.array([-0.01, 0.25, 0.05, np.nan, 1e308 * 10, 0.05])
    y = np.array([0.0, 0.0, 0.16, 0.0, 0.0, 0.0])
    keep, cells = post_cells(x, y, (2, 3), 0.1)
    assert keep.tolist() == [False, False, False, False, False, True]
    assert cells.tolist() == [1]


def test_the_inner_square_keeps_points_near_a_posts_centre_only() -> None:
    x = np.array([0.05, 0.09, 0.05])
    y = np.array([0.0, 0.0, 0.048])
    keep, _ = post_cells(x, y, (2, 3), 0.1, half=0.25)
    assert keep.tolist() == [True, False, False]
    grid_x, grid_y = np.meshgrid([0.05, 0.15], [-0.1, 0.0, 0.1], indexing="ij")  # any array shape, in its order
    keep, cells = post_cells(grid_x, grid_y, (2, 3), 0.1, half=0.25)
    assert keep.shape == (2, 3) and cells.tolist() == [0, 1, 2, 3, 4, 5]
