"""Property-based hunting (hypothesis) for inputs the gait readers fail on: the action-domain language (random text,
the walking domain mutated token by token, numbers of any size in its numeric slots, deep nesting) and the
experiment file a resumed ``gait experiment`` reads. Each input is read or refused with one InputError — never
another exception. ``PLANLEARN_FUZZ_EXAMPLES=N`` runs longer (tests/fuzzing.py)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.errors import InputError
from planlearn.gait.language.domain import Domain
from planlearn.gait.learning.config import GaitConfig
from planlearn.gait.learning.experiment import finished_attempts
from planlearn.gait.planning.domains import parse_domain

WALKING = Path(__file__).resolve().parents[3] / "src/planlearn/gait/language/domains/walking.domain"
TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=300)
# The walking domain as tokens (words, numbers, punctuation, newlines kept): mutations stay close to real domains.
TOKENS = re.findall(r"\s+|\w+(?:\.\w+)*|[^\w\s]", WALKING.read_text(encoding="utf-8"))
NUMBERS = st.one_of(
    st.integers(-(10**400), 10**400).map(str),
    st.floats(allow_nan=False).map(repr),
    st.sampled_from(["1e999", "-1e999", "1e-999", "0.0000", "00", "1_000", "nan", "inf", "1/0", "0/0", "٣"]),
)
KEYWORDS = ("and", "or", "not", "in", "where", "pre:", "add:", "delete:", "set", "action", "#", "\n", "  ", "\\\n")
WORDS = st.sampled_from((*KEYWORDS, *"()[]{},=<>≤+-*/", "!="))


def read_or_refuse(text: str) -> Domain | None:
    try:
        return parse_domain(text, "fuzz.domain")
    except InputError as exc:
        assert str(exc).startswith("fuzz.domain"), f"the error names the file: {exc}"
        assert "\n" not in str(exc).strip() or "^" in str(exc), f"one located message: {exc!r}"
        return None


@fuzz(200)
@given(TEXT)
def test_random_text_as_a_domain(text: str) -> None:
    read_or_refuse(text)


@fuzz(40)  # a parse of the whole walking domain takes ~0.1 s
@given(st.lists(st.tuples(st.integers(0, len(TOKENS) - 1), st.sampled_from(["delete", "replace", "insert"]),
                          st.one_of(NUMBERS, WORDS, TEXT.map(lambda t: t[:8]))), min_size=1, max_size=4))  # fmt: skip
def test_the_walking_domain_mutated(edits: list[tuple[int, str, str]]) -> None:
    tokens = list(TOKENS)
    for index, kind, token in edits:
        index %= len(tokens)
        if kind == "delete":
            del tokens[index]
        elif kind == "replace":
            tokens[index] = token
        else:
            tokens.insert(index, token)
    read_or_refuse("".join(tokens))


@fuzz(40)
@given(st.data())
def test_any_number_in_a_numeric_slot(data: st.DataObject) -> None:
    slots = [i for i, t in enumerate(TOKENS) if re.fullmatch(r"\d+", t)]
    tokens = list(TOKENS)
    for index in data.draw(st.lists(st.sampled_from(slots), min_size=1, max_size=3)):
        tokens[index] = data.draw(NUMBERS)
    read_or_refuse("".join(tokens))


@pytest.mark.parametrize("depth", [50, 2000, 20000])
def test_deeply_nested_expressions(depth: int) -> None:
    text = WALKING.read_text(encoding="utf-8")
    nested = "(" * depth + "0" + ")" * depth
    read_or_refuse(text.replace("in [0, 20]", f"in [{nested}, 20]", 1))
    read_or_refuse(text + f"\naction Deep() forward\n  pre: {'not ' * depth}Force(Left) > 0\n")


# ---- the experiment file a resume reads (gait.learning.experiment.finished_attempts) -----------------------------
CONFIG = GaitConfig().to_json()
JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=6),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=12,
)
ATTEMPTS = st.lists(
    st.one_of(JSON_VALUES, st.fixed_dictionaries({"seed": st.one_of(st.integers(), JSON_VALUES)}, optional={
        "success": JSON_VALUES, "trials": JSON_VALUES, "distances_m": JSON_VALUES})), max_size=4)  # fmt: skip


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("experiment")


@fuzz(300)
@given(st.one_of(JSON_VALUES, st.fixed_dictionaries({"attempts": ATTEMPTS}, optional={
    "config": st.one_of(st.just(CONFIG), JSON_VALUES), "domain_sha256": JSON_VALUES})))  # fmt: skip
def test_any_json_as_an_experiment_file(scratch: Path, saved: object) -> None:
    path = scratch / "experiment.json"
    path.write_text(json.dumps(saved), encoding="utf-8")
    try:
        done = finished_attempts(path, GaitConfig())
    except InputError as exc:
        assert str(exc).startswith(str(path))
        return
    assert all(isinstance(seed, int) and attempt.seed == seed for seed, attempt in done.items())
