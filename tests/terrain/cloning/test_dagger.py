"""DAgger: the tree drives, the instructor labels the states it reached; rounds aggregate through the resumable CSV."""

import numpy as np
import pytest

from planlearn.terrain.cloning.dagger import (
    DaggerConfig,
    DaggerJob,
    choose_states,
    dagger,
    failure_onset,
    run_dagger_job,
)
from planlearn.terrain.cloning.instruct import instruct
from planlearn.terrain.control.instructor import InstructorConfig
from planlearn.terrain.learning.examples import read_examples
from planlearn.terrain.learning.features import feature_names
from planlearn.terrain.learning.sensing import FieldSetup
from planlearn.terrain.learning.trees import model_to_json, tree_from_nodes
from planlearn.terrain.world.sources import sources_from_files

FAST = InstructorConfig(budget=40)


def test_choose_states() -> None:
    rng = np.random.default_rng(0)
    assert choose_states(4, 6, rng) == [0, 1, 2, 3]
    picked = choose_states(20, 6, rng)
    assert len(picked) == len(set(picked)) == 6, "a successful run: states at random"
    picked = choose_states(20, 6, rng, onset=10, before=2, after=2)
    assert len(picked) == 6 and set(range(8, 13)) <= set(picked), "a failed run: the onset window, then one more"
    assert choose_states(20, 6, rng, onset=19, before=2, after=2)[-3:] == [17, 18, 19], "the window is clipped"
    assert choose_states(20, 3, rng, onset=10, before=2, after=2) == [9, 10, 11], "k keeps the states nearest the onset"


def test_failure_onset_is_after_the_last_progress() -> None:
    assert failure_onset([True, True, True, False, False, False]) == 2
    assert failure_onset([True, True, True]) == 2, "progress to the end: a flip or side exit in the last action"
    assert failure_onset([True, False, False]) == 0


@pytest.mark.slow
def test_dagger_rounds_label_the_trees_states(tmp_path, toy_fields) -> None:
    fields = toy_fields(tmp_path, 4)
    base = tmp_path / "examples.csv"
    instruct(sources_from_files(fields[:2]), base, FAST, workers=1, progress=False)
    config = DaggerConfig(rounds=1, states_per_run=3, path_labels=2, query=FAST)
    out = tmp_path / "dagger.csv"
    model, history = dagger(base, out, [sources_from_files(fields[2:])], config=config, workers=1, progress=False)
    labelled = read_examples(out)
    assert history[0].added == len(labelled) > 0
    assert {f.split("/")[0] for f in labelled.fields} == {"dagger1"}
    assert model.n_leaves >= 1
    again, _ = dagger(base, out, [sources_from_files(fields[2:])], config=config, workers=1, progress=False)
    assert len(read_examples(out)) == len(labelled), "a rerun resumes: nothing labelled twice"
    assert again.n_leaves == model.n_leaves, "retrained on the same rows"
    job = DaggerJob(FieldSetup(sources_from_files(fields[3:])[0]), 1, model_to_json(model), config)
    result = run_dagger_job(job)
    assert result.field_id.startswith("dagger1/") and result.features.shape[0] == len(result.actions)
    # rounds of another configuration on top of the first file and these rounds' rows, taken as one set
    later = tmp_path / "later.csv"
    failing = DaggerConfig(rounds=1, states_per_run=3, path_labels=2, query=FAST, success_states=0)
    _, (round_,) = dagger([base, out], later, [sources_from_files(fields[:2])], config=failing, workers=1,
                          progress=False)  # fmt: skip
    before = len(read_examples(base)) + len(labelled)
    assert round_.examples == before + round_.added and round_.examples - round_.added > len(read_examples(base))


def test_a_crossing_run_labels_success_states_only(tmp_path, toy_fields) -> None:
    """``success_states`` bounds the queries on a run the tree finished; ``None`` keeps ``states_per_run``."""
    source = sources_from_files(toy_fields(tmp_path, 1))[0]
    forward = tree_from_nodes([{"feature": -1, "dist": [1.0]}], feature_names(), ["forward"], "sklearn", "float32")

    def labelled(success_states: int | None) -> int:
        config = DaggerConfig(states_per_run=2, success_states=success_states, path_labels=1, query=FAST)
        return len(run_dagger_job(DaggerJob(FieldSetup(source), 1, model_to_json(forward), config)).actions)

    assert labelled(None) == 2, "always-forward crosses the toy field: states_per_run states labelled"
    assert labelled(1) == 1
    assert labelled(0) == 0, "nothing asked of the instructor where the tree crossed"
