"""CSV field sources: one source per file, however its path is spelled."""

from __future__ import annotations

from pathlib import Path

import pytest

from planlearn.terrain.world.sources import sources_from_files
from planlearn.terrain.world.stepfield import FieldConfig, generate, write_csv


def test_one_file_is_one_source_however_its_path_is_spelled(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write_csv(generate("random", 1, FieldConfig()), tmp_path / "f.csv")
    (tmp_path / "g.csv").symlink_to(tmp_path / "f.csv")
    monkeypatch.chdir(tmp_path)
    sources = sources_from_files(["f.csv", "./f.csv", str(tmp_path / "f.csv"), "g.csv"])
    assert [s.field_id for s in sources] == ["f.csv"]
    assert sources[0].load() == generate("random", 1, FieldConfig())


def test_the_id_of_a_file_outside_the_working_directory_is_its_absolute_path(tmp_path: Path) -> None:
    write_csv(generate("random", 1, FieldConfig()), tmp_path / "f.csv")
    (source,) = sources_from_files([tmp_path / "f.csv"])
    assert Path(source.field_id).is_absolute() and source.field_id.endswith("f.csv")
