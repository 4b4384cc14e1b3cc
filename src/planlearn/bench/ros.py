"""The envisaging rover over ROS 2 against ``terrain evaluate`` on the same held-out rubble fields.

- **Lockstep**, the simulator's state carried: the run over DDS in two processes must be the evaluated run, decision
  for decision; the ROS path's added latency per decision (the round trip less the controller's own time).
- **Lockstep from the messages alone** (no simulator state): the controller's model starts from what Odometry and
  JointState say, as on a robot; the same outcomes are expected, not the same decisions.
- **Real time** (the simulation at wall-clock rate, each decision's time spent standing): its successes against
  ``terrain evaluate --envisage-deadline-s`` with the same deadline.

Each field's runs are kept in the work directory, so an interrupted section resumes.

``python -m planlearn.bench --only ros``
"""

from __future__ import annotations

from pathlib import Path

from planlearn.io import atomic_write_json, read_json
from planlearn.ros.drive_node import DriveConfig
from planlearn.ros.run import RosRun, latency_summary, run_over_ros
from planlearn.ros.sim_node import sim_config_for
from planlearn.terrain.control.controllers import EnvisageController
from planlearn.terrain.control.envisage import EnvisageConfig
from planlearn.terrain.control.evaluate import evaluate
from planlearn.terrain.control.evaluation import Run
from planlearn.terrain.world.sources import FieldSource, fields

SEED, COUNT = 6000, 20  # held-out rubble seeds: never used to develop the ROS nodes
DEADLINE_S = 0.3  # within the deadman's 0.5 s with room for the frame's age and the round trip
MODES = ("lockstep", "messages", "real-time")


def _ros_run(source: FieldSource, mode: str, deadline_s: float | None) -> RosRun:
    controller = EnvisageController(EnvisageConfig(deadline_s=deadline_s))
    lockstep = mode != "real-time"
    sim = sim_config_for("envisage", source.field_id, lockstep=lockstep, carry_state=mode == "lockstep")
    drive = DriveConfig(stamped=True, lockstep=lockstep, use_sim_state=mode == "lockstep")
    return run_over_ros(source, controller, sim=sim, drive=drive, timeout_s=600)


def _kept(work: Path, source: FieldSource, mode: str) -> tuple[Run, tuple[float, ...]]:
    """A field's run in ``mode``, from the work directory if it was run before."""
    path = work / mode / f"{source.field_id}.json"
    if path.exists():
        obj = read_json(path)
        return Run.from_json(obj["run"]), tuple(float(v) for v in obj["added_latency_ms"])
    result = _ros_run(source, mode, DEADLINE_S if mode == "real-time" else None)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, {"run": result.run.to_json(), "added_latency_ms": list(result.added_latency_ms)})
    return result.run, result.added_latency_ms


def bench_ros(work: Path, workers: int = 2) -> str:
    """The three modes on ``COUNT`` held-out rubble fields (see the module's docstring)."""
    sources = fields(COUNT, seed=SEED, pattern="rubble")
    plain = evaluate(sources, [EnvisageController()], workers=workers)
    timed = evaluate(sources, [EnvisageController(EnvisageConfig(deadline_s=DEADLINE_S))], workers=workers)
    rows: list[str] = []
    latency: list[float] = []
    same = {m: 0 for m in MODES}
    success = {m: 0 for m in MODES}
    for source, ref, ref_timed in zip(sources, plain.fields, timed.fields, strict=True):
        expected, expected_timed = ref.runs["envisage"], ref_timed.runs["envisage"]
        outcomes = []
        for mode in MODES:
            run, added = _kept(work, source, mode)
            base = expected_timed if mode == "real-time" else expected
            same[mode] += run.action_sequence == base.action_sequence
            success[mode] += run.success
            outcomes.append(f"{run.reason} ({run.actions})")
            if mode == "lockstep":
                latency.extend(added)
        rows.append(f"| {source.field_id} | {expected.reason} ({expected.actions}) | {outcomes[0]} | {outcomes[1]} | "
                    f"{expected_timed.reason} ({expected_timed.actions}) | {outcomes[2]} |")  # fmt: skip
    n = len(sources)
    plain_ok = sum(f.runs["envisage"].success for f in plain.fields)
    timed_ok = sum(f.runs["envisage"].success for f in timed.fields)
    table = "\n".join([
        "| field | evaluate | ROS lockstep | ROS lockstep, messages only | evaluate, deadline "
        f"{DEADLINE_S:g} s | ROS real time, deadline {DEADLINE_S:g} s |",
        "|---|---|---|---|---|---|", *rows,
        f"| **crossed** | **{plain_ok}/{n}** | **{success['lockstep']}/{n}** | **{success['messages']}/{n}** | "
        f"**{timed_ok}/{n}** | **{success['real-time']}/{n}** |",
        f"| same decisions as evaluate | — | {same['lockstep']}/{n} | {same['messages']}/{n} | — | "
        f"{same['real-time']}/{n} |",
    ])  # fmt: skip
    median, p95, worst = latency_summary(latency)
    return (
        f"### The envisaging rover over ROS 2\n\n`python -m planlearn.bench --only ros` — rubble seeds {SEED}–"
        f"{SEED + n - 1} (held out), the simulator and the controller in two processes over DDS (Fast DDS, "
        f"this machine), lockstep and real time.\n\n{table}\n\nAdded by the ROS path per lockstep decision "
        f"(serialise, DDS, deserialise, the executors' wake-ups; {len(latency)} decisions): median "
        f"{median:.1f} ms, p95 {p95:.1f} ms, max {worst:.1f} ms.\n"
    )
