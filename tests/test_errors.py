"""Errors a user can act on keep their location and message, also when they cross from a worker process."""

from __future__ import annotations

import pickle
from concurrent.futures import ProcessPoolExecutor

import pytest

from planlearn.errors import InputError, SourceLocation


def _refuse(path: str) -> None:
    raise InputError(SourceLocation(path, 4, 1), "height 1e+18 m is above the 5.0 m limit")


def test_an_input_error_names_its_place() -> None:
    assert str(InputError(SourceLocation("f.csv", 4, 1), "bad")) == "f.csv:4:1: bad"
    assert str(InputError("f.csv", "bad")) == "f.csv: bad"


def test_an_input_error_survives_pickling_and_a_process_pool() -> None:
    error = InputError(SourceLocation("wall.csv", 4, 1), "too tall")
    back = pickle.loads(pickle.dumps(error))
    assert (back.location, back.message, str(back)) == (error.location, error.message, str(error))
    with ProcessPoolExecutor(1) as pool, pytest.raises(InputError, match=r"^wall\.csv:4:1: height 1e\+18"):
        pool.submit(_refuse, "wall.csv").result()  # was BrokenProcessPool: unpickling called __init__ with one argument
