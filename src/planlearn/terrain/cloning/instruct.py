"""Training examples (§2.1): the instructor's path on each field replayed, the sensor features at every step
with its action — ``terrain instruct`` — and the same paths re-recorded with other features (``rerecord``).

``instruct(sources, out, ...)`` searches each field (in parallel processes), replays the path, and writes one CSV
row per step: ``field, step, <feature names...>, action``, through the resumable writer of
``planlearn.terrain.cloning.collect``.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planlearn.terrain.cloning.collect import FieldExamples, InstructSummary, collect, read_log
from planlearn.terrain.control.instructor import Instructor, InstructorConfig
from planlearn.terrain.learning.features import FeatureConfig
from planlearn.terrain.learning.sensing import FieldSetup, record
from planlearn.terrain.world.rover import RoverConfig
from planlearn.terrain.world.sources import FieldSource


@dataclass(frozen=True)
class InstructJob:
    setup: FieldSetup
    instructor: InstructorConfig = field(default_factory=InstructorConfig)

    @property
    def field_id(self) -> str:
        return self.setup.field_id


def _noise(field_id: str) -> np.random.Generator:
    """The imager's noise (if any) for a field's recording: seeded by the field, so a re-recording is the same."""
    return np.random.default_rng(zlib.crc32(field_id.encode()))


def run_instruct_job(job: InstructJob) -> FieldExamples:
    """Search one field, replay the path and record its features (a module-level function for the executor)."""
    rover = job.setup.make_rover()
    found = Instructor(job.instructor).search(rover)
    extractor = job.setup.extractor()
    fingerprint = rover.field.fingerprint()
    if not found.found:
        empty = np.empty((0, len(extractor.names)))
        return FieldExamples(job.field_id, found.status, (), empty, found.expanded, found.simulated_steps,
                             found.wall_s, True, fingerprint)  # fmt: skip
    rec = record(rover, found.actions, extractor, rng=_noise(job.field_id))
    return FieldExamples(
        job.field_id, found.status, found.actions, rec.features, found.expanded, found.simulated_steps,
        found.wall_s, rec.outcomes == found.outcomes, fingerprint,
    )  # fmt: skip


def instruct(
    sources: Iterable[FieldSource],
    out: str | Path,
    instructor: InstructorConfig | None = None,
    rover: RoverConfig | None = None,
    features: FeatureConfig | None = None,
    workers: int = 2,
    progress: bool = True,
    max_fields: int | None = None,
) -> InstructSummary:
    """Search each field with the instructor, replay its path sensing before each action, and append the examples.

    Resumable: fields already in ``out`` (its per-field log, ``OUT.fields.jsonl``) are skipped, and a field whose
    terrain changed since is refused.

    Args:
        sources: the fields.
        out: the examples CSV to write or resume.
        instructor: the search's settings; None: the defaults.
        rover: the rover's settings; None: the defaults.
        features: the features recorded; None: the defaults.
        workers: parallel processes.
        progress: show a progress bar.
        max_fields: stop after this many new fields, as an interruption would; None: all of them.

    Returns:
        How many fields were asked for, skipped, run and found, and the rows written.

    Raises:
        InputError: ``out`` was made with other settings (naming the differences).
        OutputLockedError: another process is writing ``out``.
    """
    instructor, rover, features = instructor or InstructorConfig(), rover or RoverConfig(), features or FeatureConfig()
    jobs = [InstructJob(FieldSetup(s, rover, features), instructor) for s in sources]
    settings = {"made_by": "instruct", "instructor": instructor, "rover": rover, "features": features}
    return collect(jobs, run_instruct_job, out, features, workers, progress, max_fields, "instruct", settings=settings)


@dataclass(frozen=True)
class RerecordJob:
    setup: FieldSetup
    actions: tuple[str, ...]

    @property
    def field_id(self) -> str:
        return self.setup.field_id


def run_rerecord_job(job: RerecordJob) -> FieldExamples:
    rover = job.setup.make_rover()
    rec = record(rover, job.actions, job.setup.extractor(), rng=_noise(job.field_id))
    return FieldExamples(job.field_id, "found", job.actions, rec.features, 0, 0, 0.0, rec.outcomes[-1].success,
                         rover.field.fingerprint())  # fmt: skip


def rerecord(
    log: str | Path,
    sources: Iterable[FieldSource],
    out: str | Path,
    features: FeatureConfig,
    rover: RoverConfig | None = None,
    workers: int = 2,
) -> InstructSummary:
    """Replay the paths an earlier ``instruct`` logged and record them with other features, to try feature and region
    changes cheaply (no search: the paths replay bit-exactly).

    Args:
        log: the earlier run's per-field log (``OUT.fields.jsonl``).
        sources: the fields; logged fields not among them are left out.
        out: the new examples CSV.
        features: the features to record.
        rover: the rover's settings (the earlier run's, for an exact replay); None: the defaults.
        workers: parallel processes.

    Returns:
        How many fields were replayed and the rows written.

    Raises:
        InputError: ``out`` was made with other settings.
        OutputLockedError: another process is writing ``out``.
    """
    by_id = {s.field_id: s for s in sources}
    jobs = [
        RerecordJob(FieldSetup(by_id[str(e["field"])], rover or RoverConfig(), features), tuple(e["actions"]))  # type: ignore[arg-type]
        for e in read_log(Path(log)).values()
        if e.get("examples") and str(e["field"]) in by_id
    ]
    settings = {"made_by": "rerecord", "rover": rover or RoverConfig(), "features": features}
    return collect(jobs, run_rerecord_job, out, features, workers, progress=False, settings=settings)
