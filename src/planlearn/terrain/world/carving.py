"""Free-space carving: the heights a range image's rays passed over bound the posts beneath them.

A post is a box filling its square from the floor up, so a ray that crosses a square's column at height z and goes
on to a return farther away passes above that post: the post is lower than z. Every return therefore bounds every
post its ray flew over — including posts the imager never saw the top of, such as the far side of a ridge, which a
ray grazing the crest towards the floor beyond flies over on its way down. ``TerrainMap`` keeps the least such
height per cell (its *ceiling*) and caps its unknown-cell fill with it (elevation mappers call this visibility
clean-up or ray carving).

Only the straight part of each ray well short of its return counts (``margin_m`` along the ray, for the range
noise), and the bound keeps a ``tolerance_m`` above the ray for the pose's rounding; rays without a return bound
nothing (a miss says nothing of how far the ray went before it left the imager's range).
"""

from __future__ import annotations

import numpy as np

from planlearn.terrain.world.posts import post_cells

__all__ = ["ray_ceilings"]


def ray_ceilings(
    points_world: np.ndarray,
    origin_world: np.ndarray,
    shape: tuple[int, int],
    post_width_m: float,
    stride: int = 4,
    margin_m: float = 0.05,
    tolerance_m: float = 0.02,
) -> tuple[np.ndarray, np.ndarray]:
    """The cells (row-major indices of a ``shape`` grid of ``post_width_m`` posts, row 0 from x = 0, columns
    centred on y = 0) every ``stride``-th ray flew over and the ray's height there plus ``tolerance_m``: one entry
    per sample, half a post width apart along the ray's ground track."""
    pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)[::stride]
    pts = pts[np.isfinite(pts).all(axis=1)]
    origin = np.asarray(origin_world, dtype=np.float64).reshape(3)
    if not len(pts):
        return np.empty(0, dtype=np.int64), np.empty(0)
    d = pts - origin
    length = np.linalg.norm(d, axis=1)
    ground = np.hypot(d[:, 0], d[:, 1])
    w = post_width_m
    n = max(2, int(np.ceil(float(ground.max()) / (w / 2))) + 1)
    t = np.linspace(0.0, 1.0, n)[None, :]  # (1, n) along every ray
    t_max = np.clip(1.0 - margin_m / np.maximum(length, 1e-9), 0.0, 1.0)[:, None]
    use = t <= t_max
    x = origin[0] + t * d[:, :1]
    y = origin[1] + t * d[:, 1:2]
    z = origin[2] + t * d[:, 2:3] + tolerance_m
    on_post, cells = post_cells(x[use], y[use], shape, w)
    return cells, z[use][on_post]
