"""Examples CSVs: a value no feature can take (infinity) is refused with its line and column, as every other problem
is; the missing-value spellings stay missing."""

from __future__ import annotations

from csv import field_size_limit
from pathlib import Path

import numpy as np
import pytest

from planlearn.errors import InputError
from planlearn.terrain.learning.examples import read_example_sets, read_examples

HEAD = "field,step,a,b,action\n"


def csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "examples.csv"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("row", "match"),
    [
        ("f,0,1.0,inf,forward", r"examples\.csv:3:4: b: 'inf' is not a finite number \(a missing value is an empty"),
        ("f,0,-Infinity,1,forward", r"examples\.csv:3:3: a: '-Infinity' is not a finite number"),
        ("f,0,1e999,1,forward", r"examples\.csv:3:3: a: '1e999' is not a finite number"),
        ("f,0,-nan,1,forward", r"examples\.csv:3:3: a: '-nan' is not a finite number"),  # not a missing spelling
        ("f,0,1e308,1,forward", r"examples\.csv:3:3: a: '1e308' is beyond ±1e\+06"),  # finite, but no feature's
    ],
)
def test_non_finite_values_are_refused_with_line_and_column(tmp_path: Path, row: str, match: str) -> None:
    with pytest.raises(InputError, match=match):
        read_examples(csv(tmp_path, HEAD + "f,0,1,2,back\n" + row + "\n"))


def test_missing_spellings_stay_missing(tmp_path: Path) -> None:
    data = read_examples(csv(tmp_path, HEAD + "f,0,,nan,forward\nf,1,NaN,?,back\nf,2, 1.5 ,-2e3,forward\n"))
    assert np.isnan(data.X[:2]).all() and list(data.X[2]) == [1.5, -2000.0]


def test_header_and_csv_problems_are_located(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"examples\.csv:1:4: header has 'a' twice"):
        read_examples(csv(tmp_path, "field,step,a,a,action\nf,0,1,2,forward\n"))
    limit = field_size_limit(1000)  # the module's default is 131072, which importing scipy.io.arff raises
    try:
        with pytest.raises(InputError, match=r"examples\.csv:2: not a readable CSV line: field larger than"):
            read_examples(csv(tmp_path, HEAD + f'f,0,"{"1" * 2000}",2,forward\n'))
    finally:
        field_size_limit(limit)
    (tmp_path / "bin.csv").write_bytes(b"field,step,a\xff\n")
    with pytest.raises(InputError, match=r"bin\.csv: cannot read the examples"):
        read_examples(tmp_path / "bin.csv")


def test_terrain_train_refuses_an_infinite_feature(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from planlearn.cli.main import main

    path = csv(tmp_path, HEAD + "f,0,1,2,forward\nf,1,3,inf,back\n")
    assert main(["terrain", "train", "--data", str(path), "--out", str(tmp_path / "m.json"), "--cv", "0"]) != 0
    assert not (tmp_path / "m.json").exists()
    assert "examples.csv:3:4: b: 'inf' is not a finite number" in capsys.readouterr().err


def test_several_files_are_one_set_in_order_and_other_columns_are_refused(tmp_path: Path) -> None:
    first = csv(tmp_path, HEAD + "f,0,1,2,forward\nf,1,3,4,back\n")
    (tmp_path / "dagger.csv").write_text(HEAD + "d/g,0,5,6,spin-left\n", encoding="utf-8")
    data = read_example_sets([first, tmp_path / "dagger.csv"])
    assert data.fields == ("f", "f", "d/g") and list(data.y) == ["forward", "back", "spin-left"]
    assert data.X[2].tolist() == [5.0, 6.0]
    (tmp_path / "other.csv").write_text("field,step,a,c,action\nf,0,1,2,forward\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"other\.csv:1: its feature columns are not those of .*examples\.csv"):
        read_example_sets([first, tmp_path / "other.csv"])


def test_terrain_train_learns_from_several_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from planlearn.cli.main import main

    first = csv(tmp_path, HEAD + "".join(f"f,{i},{i},0,forward\n" for i in range(6)))
    (tmp_path / "more.csv").write_text(HEAD + "".join(f"g,{i},{-i - 1},0,back\n" for i in range(6)), encoding="utf-8")
    argv = ["terrain", "train", "--data", str(first), str(tmp_path / "more.csv"), "--out", str(tmp_path / "m.json")]
    assert main([*argv, "--cv", "0", "--quiet", "--min-samples-leaf", "1"]) == 0
    assert "12 examples from 2 fields" in capsys.readouterr().out
