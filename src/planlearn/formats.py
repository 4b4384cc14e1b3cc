"""What every result file shares: JSON types, and saving and loading a typed result.

Each file format planlearn writes has one owner: the module that defines its result class, whose ``FORMAT`` names
the format and its version (``planlearn.terrain.evaluation/2``). A result class is a frozen dataclass with
``to_json``/``from_json``; :class:`SavedJson` adds ``save``/``load`` on top, so every result is written atomically
and read back with errors that name the file and what was expected.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from planlearn.errors import InputError, PlanlearnError, SourceLocation
from planlearn.io import JsonObject, JsonValue, atomic_write_json, read_json

__all__ = ["FormatError", "JsonObject", "JsonValue", "SavedJson", "expect_format"]

S = TypeVar("S", bound="SavedJson")


class FormatError(ValueError):
    """A JSON value is not what its format expects; the message says what was expected and where."""


class SavedJson(ABC):
    """A result that is saved as one JSON file: ``to_json``/``from_json``, ``save``/``load``.

    ``from_json`` raises :class:`FormatError` (or ``KeyError``/``TypeError``/``ValueError`` from the values) for an
    object of the wrong shape; :meth:`load` turns any of them into one :class:`~planlearn.errors.InputError` naming
    the file. ``KIND`` says what the file holds ("an evaluation"), for that error.
    """

    KIND: ClassVar[str] = "a planlearn result"

    @abstractmethod
    def to_json(self) -> JsonObject:
        """The result as a JSON object (what :meth:`save` writes)."""

    @classmethod
    @abstractmethod
    def from_json(cls: type[S], obj: Any) -> S:
        """The result a :meth:`to_json` object (or a file of an earlier version of the format) holds."""

    def save(self, path: str | Path) -> Path:
        """Write the result to ``path`` as JSON, atomically (the old file or the new one, never half of one).

        Args:
            path: the file to write; its folder is made if missing.

        Returns:
            The path written.
        """
        atomic_write_json(path, self.to_json())
        return Path(path)

    @classmethod
    def load(cls: type[S], path: str | Path) -> S:
        """Read a result that ``save`` (or the command line's ``--json``) wrote.

        Args:
            path: the JSON file.

        Returns:
            The result.

        Raises:
            InputError: the file cannot be read, is not JSON, or does not hold this kind of result.
        """
        obj = read_json(path, allow_nan=True)
        try:
            return cls.from_json(obj)
        except PlanlearnError:
            raise
        except (FormatError, KeyError, TypeError, ValueError, AttributeError) as exc:
            what = f"missing key {exc}" if isinstance(exc, KeyError) else str(exc)
            raise InputError(SourceLocation(str(path)), f"is not {cls.KIND} file ({what})") from None


def expect_format(obj: Any, formats: Sequence[str]) -> Mapping[str, Any]:
    """``obj`` as a mapping whose ``"format"`` is one of ``formats``; a :class:`FormatError` otherwise."""
    if not isinstance(obj, Mapping):
        raise FormatError(f"expected a JSON object, got {type(obj).__name__}")
    if obj.get("format") not in formats:
        raise FormatError(f'expected "format": {" or ".join(repr(f) for f in formats)}, got {obj.get("format")!r}')
    return obj
