"""TomlTable: every value checked, every mistake one InputError naming the file and the dotted key."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from planlearn.errors import InputError, SourceLocation
from planlearn.toml_table import TomlTable

WHERE = SourceLocation("robot.toml")


def _table(text: str, known: tuple[str, ...] | None = None) -> TomlTable:
    return TomlTable(WHERE, tomllib.loads(text), known)


def _message(read: Callable[[], Any]) -> str:
    with pytest.raises(InputError) as info:
        read()
    assert info.value.location == WHERE
    return str(info.value)


def test_unknown_keys_are_refused_naming_the_first_and_the_known() -> None:
    assert _message(lambda: _table("b = 1\nzz = 2\nc = 3", ("a", "b"))) == (
        "robot.toml: c: unknown key; expected one of a, b"
    )
    assert _table("anything = 1", None).get("anything") == 1  # None: any key


def test_a_missing_key_is_an_error_unless_it_has_a_default() -> None:
    t = _table("a = 1", ("a", "b"))
    assert _message(lambda: t.get("b")) == "robot.toml: b: missing"
    assert _message(lambda: t.number("b")) == "robot.toml: b: missing"
    assert t.number("b", 2.5) == 2.5 and t.text("name", "x") == "x" and t.integer("n", 7) == 7


def test_number_says_what_is_wrong_kind_or_range() -> None:
    t = _table('low = "low"\nflag = true\nbig = 20\nnan = nan\nok = 3')
    assert _message(lambda: t.number("low", lo=0, hi=10)) == "robot.toml: low: expected a number, got 'low'"
    assert _message(lambda: t.number("flag")) == "robot.toml: flag: expected a number, got True"
    assert _message(lambda: t.number("nan")) == "robot.toml: nan: expected a number, got nan"
    assert _message(lambda: t.number("big", lo=0, hi=10)) == "robot.toml: big: expected a number in [0, 10], got 20"
    assert t.number("ok", lo=0, hi=10) == 3.0 and isinstance(t.number("ok"), float)


def test_number_in_names_the_range_for_every_wrong_value() -> None:
    t = _table('low = "low"\nbig = 20\ninf = inf\nok = 0.5')
    for key, got in (("low", "'low'"), ("big", "20"), ("inf", "inf")):
        assert _message(lambda k=key: t.number_in(k, lo=0, hi=math.pi)) == (
            f"robot.toml: {key}: expected a number in [0, 3.14159], got {got}"
        )
    assert t.number_in("ok", lo=0, hi=1) == 0.5


def test_positive_integer_and_boolean() -> None:
    t = _table('zero = 0\nfloat = 3.0\nflag = true\nword = "yes"\nn = 4\nbig = 9')
    assert _message(lambda: t.positive("zero", hi=2)) == "robot.toml: zero: expected a positive number up to 2, got 0.0"
    assert (
        _message(lambda: t.integer("float", None, 0, 5)) == "robot.toml: float: expected an integer in 0 … 5, got 3.0"
    )
    assert _message(lambda: t.integer("flag")) == "robot.toml: flag: expected an integer in 0 … 2147483648, got True"
    assert _message(lambda: t.integer("big", None, 1, 5)) == "robot.toml: big: expected an integer in 1 … 5, got 9"
    assert _message(lambda: t.boolean("word", False)) == "robot.toml: word: expected true or false, got 'yes'"
    assert t.integer("n", None, 1, 5) == 4 and t.boolean("flag", False) is True and t.boolean("none", True) is True


def test_text_must_be_a_non_empty_string() -> None:
    t = _table('empty = ""\nn = 1\nname = "quadruped"')
    assert _message(lambda: t.text("empty")) == "robot.toml: empty: expected a non-empty string, got ''"
    assert _message(lambda: t.text("n")) == "robot.toml: n: expected a non-empty string, got 1"
    assert t.text("name") == "quadruped"


def test_names_are_a_non_empty_list_each_once() -> None:
    t = _table('twice = ["a", "b", "a"]\nempty = []\nmixed = ["a", 1]\nok = ["a", "b"]')
    assert _message(lambda: t.names("twice")) == "robot.toml: twice: 'a' is listed twice"
    assert _message(lambda: t.names("empty")) == "robot.toml: empty: expected a non-empty list of names, got []"
    assert _message(lambda: t.names("mixed")) == "robot.toml: mixed: expected a non-empty list of names, got ['a', 1]"
    assert t.names("ok") == ("a", "b")


def test_a_path_is_relative_to_the_toml_file_and_must_exist(tmp_path: Path) -> None:
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "robot.xml").write_text("<mujoco/>", encoding="utf-8")
    where = SourceLocation(str(tmp_path / "robot.toml"))
    t = TomlTable(where, {"mjcf": "models/robot.xml", "scene": "nowhere.xml"}, None)
    assert t.path("mjcf") == str((tmp_path / "models" / "robot.xml").resolve())
    with pytest.raises(InputError) as info:
        t.path("scene")
    assert str(info.value) == f"{where}: scene: no such file {tmp_path / 'nowhere.xml'}"


def test_nested_tables_name_the_dotted_key() -> None:
    top = _table("[joints.l_knee]\nid = 3\ncolour = 1\n[fall]\n", ("joints", "fall"))
    joints = top.table("joints", None)
    assert _message(lambda: joints.table("l_knee", ("id",))) == (
        "robot.toml: joints.l_knee.colour: unknown key; expected one of id"
    )
    knee = joints.table("l_knee", None)
    assert _message(lambda: knee.integer("id", None, 5, 9)) == (
        "robot.toml: joints.l_knee.id: expected an integer in 5 … 9, got 3"
    )
    assert _message(lambda: top.table("fall", None)) == "robot.toml: fall: expected a non-empty table, got {}"
    assert _message(lambda: top.table("trial", None)) == "robot.toml: trial: missing"


def test_odd_keys_are_quoted_as_toml_writes_them() -> None:
    text = '"odd key" = 1\n[binding."theta(Knee.x, FL)"]\nfl_knee = 2'
    binding = _table(text).table("binding", None)
    pairs = binding.table("theta(Knee.x, FL)", None)
    assert str(pairs.error("fl_knee", "bad")) == 'robot.toml: binding."theta(Knee.x, FL)".fl_knee: bad'
    assert _message(lambda: _table(text, ("binding",))) == (
        'robot.toml: "odd key": unknown key; expected one of binding'
    )
    section = _table(text).section("binding", None).section("theta(Knee.x, FL)", None)
    assert str(section.error("fl_knee", "bad")) == 'robot.toml: binding."theta(Knee.x, FL)".fl_knee: bad'


def test_a_section_may_be_empty_and_unless_required_absent() -> None:
    top = _table("safety = 3\n[bus]\n[control]\nperiod_s = 0.02\nspeed = 1", None)
    absent = top.section("emulator", ("model",))
    assert absent.data == {} and absent.text("model", "first-order") == "first-order"
    assert top.section("bus", ("port",), required=True).data == {}
    assert _message(lambda: top.section("foot_sensors", ("id",), required=True)) == (
        "robot.toml: foot_sensors: missing table"
    )
    assert _message(lambda: top.section("safety", ("torque_limit",))) == "robot.toml: safety: expected a table, got 3"
    assert _message(lambda: top.section("control", ("period_s",))) == (
        "robot.toml: control.speed: unknown key; expected one of period_s"
    )
