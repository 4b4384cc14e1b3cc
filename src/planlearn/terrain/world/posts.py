"""Which post of a step field a point lies over: the one binning of points into post cells that the map, the rays'
ceilings and the point-cloud reconstruction share.

The field's frame: x along travel from the leading edge (row 0 spans 0 … one post width), y across from the centre
line (column 0 at the right-hand side, y = −cols·w/2); cells are numbered row-major, ``row · cols + col``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["post_cells"]


def post_cells(
    x_m: np.ndarray, y_m: np.ndarray, shape: tuple[int, int], post_width_m: float, half: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """For points at ``x_m``, ``y_m`` (arrays of one shape): which fall on a post of the ``shape`` grid — with
    ``half``, only those within ``half`` a post width of their post's centre along both axes (its inner square) —
    and the cell of each that does, in the arrays' order. Non-finite or far-off coordinates fall on no post."""
    rows, cols = shape
    w = post_width_m
    with np.errstate(over="ignore", invalid="ignore"):  # huge or NaN coordinates: the comparisons drop them
        u = x_m / w
        v = (y_m + cols * w / 2) / w
        row_f, col_f = np.floor(u), np.floor(v)
        keep = (row_f >= 0) & (row_f < rows) & (col_f >= 0) & (col_f < cols)
        if half is not None:
            keep &= (np.abs(u - row_f - 0.5) <= half) & (np.abs(v - col_f - 0.5) <= half)
    cells = row_f[keep].astype(np.int64) * cols + col_f[keep].astype(np.int64)
    return keep, cells
