"""Where a field comes from: a CSV file, or a pattern and seed generated on the fly (``FieldSource``).

Runs name fields by id (``random-s17``, ``valleyx2-s3``, ``rubble+random+valley-s5`` for a course of three pallets
of different patterns, or a CSV's path as given); :func:`source_json` records a source in a results file exactly
enough to rebuild the field, and :func:`source_from_json` reads it back.

A :class:`PatternMix` (``random=4,rubble=3,valley=1``) draws each field's pattern(s) from weights by a fixed
interleaving, not a random draw: the weights are spread over a cycle of ``sum(weights)`` pallet slots (smooth
weighted round-robin: each pattern fills exactly its weight of the slots, evenly spaced), and pallet ``k`` of the
field with seed ``s`` in a course of ``K`` pallets takes slot ``(s·K + k) mod sum``. A field's patterns therefore
depend on its own seed only, so its id is stable when ``--count`` grows or a run resumes from another first seed,
and every window of ``sum(weights)`` consecutive seeds holds each pattern exactly its weight (a random draw could
leave a pattern out of a small run altogether).
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planlearn.errors import InputError
from planlearn.formats import JsonObject
from planlearn.io import file_identity
from planlearn.terrain.world.patterns import PATTERNS
from planlearn.terrain.world.stepfield import (
    DEFAULT_LIMITS,
    DEFAULT_POST_WIDTH_M,
    FieldConfig,
    StepField,
    generate,
    read_csv,
)


@dataclass(frozen=True)
class PatternMix:
    """Patterns with whole weights from 1 to 1000, in the order given (the order fixes the interleaving)."""

    weights: tuple[tuple[str, int], ...]
    # The interleaving's period is the weights' sum (``cycle``): a weight past 1000 is a typo, not a share, and a
    # huge one would make the period without end.
    _WEIGHTS = "a whole number from 1 to 1000"

    def __post_init__(self) -> None:
        if not self.weights:
            raise ValueError("a pattern mix names at least one pattern")
        names = [name for name, _ in self.weights]
        for name, weight in self.weights:
            if name not in PATTERNS:
                raise ValueError(f"unknown pattern {name!r} (known: {', '.join(PATTERNS)})")
            if not isinstance(weight, int) or isinstance(weight, bool) or not 1 <= weight <= 1000:
                raise ValueError(f"the weight of {name!r} must be {self._WEIGHTS}, got {weight!r}")
            if names.count(name) > 1:
                raise ValueError(f"pattern {name!r} is named twice")

    @classmethod
    def parse(cls, text: str) -> PatternMix:
        """``random=4,rubble=3`` → a mix; a ``ValueError`` says what is wrong with the text."""
        if not text.strip():
            raise ValueError("expected a pattern mix like random=4,rubble=3, got an empty one")
        weights = []
        for part in text.split(","):
            name, sep, value = part.strip().partition("=")
            if not sep or not name.strip():
                raise ValueError(f"expected PATTERN=WEIGHT, got {part.strip()!r}")
            if re.fullmatch(r"[0-9]{1,9}", value.strip()) is None:  # more digits are out of range, before int()
                raise ValueError(f"the weight of {name.strip()!r} must be {cls._WEIGHTS}, got {value.strip()!r}")
            weights.append((name.strip(), int(value)))
        return cls(tuple(weights))

    def __str__(self) -> str:
        return ",".join(f"{name}={weight}" for name, weight in self.weights)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.weights)

    @property
    def cycle(self) -> tuple[str, ...]:
        """One period of the interleaving: smooth weighted round-robin, each pattern its weight of the slots."""
        total = sum(w for _, w in self.weights)
        credit = [0] * len(self.weights)
        out = []
        for _ in range(total):
            credit = [c + w for c, (_, w) in zip(credit, self.weights, strict=True)]
            best = max(range(len(credit)), key=lambda i: (credit[i], -i))  # ties: the pattern named first
            credit[best] -= total
            out.append(self.weights[best][0])
        return tuple(out)

    def patterns_for(self, seed: int, pallets: int = 1) -> tuple[str, ...]:
        """The pattern of each pallet of the field with this seed."""
        cycle = self.cycle
        return tuple(cycle[(seed * pallets + k) % len(cycle)] for k in range(pallets))


PatternSpec = str | Sequence[str] | PatternMix  # one pattern, one per pallet in turn (cycled), or a mix


@dataclass(frozen=True)
class FieldSource:
    """A field by id: a CSV file (``path``) or a pattern (one per pallet for a mixed course) and a seed.

    ``load()`` builds the field; results files record a source exactly enough to rebuild it.
    """

    field_id: str
    """The field's id, unique in a run: ``random-s17``, ``rubble+valley-s4``, or a CSV's path (one name however
    it is spelled)."""
    path: str | None = None
    """The CSV file of post heights; None for a generated field."""
    pattern: str | tuple[str, ...] = "random"
    """A generated field's topography, or one per pallet in turn (ignored for a CSV)."""
    seed: int = 0
    """A generated field's seed."""
    config: FieldConfig = dataclasses.field(default_factory=FieldConfig)
    """A generated field's pallet size, post width, height unit and tallest post."""
    post_width_m: float = DEFAULT_POST_WIDTH_M
    """A CSV field's post width (metres; the file has none)."""

    def load(self) -> StepField:
        """Build the field: read the CSV, or generate the pattern from the seed.

        Returns:
            The step field (the same every time).

        Raises:
            InputError: a CSV that cannot be read or has a bad height.
        """
        if self.path is not None:
            return read_csv(self.path, self.post_width_m)
        return generate(self.pattern, self.seed, self.config)

    @property
    def patterns(self) -> tuple[str, ...]:
        """The pattern of each pallet (empty for a CSV)."""
        if self.path is not None:
            return ()
        if isinstance(self.pattern, str):
            return (self.pattern,) * self.config.pallets
        return tuple(self.pattern[k % len(self.pattern)] for k in range(self.config.pallets))

    @property
    def group(self) -> str:
        """What evaluation tables group by: the id without its seed (``rubble``, ``valleyx2``, ``a+b``; a CSV's id)."""
        return self.field_id if self.path is not None else _tag(self.patterns)


def _tag(patterns: tuple[str, ...]) -> str:
    """``random`` (one pallet), ``randomx3`` (three of one pattern, today's ids) or ``rubble+random+valley``."""
    if len(set(patterns)) == 1:
        return patterns[0] if len(patterns) == 1 else f"{patterns[0]}x{len(patterns)}"
    return "+".join(patterns)


# Ten hand-made NIST-style fields (uniform random posts, stairs, hills, a cross slope, pinnacles, a saddle, a trench,
# a chicane), shipped with the package: fields no generator produced, to test on (docs/terrain.md).
HAND_MADE_DIR = Path(__file__).resolve().parent / "fields" / "nist"


def hand_made_sources() -> list[FieldSource]:
    """Ten hand-made NIST-style step fields that ship with planlearn: fields no generator produced (uniform random
    posts, stairs, hills, a cross slope, pinnacles, a saddle, a trench, a chicane).

    Returns:
        Their sources, named ``nist/<name>``, in name order.
    """
    paths = sorted(HAND_MADE_DIR.glob("*.csv"), key=lambda p: p.stem)
    return [FieldSource(f"nist/{p.stem}", path=str(p)) for p in paths]


def sources_from_files(paths: Sequence[str | Path], post_width_m: float = DEFAULT_POST_WIDTH_M) -> list[FieldSource]:
    """One source per CSV file; each id is the file's one name however its path is spelled
    (:func:`~planlearn.io.file_identity`: ``f.csv``, ``./f.csv`` and ``$PWD/f.csv`` are one source).

    Args:
        paths: the CSV files of post heights.
        post_width_m: their posts' size (square, metres).

    Returns:
        The sources, in the order given.
    """
    names = dict.fromkeys(file_identity(p) for p in paths)
    return [FieldSource(name, path=name, post_width_m=post_width_m) for name in names]


def seeded_source(seed: int, pattern: PatternSpec = "random", config: FieldConfig | None = None) -> FieldSource:
    """The generated field of one seed; ids like ``random-s17``, ``randomx2-s3`` or ``rubble+valley-s4``."""
    config = config or FieldConfig()
    if isinstance(pattern, PatternMix):
        patterns = pattern.patterns_for(seed, config.pallets)
    elif isinstance(pattern, str):
        patterns = (pattern,) * config.pallets
    else:
        names = tuple(pattern)
        if not names:
            raise ValueError(f"name at least one step-field pattern; known: {', '.join(PATTERNS)}")
        patterns = tuple(names[k % len(names)] for k in range(config.pallets))
    # one pattern throughout is recorded as a name, as it always was (saved sources and resumed logs still match)
    recorded: str | tuple[str, ...] = patterns[0] if len(set(patterns)) == 1 else patterns
    return FieldSource(f"{_tag(patterns)}-s{seed}", pattern=recorded, seed=seed, config=config)


def sources_from_seeds(
    count: int, seed: int, pattern: PatternSpec = "random", config: FieldConfig | None = None
) -> list[FieldSource]:
    """``count`` generated fields with seeds ``seed … seed+count-1``, ids like ``random-s17`` or ``rubble+valley-s4``.

    Args:
        count: how many fields.
        seed: the first seed.
        pattern: a topography (``"random"``), one per pallet in turn (a sequence), or a ``PatternMix``.
        config: the generator's options; None: the defaults.

    Returns:
        The sources, in seed order.
    """
    return [seeded_source(seed + i, pattern, config) for i in range(count)]


def fields(
    count: int, seed: int = 0, pattern: PatternSpec = "random", *, pallets: int = 1, config: FieldConfig | None = None
) -> list[FieldSource]:
    """Generated step fields, named by pattern and seed (``rubble-s3``), for [`evaluate`][planlearn.evaluate] to drive.

    Args:
        count: how many fields, seeds ``seed`` … ``seed + count - 1``.
        seed: the first seed.
        pattern: a topography of [`PATTERNS`][] (``"random"``, ``"rubble"``,
            ``"diagonal-hill"`` …), one per pallet in turn (a list), or a mix such as ``"random=4,rubble=3"``.
        pallets: pallets in a row along the course (with a mix: a mixed course).
        config: the generator's options (post size, height unit, tallest post); ``pallets`` overrides its own.

    Returns:
        The fields' sources, in seed order.

    Examples:
        >>> [f.field_id for f in fields(2, seed=5, pattern="rubble")]
        ['rubble-s5', 'rubble-s6']
    """
    spec: PatternSpec = PatternMix.parse(pattern) if isinstance(pattern, str) and "=" in pattern else pattern
    base = dataclasses.replace(config or FieldConfig(), pallets=pallets)
    base.check()
    return sources_from_seeds(count, seed, spec, base)


def source_json(source: FieldSource) -> JsonObject:
    """Where a field came from, enough to rebuild it: the CSV (path as given), or the pattern (a list of one per
    pallet for a mixed course), seed and options."""
    if source.path is not None:
        return {"csv": source.path, "post_width_m": source.post_width_m}
    pattern = source.pattern if isinstance(source.pattern, str) else list(source.pattern)
    return {"pattern": pattern, "seed": source.seed, "config": dataclasses.asdict(source.config)}


def source_from_json(field_id: str, obj: Any, where: str = "evaluation JSON") -> FieldSource:
    """The inverse of :func:`source_json`; a malformed entry is an ``InputError`` naming ``where`` and the field."""
    what = f"field {field_id!r}: source"
    if not isinstance(obj, dict):
        raise InputError(where, f"{what} must be an object, got {type(obj).__name__}")
    try:
        if "csv" in obj:
            DEFAULT_LIMITS.check_post_width(float(obj["post_width_m"]))
            return FieldSource(field_id, path=str(obj["csv"]), post_width_m=float(obj["post_width_m"]))
        config = FieldConfig(**obj.get("config", {}))
        config.check()  # here, naming the file, rather than when the field is first loaded
        seed = obj["seed"]
        if not isinstance(seed, int) or isinstance(seed, bool):
            raise ValueError(f"seed must be an integer, got {seed!r}")
        return FieldSource(field_id, pattern=_pattern_from_json(obj["pattern"]), seed=seed, config=config)
    except KeyError as exc:
        expected = "csv + post_width_m, or pattern + seed"
        raise InputError(where, f"{what} has no {exc.args[0]!r} (expected {expected})") from exc
    except (TypeError, ValueError) as exc:
        raise InputError(where, f"{what}: {exc}") from exc


def _pattern_from_json(obj: Any) -> str | tuple[str, ...]:
    """A pattern name, or a non-empty list of them (a mixed course); unknown names are refused here."""
    names = [obj] if isinstance(obj, str) else obj
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise ValueError(f"pattern must be a name or a list of names, got {obj!r}")
    for name in names:
        if name not in PATTERNS:
            raise ValueError(f"unknown pattern {name!r} (known: {', '.join(PATTERNS)})")
    return obj if isinstance(obj, str) else tuple(names)
