"""The result of an evaluation, typed, and the one owner of its file format (``planlearn.terrain.evaluation/2``).

``Evaluation`` holds each controller's ``Run`` on every field; ``summary()`` and ``table()`` sum them up; ``save`` and
``load`` write and read ``planlearn terrain evaluate --json``'s file (docs/reference/formats/evaluation-json.md)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Any, ClassVar

from planlearn.formats import FormatError, JsonObject, JsonValue, SavedJson, expect_format
from planlearn.terrain.control.runs import ControllerSummary, FieldResult, Run, format_table, number, path_of
from planlearn.terrain.world.physics import NOMINAL_WORLD, WorldPhysics

__all__ = ["FORMAT", "ControllerSummary", "Evaluation", "FieldResult", "Run", "format_table", "path_of"]

FORMAT = "planlearn.terrain.evaluation/2"


@dataclass(frozen=True)
class Evaluation(SavedJson):
    """Every controller on every field: what [`evaluate`][planlearn.evaluate] returns.

    Attributes:
        controllers: the controllers' names, in order.
        fields: each field's runs, in the order the fields were given.
        world: the physics the rover drove in (the planners' model is always nominal).
        envisage: the envisaging rover's settings, when it drove.
        model: the tree's file, when one was named.
        wall_time_s: how long the evaluation took.
    """

    FORMAT: ClassVar[str] = FORMAT
    KIND: ClassVar[str] = "an evaluation (`terrain evaluate --json`)"

    controllers: tuple[str, ...]
    fields: tuple[FieldResult, ...]
    world: WorldPhysics = NOMINAL_WORLD
    envisage: Mapping[str, JsonValue] | None = None
    model: str | None = None
    wall_time_s: float = 0.0

    def runs(self, controller: str) -> tuple[Run, ...]:
        """One controller's run on every field.

        Args:
            controller: the controller's name (a ``KeyError`` when none of that name drove).

        Returns:
            Its runs, in field order."""
        if controller not in self.controllers:
            raise KeyError(f"no controller {controller!r} in this evaluation; it has {', '.join(self.controllers)}")
        return tuple(f.runs[controller] for f in self.fields)

    def summary(self) -> dict[str, ControllerSummary]:
        """Each controller over the fields.

        Returns:
            Each controller's ``ControllerSummary``, by name, in order."""
        return {name: ControllerSummary.of(self.runs(name)) for name in self.controllers}

    def table(self) -> str:
        """The summary as a table.

        Returns:
            Markdown: success, failures and mean actions per controller; then the reality gap, if any."""
        return format_table(self.summary(), self.world)

    def subset(self, keep: Iterable[str] | Callable[[FieldResult], bool]) -> Evaluation:
        """The same evaluation on some of its fields.

        Args:
            keep: field ids, kept in that order (a ``KeyError`` for an id of no field), or a test of each
                ``FieldResult``, kept in field order.

        Returns:
            The evaluation of those fields."""
        if callable(keep):
            return replace(self, fields=tuple(f for f in self.fields if keep(f)))
        by_id = {f.field_id: f for f in self.fields}
        return replace(self, fields=tuple(by_id[i] for i in keep))

    def by_group(self) -> dict[str, Evaluation]:
        """The evaluation of each group of fields: a pattern's fields (``rubble``), a CSV alone.

        Returns:
            Each group's evaluation, by group, in first-seen order."""
        groups: dict[str, list[str]] = {}
        for f in self.fields:
            groups.setdefault(f.source.group, []).append(f.field_id)
        return {name: self.subset(ids) for name, ids in groups.items()}

    def to_json(self) -> JsonObject:
        """The evaluation as a JSON object.

        Returns:
            What ``save`` writes (``planlearn.terrain.evaluation/2``)."""
        out: JsonObject = {
            "format": FORMAT,
            "controllers": list(self.controllers),
            "fields": [f.to_json() for f in self.fields],
            "summary": {name: s.to_json() for name, s in self.summary().items()},
            "world": self.world.to_json(),
        }
        if self.envisage is not None:
            out["envisage"] = dict(self.envisage)
        out["wall_time_s"] = self.wall_time_s
        if self.model is not None:
            out["model"] = self.model
        return out

    @classmethod
    def from_json(cls, obj: Any) -> Evaluation:
        """Read an evaluation from ``to_json``'s object (``load`` reads a file).

        Args:
            obj: the JSON object; another format or a value of the wrong kind is a ``FormatError``.

        Returns:
            The evaluation."""
        obj = expect_format(obj, (FORMAT,))
        controllers = obj["controllers"]
        if not isinstance(controllers, list) or not all(isinstance(c, str) for c in controllers):
            raise FormatError("'controllers' is a list of names")
        if not isinstance(obj["fields"], list):
            raise FormatError("'fields' is a list")
        fields = tuple(FieldResult.from_json(f) for f in obj["fields"])
        ids = [f.field_id for f in fields]
        twice = sorted({i for i in ids if ids.count(i) > 1})
        if twice:
            raise FormatError(f"field {twice[0]!r} is there twice")
        for f in fields:
            missing = [c for c in controllers if c not in f.runs]
            if missing:
                raise FormatError(f"field {f.field_id!r} has no run of {', '.join(missing)}")
        world = obj.get("world", {})
        envisage = obj.get("envisage")
        model = obj.get("model")
        return cls(
            controllers=tuple(controllers),
            fields=fields,
            world=WorldPhysics(**world) if isinstance(world, Mapping) else NOMINAL_WORLD,
            envisage=dict(envisage) if isinstance(envisage, Mapping) else None,
            model=str(model) if model is not None else None,
            wall_time_s=number(obj.get("wall_time_s", 0.0), "wall_time_s"),
        )
