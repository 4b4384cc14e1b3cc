"""Recorded settings: a resume under other settings names them; a setting added since, at its default, is none."""

from dataclasses import dataclass, field

from planlearn.records import default_settings, differences, listed, plain


@dataclass(frozen=True)
class _Inner:
    budget: int = 400
    lazy: bool = False  # "added after the file was written" in the tests below


@dataclass(frozen=True)
class _Outer:
    inner: _Inner = field(default_factory=_Inner)
    weight: float = 2.0


@dataclass(frozen=True)
class _NoDefault:
    name: str


def test_settings_as_dataclasses_are_recorded_as_their_fields() -> None:
    assert plain({"run": _Outer(), "pair": (1, 2)}) == {"run": {"inner": {"budget": 400, "lazy": False},
                                                                 "weight": 2.0}, "pair": [1, 2]}  # fmt: skip
    assert default_settings({"run": _Outer(_Inner(budget=9)), "n": 3, "named": _NoDefault("x")}) == {
        "run": {"inner": {"budget": 400, "lazy": False}, "weight": 2.0}}  # fmt: skip


def test_a_changed_setting_is_named_with_both_values() -> None:
    recorded = plain({"run": _Outer()})
    assert differences(recorded, {"run": _Outer()}) == []
    assert differences(recorded, {"run": _Outer(_Inner(budget=100))}) == ["run.inner.budget: 400 in the file, 100 now"]


def test_a_setting_added_since_counts_only_away_from_its_default() -> None:
    old_file = {"run": {"inner": {"budget": 400}, "weight": 2.0}}  # written before _Inner had ``lazy``
    assert differences(old_file, {"run": _Outer()}) == []
    assert differences(old_file, {"run": _Outer(_Inner(lazy=True))}) == [
        "run.inner.lazy: (not recorded) in the file, True now"
    ]
    # a plain value's default is unknown: missing from the file, it is a difference
    assert differences({}, {"n": 3}) == ["n: (not recorded) in the file, 3 now"]
    assert differences({}, {"n": 3}, defaults={"n": 3}) == []
    # a setting the file has and this run lacks is always one
    assert differences({"run": {"gone": 1}}, {"run": {}}) == ["run.gone: 1 in the file, (not recorded) now"]


def test_listed_keeps_one_line_short() -> None:
    diffs = [f"k{i}: 0 in the file, 1 now" for i in range(8)]
    assert listed(diffs).endswith("; and 2 more") and listed(diffs).count(";") == 6
