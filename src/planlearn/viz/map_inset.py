"""The envisaging rover's own map as an inset of its film: the field seen from above as the map knows it, so a
video shows the map growing as the rover drives.

Known posts are coloured by their mapped height (viridis, 0 to ``top_m``), unseen ones dark grey, and the rover is
a red dot. The image is oriented as a driver sees the field from behind: x (forward, the field's rows) up, y (left,
the field's columns from the right edge) to the left.
"""

from __future__ import annotations

import numpy as np

from planlearn.terrain.world.mapping import TerrainMap

UNSEEN_RGB = (55, 55, 60)
ROVER_RGB = (230, 30, 30)
BORDER_PX = 2


def map_image(
    terrain_map: TerrainMap, rover_xy_m: tuple[float, float] | None, height_px: int, top_m: float = 0.3
) -> np.ndarray:
    """An RGB ``uint8`` image of the map, ``height_px`` tall (each post a square of whole pixels, at least 1)."""
    from matplotlib import colormaps

    fp = terrain_map.footprint
    heights = terrain_map.heights_m[::-1, ::-1]  # far rows at the top, the left (+y) columns on the left
    known = np.isfinite(heights)
    rgb = colormaps["viridis"](np.clip(np.where(known, heights, 0.0) / top_m, 0.0, 1.0))[..., :3]
    image = np.where(known[..., None], (255 * rgb).astype(np.uint8), np.array(UNSEEN_RGB, dtype=np.uint8))
    scale = max(1, height_px // fp.rows)
    image = np.repeat(np.repeat(image, scale, axis=0), scale, axis=1)
    if rover_xy_m is not None:
        x_m, y_m = rover_xy_m
        row = (fp.rows - x_m / fp.post_width_m) * scale  # image rows grow as x falls
        col = (fp.width_m / 2 - y_m) / fp.post_width_m * scale  # image columns grow as y falls
        r, c = np.ogrid[: image.shape[0], : image.shape[1]]
        dot = (r - row) ** 2 + (c - col) ** 2 <= max(2.0, scale / 2) ** 2
        image[dot] = ROVER_RGB
    return image


def paste_top_right(frame: np.ndarray, inset: np.ndarray, margin_px: int = 8) -> np.ndarray:
    """``frame`` with ``inset`` in a white border at its top right (cropped to fit a small frame)."""
    out = np.array(frame, copy=True)
    h = min(inset.shape[0], out.shape[0] - 2 * (margin_px + BORDER_PX))
    w = min(inset.shape[1], out.shape[1] - 2 * (margin_px + BORDER_PX))
    if h <= 0 or w <= 0:
        return out
    top, left = margin_px + BORDER_PX, out.shape[1] - margin_px - BORDER_PX - w
    out[top - BORDER_PX : top + h + BORDER_PX, left - BORDER_PX : left + w + BORDER_PX] = 255
    out[top : top + h, left : left + w] = inset[:h, :w]
    return out
