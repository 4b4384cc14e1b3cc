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

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.errors import InputError, SourceLocation
from planlearn.interop._grid import HeightsOutOfLimits, check_unit, is_finite_number, is_whole_number, to_field
from planlearn.terrain.world.stepfield import DEFAULT_LIMITS, DEFAULT_POST_WIDTH_M, FieldLimits, StepField

ORIENTATIONS = ("map", "rows")
REDUCTIONS = ("median", "max", "mean")
BITS = (8, 16)


@dataclass(frozen=True)
class HeightMapConfig:
    """How pixels become posts; give ``height_scale_m`` or ``max_height_m`` (not both). Every number is finite."""

    post_width_m: float = knob(DEFAULT_POST_WIDTH_M, above=0.0, high=10.0)  # as FieldConfig.post_width_m
    """The posts' size (square, metres)."""
    pixels_per_post: int = knob(1, low=1, high=1000)  # 1000 posts of 1000 pixels: more than Pillow decodes
    """Each post is a square of this many pixels per side, reduced to one height."""
    height_scale_m: float | None = knob(None, above=0.0, high=1.0)  # a level a metre: 8 bits span 255 m
    """Metres per grey level."""
    min_height_m: float = knob(0.0, low=0.0, high=1000.0)  # a kilometre up is no ground robot's terrain
    """The height of grey level 0 (metres above the floor)."""
    max_height_m: float | None = knob(None, above=0.0, high=1000.0)
    """The height of the brightest level the image type has, 255 or 65535 (metres, above ``min_height_m``); the
    levels between are spread linearly."""
    unit_m: float | None = knob(None, above=0.0, high=10.0)  # as MapConfig.unit_m
    """Snap heights to the nearest multiple of this (the field's height unit, metres; None: heights as read)."""
    reduce: str = knob("median", choices=REDUCTIONS)
    """How a post's pixels become its height: their median, max or mean."""
    orientation: str = knob("map", choices=ORIENTATIONS)
    """map: travel to the right, the robot's left up (as planlearn draws fields); rows: image row = CSV row."""

    def __post_init__(self) -> None:
        if not (is_finite_number(self.post_width_m) and self.post_width_m > 0):
            raise ValueError(f"the post width must be a finite number > 0 (metres), got {self.post_width_m!r}")
        if (self.height_scale_m is None) == (self.max_height_m is None):
            raise ValueError("give either a height scale per grey level or a maximum height")
        if self.height_scale_m is not None and not (is_finite_number(self.height_scale_m) and self.height_scale_m > 0):
            raise ValueError(
                f"the height scale must be a finite number > 0 (metres per level), got {self.height_scale_m!r}"
            )
        if not (is_finite_number(self.min_height_m) and self.min_height_m >= 0):
            raise ValueError(
                "heights are above the floor: the minimum height must be a finite number ≥ 0, got "
                f"{self.min_height_m!r}"
            )
        if self.max_height_m is not None and not (
            is_finite_number(self.max_height_m) and self.max_height_m > self.min_height_m
        ):
            raise ValueError(
                f"the maximum height must be a finite number above the minimum {self.min_height_m!r} m, got "
                f"{self.max_height_m!r}"
            )
        if not (is_whole_number(self.pixels_per_post) and self.pixels_per_post >= 1):
            raise ValueError(f"pixels per post must be at least 1 (a whole number), got {self.pixels_per_post!r}")
        check_unit(self.unit_m)
        if self.reduce not in REDUCTIONS:
            raise ValueError(f"unknown reduction {self.reduce!r}; known: {', '.join(REDUCTIONS)}")
        if self.orientation not in ORIENTATIONS:
            raise ValueError(f"unknown orientation {self.orientation!r}; known: {', '.join(ORIENTATIONS)}")
        check_knobs(self)


def _decode(path: Path, where: SourceLocation, max_size_px: tuple[int, int] | None) -> tuple[np.ndarray, str]:
    """The pixels of an image file and their mode (a palette image as RGB or RGBA)."""
    from PIL import Image, UnidentifiedImageError

    img: Image.Image  # the opened file, or its RGB(A) conversion
    try:
        with Image.open(path) as img:
            width, height = img.size
            if max_size_px is not None and (width > max_size_px[0] or height > max_size_px[1]):
                raise InputError(
                    where,
                    f"the image is {width} × {height} pixels, more than the {max_size_px[0]} × {max_size_px[1]} a "
                    "field within its limits can have (FieldLimits.max_rows, max_cols posts of the pixels per post)",
                )
            img.load()
            mode = img.mode
            if mode in ("P", "PA"):  # a palette image is greyscale only if its palette is
                img = img.convert("RGBA" if mode == "PA" else "RGB")
                mode = img.mode
            return np.asarray(img), mode
    except InputError:
        raise
    except UnidentifiedImageError:
        raise InputError(where, "not an image file Pillow can read (expected a greyscale PNG)") from None
    except Exception as exc:
        # A corrupt or truncated file fails in Pillow's decoders with whatever they meet first: OSError, ValueError,
        # SyntaxError, EOFError, struct.error, zlib.error, IndexError, DecompressionBombError, ... Each means the
        # same to the user: this file is not an image that can be read.
        raise InputError(where, f"cannot read the image: {type(exc).__name__}: {exc}") from None


def read_grey_levels(path: str | Path, max_size_px: tuple[int, int] | None = None) -> tuple[np.ndarray, int]:
    """The grey levels of a greyscale image (row 0 at the top) and its bit depth (1, 8 or 16).

    ``max_size_px`` (width, height) refuses a larger image from its header, before its pixels are decoded.
    """
    path = Path(path)
    where = SourceLocation(str(path))
    if not path.is_file():
        raise InputError(where, "no such image file" if not path.exists() else "is not a file")
    with warnings.catch_warnings():
        # Pillow warns (UserWarning) about damaged metadata, say corrupt EXIF in a TIFF, that has no bearing on the
        # grey levels: the pixels either decode or fail, and that is what the user is told.
        warnings.simplefilter("ignore", UserWarning)
        array, mode = _decode(path, where, max_size_px)
    if array.size == 0:
        raise InputError(where, f"the image has no pixels (its shape is {array.shape})")
    if mode == "1":
        return array.astype(np.int64), 1
    if mode in ("L", "LA"):
        grey = array if mode == "L" else array[..., 0]  # alpha is ignored
        return grey.astype(np.int64), 8
    if mode.startswith("I;16") or mode == "I":  # some writers' 16-bit PNGs open as 32-bit integers ("I")
        levels = array.astype(np.int64)
        if levels.min() < 0 or levels.max() > 65535:
            raise InputError(where, f"a {mode} image with levels outside 0 … 65535; expected 8- or 16-bit greyscale")
        return levels, 16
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
    with np.errstate(over="ignore"):  # a huge scale: inf, which the field's limits refuse by name
        return config.min_height_m + levels.astype(np.float64) * scale


def _blocks(pixels: np.ndarray, k: int, reduce: str) -> np.ndarray:
    h, w = pixels.shape
    blocks = pixels.reshape(h // k, k, w // k, k).transpose(0, 2, 1, 3).reshape(h // k, w // k, k * k)
    reducers: dict[str, Callable[..., np.ndarray]] = {"median": np.median, "max": np.max, "mean": np.mean}
    with np.errstate(over="ignore", invalid="ignore"):  # as above: inf heights are refused by name
        return reducers[reduce](blocks, axis=-1)


def read_heightmap(path: str | Path, config: HeightMapConfig, limits: FieldLimits = DEFAULT_LIMITS) -> StepField:
    """A step field from a greyscale height-map image; a field outside ``limits`` is an ``InputError`` naming the
    file (the config's post width outside them, a ``ValueError``)."""
    limits.check_post_width(config.post_width_m)
    k = config.pixels_per_post
    rows_px, cols_px = limits.max_rows * k, limits.max_cols * k
    # (width, height): "map" lays the rows of posts out along the image's width, "rows" down its height
    max_size = (rows_px, cols_px) if config.orientation == "map" else (cols_px, rows_px)
    levels, bits = read_grey_levels(path, max_size)
    h, w = levels.shape
    if h % k or w % k:
        raise InputError(
            SourceLocation(str(path)),
            f"the image is {w} × {h} pixels, not a whole number of {k} × {k}-pixel posts; crop it or change "
            "the pixels per post",
        )
    posts = _blocks(levels_to_heights(levels, bits, config), k, config.reduce)
    heights = np.flipud(posts).T if config.orientation == "map" else posts
    try:
        return to_field(heights, config.post_width_m, config.unit_m, limits)
    except HeightsOutOfLimits as exc:
        scale = (
            f"{config.height_scale_m!r} m per grey level"
            if config.height_scale_m is not None
            else f"the brightest level at {config.max_height_m!r} m"
        )
        raise InputError(SourceLocation(str(path)), f"{exc}; check the height scale ({scale})") from None


def _round_up(value: float, digits: int = 3) -> float:
    """``value`` rounded up to ``digits`` significant digits (a suggestion that is never too small)."""
    step = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return math.ceil(value / step) * step


def heightmap_levels(field: StepField, height_scale_m: float, orientation: str = "map", bits: int = 16) -> np.ndarray:
    """The grey-level image of a field (one pixel per post), the inverse of ``read_heightmap``."""
    if orientation not in ORIENTATIONS:
        raise ValueError(f"unknown orientation {orientation!r}; known: {', '.join(ORIENTATIONS)}")
    if bits not in BITS:
        raise ValueError(f"a height map has 8 or 16 bits per pixel, not {bits!r}")
    if not (is_finite_number(height_scale_m) and height_scale_m > 0):
        raise ValueError(f"the height scale must be a finite number > 0 (metres per level), got {height_scale_m!r}")
    with np.errstate(over="ignore"):  # a tall post at a fine scale: inf, refused below as too tall
        levels = np.round(field.heights_m / height_scale_m)
    top, most = float(levels.max()), 2**bits - 1
    if top > most:
        tallest = float(field.heights_m.max())
        raise ValueError(
            f"the tallest post, {tallest!r} m, needs grey level {top:.6g} at {height_scale_m!r} m per level: more "
            f"than the {most} that {bits} bits hold; use a height scale of at least {_round_up(tallest / most):g} m "
            "per level"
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

    if bits not in BITS:
        raise ValueError(f"a height map has 8 or 16 bits per pixel, not {bits!r}")
    if not (is_whole_number(pixels_per_post) and pixels_per_post >= 1):
        raise ValueError(f"pixels per post must be at least 1 (a whole number), got {pixels_per_post!r}")
    # Pillow refuses to read an image of more than twice MAX_IMAGE_PIXELS (a "decompression bomb"): do not write
    # one (nor allocate its pixels) that could not be read back.
    pixels = field.rows * field.cols * pixels_per_post**2
    if Image.MAX_IMAGE_PIXELS is not None and pixels > 2 * Image.MAX_IMAGE_PIXELS:
        raise ValueError(
            f"{field.rows} × {field.cols} posts of {pixels_per_post} × {pixels_per_post} pixels make {pixels} pixels, "
            f"more than Pillow reads back ({2 * Image.MAX_IMAGE_PIXELS}); use fewer pixels per post"
        )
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
