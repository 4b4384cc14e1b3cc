"""Where a field comes from: a CSV file, or a pattern and seed generated on the fly (``FieldSource``).

Runs name fields by id (``random-s17``, ``valleyx2-s3``, or a CSV's path as given); :func:`source_json` records a
source in a results file exactly enough to rebuild the field, and :func:`source_from_json` reads it back.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planlearn.errors import InputError
from planlearn.terrain.world.stepfield import (
    DEFAULT_LIMITS,
    DEFAULT_POST_WIDTH_M,
    FieldConfig,
    StepField,
    generate,
    read_csv,
)


@dataclass(frozen=True)
class FieldSource:
    """A field by id: a CSV file (``path``) or a pattern and seed generated on the fly."""

    field_id: str
    path: str | None = None
    pattern: str = "random"
    seed: int = 0
    config: FieldConfig = field(default_factory=FieldConfig)
    post_width_m: float = DEFAULT_POST_WIDTH_M

    def load(self) -> StepField:
        if self.path is not None:
            return read_csv(self.path, self.post_width_m)
        return generate(self.pattern, self.seed, self.config)


def sources_from_files(paths: Sequence[str | Path], post_width_m: float = DEFAULT_POST_WIDTH_M) -> list[FieldSource]:
    """One source per CSV; the id is the path as given (unique per run)."""
    return [FieldSource(str(p), path=str(p), post_width_m=post_width_m) for p in dict.fromkeys(map(str, paths))]


def sources_from_seeds(
    count: int, seed: int, pattern: str = "random", config: FieldConfig | None = None
) -> list[FieldSource]:
    """``count`` generated fields with seeds ``seed … seed+count-1``; ids like ``random-s17``."""
    config = config or FieldConfig()
    tag = pattern if config.pallets == 1 else f"{pattern}x{config.pallets}"
    return [FieldSource(f"{tag}-s{seed + i}", pattern=pattern, seed=seed + i, config=config) for i in range(count)]


def source_json(source: FieldSource) -> dict[str, Any]:
    """Where a field came from, enough to rebuild it: the CSV (path as given), or the pattern, seed and options."""
    if source.path is not None:
        return {"csv": source.path, "post_width_m": source.post_width_m}
    return {"pattern": source.pattern, "seed": source.seed, "config": dataclasses.asdict(source.config)}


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
        return FieldSource(field_id, pattern=str(obj["pattern"]), seed=seed, config=config)
    except KeyError as exc:
        expected = "csv + post_width_m, or pattern + seed"
        raise InputError(where, f"{what} has no {exc.args[0]!r} (expected {expected})") from exc
    except (TypeError, ValueError) as exc:
        raise InputError(where, f"{what}: {exc}") from exc
