"""The envisaging rover's own map as an inset of its film: the field seen from above as the map knows it, so a
video shows the map growing as the rover drives.

Known posts are coloured by their mapped height (viridis, 0 to ``top_m``), unseen ones dark grey, and the rover is
a red dot. The image is oriented as a driver sees the field from behind: x (forward, the field's rows) up, y (left,
the field's columns from the right edge) to the left. :func:`map_panel` is the inset the film shows: the map with
its legend under it (the height scale, unseen, the rover, and an arrow up the page for forward, x), never over it
(and left out of a frame too small to read it in).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from planlearn.terrain.world.mapping import TerrainMap

UNSEEN_RGB = (55, 55, 60)
ROVER_RGB = (230, 30, 30)
LEGEND_RGB = (255, 255, 255)  # the legend's background, as the inset's border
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


def map_panel(
    terrain_map: TerrainMap,
    rover_xy_m: tuple[float, float] | None,
    height_px: int,
    top_m: float = 0.3,
    max_width_px: int | None = None,
) -> np.ndarray:
    """The map (:func:`map_image`, centred at the top) above its legend, on white: what the film's inset shows.

    A legend wider than ``max_width_px`` (a frame too small to read it in) is left out: the map alone.
    """
    image = map_image(terrain_map, rover_xy_m, height_px, top_m)
    legend = legend_image(max(8, height_px // 14), top_m)
    if max_width_px is not None and legend.shape[1] > max_width_px:
        return image
    width = max(image.shape[1], legend.shape[1])
    panel = np.full((image.shape[0] + legend.shape[0], width, 3), LEGEND_RGB, dtype=np.uint8)
    left = (width - image.shape[1]) // 2
    panel[: image.shape[0], left : left + image.shape[1]] = image
    panel[image.shape[0] :, : legend.shape[1]] = legend
    return panel


@lru_cache(maxsize=8)
def legend_image(font_px: int, top_m: float = 0.3) -> np.ndarray:
    """The map's legend (read-only, drawn once per size): seen heights 0 to ``top_m`` as a colour bar, unseen, the
    rover's dot, and which way is forward (x, up the map)."""
    from matplotlib import colormaps
    from PIL import Image, ImageDraw

    font = _font(font_px)
    line, pad, key = font_px + 4, 3, 3 * font_px
    labels = (f"seen: 0 to {top_m:g} m high", "unseen", "rover", "forward (x): up")
    text_w = max(int(ImageDraw.Draw(Image.new("RGB", (1, 1))).textlength(t, font=font)) for t in labels)
    img = Image.new("RGB", (2 * pad + key + pad + text_w + font_px, pad + 4 * line), LEGEND_RGB)
    draw = ImageDraw.Draw(img)
    mid = [pad + k * line + line // 2 for k in range(4)]
    bar = colormaps["viridis"](np.linspace(0.0, 1.0, key))[:, :3]
    for i, colour in enumerate((255 * bar).astype(int)):
        draw.line((pad + i, mid[0] - font_px // 3, pad + i, mid[0] + font_px // 3), fill=tuple(colour))
    draw.rectangle((pad, mid[1] - font_px // 3, pad + key - 1, mid[1] + font_px // 3), fill=UNSEEN_RGB)
    r = max(2, font_px // 3)
    draw.ellipse((pad + key // 2 - r, mid[2] - r, pad + key // 2 + r, mid[2] + r), fill=ROVER_RGB)
    tip, base, x = mid[3] - line // 2 + 1, mid[3] + line // 2 - 1, pad + key // 2
    draw.line((x, base, x, tip + r), fill=(0, 0, 0), width=max(1, font_px // 6))
    draw.polygon([(x, tip), (x - r, tip + r + 1), (x + r, tip + r + 1)], fill=(0, 0, 0))
    for y, text in zip(mid, labels, strict=True):
        top, bottom = draw.textbbox((0, 0), text, font=font)[1::2]
        draw.text((2 * pad + key, y - (top + bottom) // 2), text, fill=(0, 0, 0), font=font)
    out = np.asarray(img).copy()
    out.flags.writeable = False
    return out


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has one bitmap size only
        return ImageFont.load_default()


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
