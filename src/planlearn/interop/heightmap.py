"""Step fields from and to greyscale height-map images (PNG, 8- or 16-bit).

Images are read and written with Pillow (a dependency of matplotlib, so always present): matplotlib's own
``imread`` scales every PNG to floats in [0, 1] and so loses the grey *level* that ``--height-scale-m`` counts
in, and its ``imsave`` writes 8-bit colour only.

Grey level → height: ``min_height_m + level × height_scale_m``, or the image type's full range (0 … 255 or
0 … 65535) mapped linearly onto ``[min_height_m, max_height_m]``. Each post is a square block of
``pixels_per_post`` pixels, reduced to one height (median by default: robust to anti-aliased edges).

Orientation ``"map"`` (the default) reads the image as planlearn's figures draw a field: the direction of travel
(rows of posts, +x) to the right, the robot's left (+y, the last column) up. ``"rows"`` reads it as the CSV
is laid out: image row i is post row i, image column j is post column j.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planlearn.errors import InputError, SourceLocation
from planlearn.interop._grid import to_field
from planlearn.terrain.world.stepfield import DEFAULT_POST_WIDTH_M, StepField

ORIENTATIONS = ("map", "rows")
REDUCTIONS = ("median", "max", "mean")


@dataclass(frozen=True)
class HeightMapConfig:
    """How pixels become posts; give ``height_scale_m`` or ``max_height_m`` (not both)."""

    post_width_m: float = DEFAULT_POST_WIDTH_M
    pixels_per_post: int = 1
    height_scale_m: float | None = None  # metres per grey level
    min_height_m: float = 0.0  # the height of grey level 0
    max_height_m: float | None = None  # the height of the brightest level the image type has
    unit_m: float | None = None  # snap heights to the nearest multiple (the field's height unit)
    reduce: str = "median"
    orientation: str = "map"

    def __post_init__(self) -> None:
        if (self.height_scale_m is None) == (self.max_height_m is None):
            raise ValueError("give either a height scale per grey level or a maximum height")
        if self.height_scale_m is not None and not self.height_scale_m > 0:
            raise ValueError(f"the height scale must be positive, got {self.height_scale_m}")
        if self.max_height_m is not None and not self.max_height_m > self.min_height_m:
            raise ValueError(f"the maximum height must exceed the minimum {self.min_height_m}")
        if not self.min_height_m >= 0:
            raise ValueError(f"heights are above the floor: the minimum height must be ≥ 0, got {self.min_height_m}")
        if self.pixels_per_post < 1:
            raise ValueError(f"pixels per post must be at least 1, got {self.pixels_per_post}")
        if self.reduce not in REDUCTIONS:
            raise ValueError(f"unknown reduction {self.reduce!r}; known: {', '.join(REDUCTIONS)}")
        if self.orientation not in ORIENTATIONS:
            raise ValueError(f"unknown orientation {self.orientation!r}; known: {', '.join(ORIENTATIONS)}")


def read_grey_levels(path: str | Path) -> tuple[np.ndarray, int]:
    """The grey levels of a greyscale image (row 0 at the top) and its bit depth (1, 8 or 16)."""
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    where = SourceLocation(str(path))
    if not path.is_file():
        raise InputError(where, "no such image file" if not path.exists() else "is not a file")
    img: Image.Image  # the opened file, or its RGB(A) conversion
    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            if mode in ("P", "PA"):  # a palette image is greyscale only if its palette is
                img = img.convert("RGBA" if mode == "PA" else "RGB")
                mode = img.mode
            array = np.asarray(img)
    except UnidentifiedImageError:
        raise InputError(where, "not an image file Pillow can read (expected a greyscale PNG)") from None
    except (OSError, ValueError, Image.DecompressionBombError) as exc:  # truncated, corrupt, absurdly large
        raise InputError(where, f"cannot read the image: {exc}") from None
    if mode == "1":
        return array.astype(np.int64), 1
    if mode in ("L", "LA"):
        grey = array if mode == "L" else array[..., 0]  # alpha is ignored
        return grey.astype(np.int64), 8
    if mode.startswith("I;16"):
        return array.astype(np.int64), 16
    if mode == "I":  # some writers' 16-bit PNGs open as 32-bit integers
        if array.min() < 0 or array.max() > 65535:
            raise InputError(where, "a 32-bit integer image; expected 8- or 16-bit greyscale")
        return array.astype(np.int64), 16
    if mode in ("RGB", "RGBA"):
        rgb = array[..., :3]
        if not ((rgb[..., 0] == rgb[..., 1]) & (rgb[..., 1] == rgb[..., 2])).all():
            raise InputError(where, "a colour image; a height map must be greyscale (convert it first)")
        return rgb[..., 0].astype(np.int64), 8
    raise InputError(where, f"image mode {mode!r} is not supported; expected 8- or 16-bit greyscale")


def levels_to_heights(levels: np.ndarray, bits: int, config: HeightMapConfig) -> np.ndarray:
    if config.height_scale_m is not None:
        scale = config.height_scale_m
    else:
        assert config.max_height_m is not None
        scale = (config.max_height_m - config.min_height_m) / (2**bits - 1)
    return config.min_height_m + levels.astype(np.float64) * scale


def _blocks(pixels: np.ndarray, k: int, reduce: str) -> np.ndarray:
    h, w = pixels.shape
    blocks = pixels.reshape(h // k, k, w // k, k).transpose(0, 2, 1, 3).reshape(h // k, w // k, k * k)
    reducers: dict[str, Callable[..., np.ndarray]] = {"median": np.median, "max": np.max, "mean": np.mean}
    return reducers[reduce](blocks, axis=-1)


def read_heightmap(path: str | Path, config: HeightMapConfig) -> StepField:
    """A step field from a greyscale height-map image."""
    levels, bits = read_grey_levels(path)
    k = config.pixels_per_post
    h, w = levels.shape
    if h % k or w % k:
        raise InputError(
            SourceLocation(str(path)),
            f"the image is {w} × {h} pixels, not a whole number of {k} × {k}-pixel posts; crop it or change "
            "the pixels per post",
        )
    posts = _blocks(levels_to_heights(levels, bits, config), k, config.reduce)
    heights = np.flipud(posts).T if config.orientation == "map" else posts
    return to_field(heights, config.post_width_m, config.unit_m)


def heightmap_levels(field: StepField, height_scale_m: float, orientation: str = "map", bits: int = 16) -> np.ndarray:
    """The grey-level image of a field (one pixel per post), the inverse of ``read_heightmap``."""
    if orientation not in ORIENTATIONS:
        raise ValueError(f"unknown orientation {orientation!r}; known: {', '.join(ORIENTATIONS)}")
    levels = np.round(field.heights_m / height_scale_m)
    if levels.max() > 2**bits - 1:
        raise ValueError(
            f"the tallest post, {field.heights_m.max()} m, needs grey level {int(levels.max())}: more than {bits} "
            "bits hold; use a larger height scale"
        )
    grid = np.flipud(levels.T) if orientation == "map" else levels
    return grid.astype(np.uint16 if bits == 16 else np.uint8)


def write_heightmap(
    field: StepField,
    path: str | Path,
    height_scale_m: float = 0.001,
    orientation: str = "map",
    bits: int = 16,
    pixels_per_post: int = 1,
) -> None:
    """A greyscale PNG of a field's heights (``height_scale_m`` metres per grey level; 1 mm by default)."""
    from PIL import Image

    if bits not in (8, 16):
        raise ValueError(f"a height map has 8 or 16 bits per pixel, not {bits}")
    grid = heightmap_levels(field, height_scale_m, orientation, bits)
    if pixels_per_post > 1:
        grid = np.kron(grid, np.ones((pixels_per_post, pixels_per_post), dtype=grid.dtype))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        Image.fromarray(grid).save(tmp, format="PNG")  # mode L or I;16 from the array's dtype
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
