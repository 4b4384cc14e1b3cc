"""DAgger (Ross, Gordon & Bagnell 2011) with the A* instructor as the expert: the remedy NOTES names for the
compounding errors of cloning from the instructor's own paths only.

Each round trains a tree on everything gathered so far, drives it closed loop on fresh fields, and asks the
instructor what to do in states the *tree* reached: from a snapshot of such a state the instructor searches (it
still sees only simulator outcomes), and the first ``path_labels`` actions of its path are replayed from there and
recorded with their sensor features. States are chosen per run: for a failed run, a window around the *onset* of
the failure — the state after the tree's last action that made progress (for a stuck run, where it drove into what
blocked it) — and the rest at random (seeded). The window matters: the states just before a stuck run ends press
against the obstacle with the stuck timer nearly run out, and from there no path exists; around the onset, in
development runs on the cloned tree's failures, the instructor mostly found a way on (backing off, spinning away).
States from which the instructor finds no path within its
budget give no label. The aggregated rows go to one examples CSV, written through the same
resumable writer as ``terrain instruct`` (ids ``dagger<round>/<field>``), so an interrupted run resumes.
"""

from __future__ import annotations

import hashlib
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from planlearn.config import check_knobs, knob
from planlearn.formats import JsonObject, JsonValue
from planlearn.terrain.cloning.collect import FieldExamples, collect
from planlearn.terrain.control.instructor import Instructor, InstructorConfig
from planlearn.terrain.control.policies import TreePolicy, drive_run
from planlearn.terrain.learning.examples import Examples, concat_examples, read_example_sets, read_examples
from planlearn.terrain.learning.features import FeatureConfig
from planlearn.terrain.learning.learners import fit_tree
from planlearn.terrain.learning.sensing import FieldSetup, record
from planlearn.terrain.learning.trees import TreeModel, model_from_json, model_to_json
from planlearn.terrain.world.rover import Pose, RoverConfig, RoverSnapshot
from planlearn.terrain.world.sources import FieldSource


@dataclass(frozen=True)
class DaggerConfig:
    """DAgger's rounds: the tree drives, and the instructor labels states of its runs with the action it would
    take there."""

    rounds: int = knob(2, low=0, high=1000)
    """Rounds: each retrains the tree on everything labelled so far, and the new tree drives the next round."""
    states_per_run: int = knob(6, low=1, high=1000)
    """States of each run the instructor labels: a failure's onset window first, then states at random."""
    before_onset: int = knob(2, low=0, high=1000)
    """States before a failure's onset in its window (where it could still be avoided)."""
    after_onset: int = knob(2, low=0, high=1000)
    """States after a failure's onset in its window (being blocked: what to do then)."""
    success_states: int | None = knob(None, low=0, high=1000)
    """States labelled on a run the tree crossed (None: ``states_per_run``; 0: failures only)."""
    path_labels: int = knob(3, low=1, high=100)
    """Actions of the instructor's path recorded from each labelled state (1: textbook DAgger)."""
    query: InstructorConfig = field(default_factory=lambda: InstructorConfig(budget=150))
    """The labelling search (it knows the whole field)."""
    seed: int = knob(0, low=0, high=2**32 - 1)
    """Seeds the choice of the states labelled at random."""

    def __post_init__(self) -> None:
        check_knobs(self)


@dataclass(frozen=True)
class DaggerJob:
    setup: FieldSetup
    round: int
    model: JsonObject  # JSON form
    config: DaggerConfig = field(default_factory=DaggerConfig)

    @property
    def field_id(self) -> str:
        return f"dagger{self.round}/{self.setup.field_id}"


def failure_onset(progress_times: Sequence[bool]) -> int:
    """Index of the state after the last action that made progress (0 if none did): ``progress_times[i]`` says
    whether the action leading into state ``i`` counted as progress (state 0, the start, counts)."""
    return max(i for i, progressed in enumerate(progress_times) if progressed or i == 0)


def choose_states(
    n: int, k: int, rng: np.random.Generator, onset: int | None = None, before: int = 2, after: int = 2
) -> list[int]:
    """Indices of the states to label: the window ``onset - before … onset + after`` of a failed run (``onset``
    None: the run succeeded, no window), then others at random up to ``k`` in all."""
    if n <= k:
        return list(range(n))
    window = [] if onset is None else list(range(max(0, onset - before), min(n, onset + after + 1)))
    window = sorted(sorted(window, key=lambda i: (abs(i - (onset or 0)), i))[:k])  # k too small: nearest the onset
    rest = [i for i in range(n) if i not in window]
    extra: np.ndarray | list[int] = (
        rng.choice(len(rest), size=k - len(window), replace=False) if k > len(window) else []
    )
    return sorted([*window, *(rest[int(j)] for j in extra)])


def run_dagger_job(job: DaggerJob) -> FieldExamples:
    rover = job.setup.make_rover()
    policy = TreePolicy(model_from_json(job.model), job.setup.features)
    visited: list[RoverSnapshot] = []  # the state before each of the tree's actions
    run = drive_run(rover, policy, on_action=lambda before, _action, _outcome: visited.append(before))
    outcome, states = run.final, (run.start, *run.outcomes)
    # did the action into each state count as progress (the stuck timer restarted)? the start counts
    progressed = [abs(snap.tracker.best_time_s - states[i].time_s) < 1e-9 for i, snap in enumerate(visited)]
    previous: list[Pose | None] = [None, *run.poses[:-2]]  # the tracker's previous pose at each decision
    rng = np.random.default_rng([job.config.seed, job.round, zlib.crc32(job.setup.field_id.encode())])
    instructor = Instructor(job.config.query)
    rows: list[np.ndarray] = []
    actions: list[str] = []
    expanded = steps = 0
    search_s = 0.0
    cfg = job.config
    onset = None if outcome.success else failure_onset(progressed)
    k = cfg.states_per_run if onset is not None or cfg.success_states is None else cfg.success_states
    for i in choose_states(len(visited), k, rng, onset, cfg.before_onset, cfg.after_onset):
        snap = visited[i]
        found = instructor.search(rover, start=snap)
        expanded, steps, search_s = expanded + found.expanded, steps + found.simulated_steps, search_s + found.wall_s
        if not found.found:
            continue
        labels = found.actions[: job.config.path_labels]
        rec = record(rover, labels, policy.extractor, start=snap, previous=previous[i])
        rows.append(rec.features)
        actions.extend(labels)
    width = len(policy.extractor.names)
    features = np.vstack(rows) if rows else np.empty((0, width))
    status = "found" if actions else "none"
    return FieldExamples(job.field_id, status, tuple(actions), features, expanded, steps, search_s, True,
                         rover.field.fingerprint())  # fmt: skip


@dataclass(frozen=True)
class DaggerRound:
    round: int
    examples: int  # rows in the aggregate after the round
    added: int
    model_leaves: int  # the tree that drove this round


def train(data: Examples, learner: str, params: Mapping[str, JsonValue]) -> TreeModel:
    return fit_tree(data.X, data.y, data.feature_names, learner, params)


def dagger(
    base: str | Path | Sequence[str | Path],
    out: str | Path,
    rounds_sources: Sequence[Sequence[FieldSource]],
    learner: str = "sklearn",
    params: Mapping[str, JsonValue] | None = None,
    config: DaggerConfig | None = None,
    rover: RoverConfig | None = None,
    features: FeatureConfig | None = None,
    workers: int = 2,
    progress: bool = True,
) -> tuple[TreeModel, list[DaggerRound]]:
    """DAgger: rounds of train → drive → label, the instructor labelling the states the tree reached.

    Args:
        base: the examples to start from: one CSV, or several taken as one set in order (``terrain instruct``'s and
            an earlier run's ``out``: rounds of another configuration on top of those).
        out: the CSV that collects the labelled rows (appended to; a rerun resumes it).
        rounds_sources: each round's fresh fields.
        learner: a name of the learner registry.
        params: the learner's hyperparameters.
        config: the states labelled per run and the labelling search.
        rover: the rover's configuration.
        features: the features the tree senses.
        workers: parallel processes.
        progress: show a progress bar.

    Returns:
        The tree trained on the base rows plus every round's, and what each round added.
    """
    config, rover, features = config or DaggerConfig(), rover or RoverConfig(), features or FeatureConfig()
    params = params or {}
    bases = [base] if isinstance(base, str | Path) else list(base)
    base_data = read_example_sets(bases)
    # What the labelled rows depend on, besides the fields: later rounds may be added to a file (they build on the
    # earlier ones), so the number of rounds is not among them; the base examples are, by their bytes.
    settings = {
        "made_by": "dagger", "dagger": replace(config, rounds=0), "learner": learner, "params": params,
        "rover": rover, "features": features,
        "base_sha256": hashlib.sha256(b"".join(Path(b).read_bytes() for b in bases)).hexdigest()[:16],
    }  # fmt: skip
    history = []
    for r, sources in enumerate(rounds_sources[: config.rounds], start=1):
        data = _aggregate(base_data, out, before_round=r)  # on a resumed run too: only the earlier rounds' rows
        model = train(data, learner, params)
        jobs = [DaggerJob(FieldSetup(s, rover, features), r, model_to_json(model), config) for s in sources]
        collect(jobs, run_dagger_job, out, features, workers, progress, desc=f"dagger round {r}", settings=settings)
        added = len(_aggregate(base_data, out, before_round=r + 1)) - len(data)
        history.append(DaggerRound(r, len(data) + added, added, model.n_leaves))
    return train(_aggregate(base_data, out, before_round=len(history) + 1), learner, params), history


def _aggregate(base_data: Examples, out: str | Path, before_round: int) -> Examples:
    """The base examples and the rows of DAgger rounds 1 … ``before_round`` − 1 from ``out``."""
    path = Path(out)
    if not path.exists() or len(path.read_text(encoding="utf-8").splitlines()) < 2:
        return base_data
    rows = read_examples(path)
    keep = np.array([_round_of(f) < before_round for f in rows.fields], dtype=bool)
    if not keep.any():
        return base_data
    picked = Examples(rows.X[keep], rows.y[keep], rows.feature_names,
                      tuple(f for f, k in zip(rows.fields, keep, strict=True) if k), rows.steps[keep])  # fmt: skip
    return concat_examples(base_data, picked)


def _round_of(field_id: str) -> int:
    head = field_id.split("/", 1)[0]
    return int(head.removeprefix("dagger")) if head.startswith("dagger") and head[6:].isdigit() else 0
