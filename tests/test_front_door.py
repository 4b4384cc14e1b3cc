"""The front door: ``import planlearn as pl`` gives a small typed surface, documented, with objects in and typed
results out; a user's controller drives beside the built-ins and gets the same table and JSON."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest

import planlearn as pl


def test_the_surface_is_small_listed_and_loads() -> None:
    assert len(pl.__all__) <= 30 and len(set(pl.__all__)) == len(pl.__all__)
    for name in pl.__all__:
        assert getattr(pl, name) is not None, name
    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text(encoding="utf-8")
    assert f'\nversion = "{pl.__version__}"\n' in pyproject, "one version: pyproject's"


def _public_callables() -> list[tuple[str, object]]:
    out: list[tuple[str, object]] = []
    for name in pl.__all__:
        obj = getattr(pl, name)
        if inspect.isfunction(obj):
            out.append((name, obj))
        elif inspect.isclass(obj):
            out += [(f"{name}.{m}", f) for m, f in vars(obj).items()
                    if not m.startswith("_") and inspect.isfunction(f)]  # fmt: skip
    return out


def test_no_untyped_dict_in_a_public_signature() -> None:
    loose = []
    for name, fn in _public_callables():
        signature = inspect.signature(fn)  # the annotations as written (the modules postpone their evaluation)
        shown = [str(p.annotation) for p in signature.parameters.values()] + [str(signature.return_annotation)]
        loose += [f"{name}: {a}" for a in shown if re.search(r"\b[Dd]ict\[str, Any\]", a)]
    assert not loose, loose


def test_every_public_function_documents_its_arguments_and_result() -> None:
    undocumented = []
    for name, fn in _public_callables():
        if "." in name:
            continue  # methods: their classes say what they are
        doc = inspect.getdoc(fn) or ""
        params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
        if params and "Args:" not in doc:
            undocumented.append(f"{name}: Args")
        if "Returns:" not in doc:
            undocumented.append(f"{name}: Returns")
    assert not undocumented, undocumented


class Cautious(pl.ControllerBase):
    name = "cautious"

    def act(self, rover: pl.Rover) -> str:
        return "back" if rover.attitude().pitch_rad > 0.5 else "forward"


def test_a_users_controller_is_evaluated_beside_a_built_in(tmp_path: Path) -> None:
    fields = pl.fields(2, pattern="random")
    result = pl.evaluate(fields, [Cautious(), pl.AlwaysForward()], workers=1)
    assert isinstance(result, pl.Evaluation) and result.controllers == ("cautious", "always-forward")
    table = result.table()
    assert "| cautious |" in table and "| always-forward |" in table
    saved = result.save(tmp_path / "eval.json")
    again = pl.Evaluation.load(saved)
    assert again.summary() == result.summary() and again.runs("cautious") == result.runs("cautious")
    figures = pl.plot_evaluation(again, saved, max_fields=1)
    assert [p.name for p in figures] == ["eval.summary.png", "eval.random-s0.map.png"]


def test_a_bad_controller_is_refused_at_the_door() -> None:
    with pytest.raises(ValueError, match=r"controllers\[0\]: expected a Controller"):
        pl.evaluate(pl.fields(1), ["tree"], workers=1)  # type: ignore[list-item]
