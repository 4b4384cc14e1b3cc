"""Step-field topographies (Jacoff et al. 2008): each maps a seeded generator to post heights in height units.

A pattern is ``f(rng, (rows, cols), max_units) -> int array``; the caller clips to ``[0, max_units]`` and scales
by the unit. Rows run along the direction of travel, columns across. The NIST topographies are deterministic
shapes; the seed only varies where their ridge or peak sits, and little: ``diagonal-hill`` has two fields in all,
``perpendicular-hill`` three, ``pinnacle`` and ``valley`` nine each. ``diagonal-hill-varied`` and
``perpendicular-hill-varied`` move the ridge with the seed (a new field per seed), so that held-out hills are not the
training ones. ``random`` is the one
the paper's experiments are about; ``rubble`` is an earlier, harder calibration.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Pattern = Callable[[np.random.Generator, tuple[int, int], int], np.ndarray]

# Random fields (calibrated in docs/terrain.md): a random undulation over the whole height range — one random value
# every RANDOM_LATTICE_POSTS posts, bilinearly interpolated and rounded, so that adjacent posts differ by about one
# unit (what the rover climbs) and here and there by two (what it does not) — with holes RANDOM_SPIKE_UNITS deep.
# The lattice row on the leading edge and those past the trailing edge are held to one unit, so that the first row
# is at most one unit tall and the last rows fall towards one: a cliff at the entry would make a field impossible.
# ``rubble`` is the first calibration: a gentler undulation (to one unit below the top) with isolated pillars
# RANDOM_SPIKE_UNITS tall as well. Pillars make a field a maze that only a search of the whole field threads, which
# a situation-action tree cannot learn to drive (docs/terrain.md, "Why random fields have no pillars").
RANDOM_LATTICE_POSTS = 4
RANDOM_HOLE_PROBABILITY = 0.02
RUBBLE_PILLAR_PROBABILITY = 0.025
RANDOM_SPIKE_UNITS = 2


def flat(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """Every post one unit tall: the robot only has to climb on and off."""
    del rng  # the flat field is the same for every seed
    return np.full(shape, min(1, max_units), dtype=np.int64)


def perpendicular_hill(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """A ridge across the direction of travel: heights rise row by row to a crest, then fall."""
    rows, cols = shape
    crest = (rows - 1) / 2 + rng.integers(-1, 2)  # the crest row wanders by a post either way
    half = max(crest, rows - 1 - crest, 1.0)
    profile = np.rint(max_units * (1 - np.abs(np.arange(rows) - crest) / half)).astype(np.int64)
    return np.repeat(profile[:, None], cols, axis=1)


def perpendicular_hill_varied(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """The perpendicular hill with its ridge moved by the seed, so that held-out fields are not the training ones:
    ``perpendicular-hill`` has three fields in all (its crest row wanders by one post). The crest is the tallest post
    or one unit lower; its row lies anywhere the slopes can be climbed (at least one post per unit either side); each
    slope's length is drawn between that and the rows on its side (the NIST hill's), so the two sides differ; the
    ridge is skewed by up to 0.15 rows per column (about 8.5°: still across the direction of travel). The entry and
    exit rows stay within a unit of the floor, as the NIST hill's do, on any pallet long enough for the climb (at
    least twice the crest's units in rows, as the default 12 rows are for 4); a shorter one has its crest mid-way."""
    rows, cols = shape
    crest = max_units - int(rng.integers(0, 2))
    lo, hi = float(crest), float(rows - 1 - crest)
    crest_row = rng.uniform(lo, hi) if hi > lo else (rows - 1) / 2
    up = rng.uniform(crest, max(crest, crest_row))  # posts from the floor to the crest, entry side
    down = rng.uniform(crest, max(crest, rows - 1 - crest_row))
    skew = rng.uniform(-0.15, 0.15)  # rows the crest moves per column across
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    ridge = crest_row + skew * (j - (cols - 1) / 2)
    ahead = (i - ridge) / np.sqrt(1 + skew**2)  # from the ridge line along travel, in posts (< 0: before it)
    fall = np.where(ahead < 0, -ahead / max(up, 1.0), ahead / max(down, 1.0))
    return np.rint(crest * np.clip(1 - fall, 0, 1)).astype(np.int64)


def diagonal_hill(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """A ridge along a diagonal of the pallet: crossing it rolls the robot (the seed picks which diagonal)."""
    rows, cols = shape
    i, j = np.meshgrid(np.arange(rows), np.arange(cols) * (rows - 1) / max(cols - 1, 1), indexing="ij")
    if rng.integers(2):
        j = (rows - 1) - j
    distance = np.abs(i - j) / np.sqrt(2)  # from the ridge line, in posts
    half = (rows - 1) / np.sqrt(2) / 2
    return np.rint(max_units * np.clip(1 - distance / half, 0, 1)).astype(np.int64)


def diagonal_hill_varied(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """The diagonal hill with its ridge moved by the seed, so that held-out fields are not the training ones:
    ``diagonal-hill`` has two fields in all (one per diagonal). The ridge's slant is 0.6–1.4 times the pallet's
    diagonal, its line is shifted across by up to a quarter of the pallet, its crest is the tallest post or one unit
    lower, and it runs along either diagonal; its width is the diagonal hill's."""
    rows, cols = shape
    slant = rng.uniform(0.6, 1.4) * (cols - 1) / max(rows - 1, 1)  # columns the ridge crosses per row
    offset = rng.uniform(-0.25, 0.25) * (cols - 1)
    crest = max_units - int(rng.integers(0, 2))
    sign = 1.0 if rng.integers(2) else -1.0
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    ridge = (cols - 1) / 2 + offset + sign * slant * (i - (rows - 1) / 2)
    distance = np.abs(j - ridge) / np.sqrt(1 + slant**2)  # across the ridge line, in posts
    half = (rows - 1) / np.sqrt(2) / 2
    return np.rint(crest * np.clip(1 - distance / half, 0, 1)).astype(np.int64)


def _pyramid(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    rows, cols = shape
    ci = (rows - 1) / 2 + rng.integers(-1, 2)
    cj = (cols - 1) / 2 + rng.integers(-1, 2)
    i, j = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    distance = np.maximum(np.abs(i - ci), np.abs(j - cj))  # Chebyshev distance: square rings of equal height
    half = max(rows, cols) / 2
    return np.rint(max_units * np.clip(1 - distance / half, 0, 1)).astype(np.int64)


def pinnacle(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """A square pyramid near the centre: the tallest posts in the middle, to be climbed or driven round."""
    return _pyramid(rng, shape, max_units)


def valley(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """The pinnacle upside down: a pit in the middle, rims all round."""
    return max_units - _pyramid(rng, shape, max_units)


def _undulation(rng: np.random.Generator, shape: tuple[int, int], top_units: int) -> np.ndarray:
    """Lattice values uniform in [0, top_units], edges held to one unit, interpolated and rounded."""
    rows, cols = shape
    lattice = RANDOM_LATTICE_POSTS
    coarse = rng.uniform(0, max(top_units, 1), size=(rows // lattice + 2, cols // lattice + 2))
    last = (rows - 1) // lattice  # the last lattice row inside the field
    coarse[0] = np.minimum(coarse[0], 1.0)
    coarse[last + 1 :] = np.minimum(coarse[last + 1 :], 1.0)
    return np.rint(_bilinear(coarse, rows, cols, lattice)).astype(np.int64)


def _spikes(rng: np.random.Generator, units: np.ndarray, pillar_probability: float) -> np.ndarray:
    """Pillars (+RANDOM_SPIKE_UNITS) and holes (−RANDOM_SPIKE_UNITS) at random posts; one draw per post."""
    draw = rng.random(units.shape)
    units[draw < pillar_probability] += RANDOM_SPIKE_UNITS
    hole = (draw >= pillar_probability) & (draw < pillar_probability + RANDOM_HOLE_PROBABILITY)
    units[hole] -= RANDOM_SPIKE_UNITS
    return units


def random(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """An undulation over the whole height range (steps of about one unit, here and there two) with holes."""
    return _spikes(rng, _undulation(rng, shape, max_units), 0.0)


def rubble(rng: np.random.Generator, shape: tuple[int, int], max_units: int) -> np.ndarray:
    """The first calibration: a gentler undulation with pillars and holes to steer round."""
    return _spikes(rng, _undulation(rng, shape, max_units - 1), RUBBLE_PILLAR_PROBABILITY)


def _bilinear(coarse: np.ndarray, rows: int, cols: int, spacing: int) -> np.ndarray:
    """Sample a lattice (one value every ``spacing`` posts) at every post by bilinear interpolation."""
    i = np.arange(rows) / spacing
    j = np.arange(cols) / spacing
    i0, j0 = np.floor(i).astype(int), np.floor(j).astype(int)
    fi, fj = (i - i0)[:, None], (j - j0)[None, :]
    a = coarse[np.ix_(i0, j0)]
    b = coarse[np.ix_(i0 + 1, j0)]
    c = coarse[np.ix_(i0, j0 + 1)]
    d = coarse[np.ix_(i0 + 1, j0 + 1)]
    return a * (1 - fi) * (1 - fj) + b * fi * (1 - fj) + c * (1 - fi) * fj + d * fi * fj


PATTERNS: dict[str, Pattern] = {
    "flat": flat,
    "perpendicular-hill": perpendicular_hill,
    "perpendicular-hill-varied": perpendicular_hill_varied,
    "diagonal-hill": diagonal_hill,
    "diagonal-hill-varied": diagonal_hill_varied,
    "pinnacle": pinnacle,
    "valley": valley,
    "random": random,
    "rubble": rubble,
}
"""The topographies a step field is generated from, by name: each draws a pallet's post heights (in height units)
from a random generator."""
