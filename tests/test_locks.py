"""One writer per output, however its path is spelled; nothing left beside the outputs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from planlearn.io import atomic_write_text, file_identity
from planlearn.locks import OutputLockedError, exclusive, lock_path


def test_a_second_writer_is_refused_and_the_lock_file_goes_with_the_lock(tmp_path: Path) -> None:
    out = tmp_path / "out.csv"
    with exclusive(out) as lock:
        assert lock.exists()
        with pytest.raises(OutputLockedError, match="another planlearn process is writing it"), exclusive(out):
            pass
    assert not lock.exists(), "the lock file is removed with the lock"
    with exclusive(out):  # and it can be taken again
        pass


def test_a_symlinked_output_is_one_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real = tmp_path / "real.json"
    real.write_text("{}\n")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    assert lock_path(link) == lock_path(real)
    with exclusive(real), pytest.raises(OutputLockedError), exclusive(link):
        pass
    atomic_write_text(link, '{"a": 1}\n')
    assert link.is_symlink() and real.read_text() == '{"a": 1}\n', "the target is written, the link kept"
    monkeypatch.chdir(tmp_path)
    spelled = ["real.json", "./real.json", str(real), "link.json", f"{tmp_path}/sub/../real.json"]
    assert {file_identity(p) for p in spelled} == {"real.json"}
    assert file_identity("/etc/hostname") == os.path.realpath("/etc/hostname")  # outside: absolute
