"""MCAP bags: a recorder on one node hears another node of the same process and writes what ``ros2 bag`` would; the
bag reads back with the values published; a run's statuses replay as its decisions and outcome; bad input is one
clear error. Skipped without the ``planlearn[ros]`` wheels and mcap.

Each test has its own ROS context, and its nodes and topics a random suffix, so that ROS tests running in parallel
(pytest-xdist) on the same domain do not hear each other.
"""

from __future__ import annotations

import importlib
import itertools
import json
import sys
import time
import uuid
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from planlearn.errors import InputError, MissingDependencyError
from planlearn.ros.bag import BagRecorder, Replay, ReplayDecision, _definition, read_bag, replay

WHY = "the ROS 2 wheels and mcap are not installed (pip install 'planlearn[ros]')"
rclpy = pytest.importorskip("rclpy", reason=WHY)
rclpy_context = pytest.importorskip("rclpy.context", reason=WHY)
rclpy_executors = pytest.importorskip("rclpy.executors", reason=WHY)
rclpy_qos = pytest.importorskip("rclpy.qos", reason=WHY)
sensor_msgs = pytest.importorskip("sensor_msgs.msg", reason=WHY)
std_msgs = pytest.importorskip("std_msgs.msg", reason=WHY)
rosgraph_msgs = pytest.importorskip("rosgraph_msgs.msg", reason=WHY)
mcap_reader = pytest.importorskip("mcap.reader", reason=WHY)
mcap_ros2_writer = pytest.importorskip("mcap_ros2.writer", reason=WHY)

POINTS = np.array([[0.5, -1.25, 0.125], [3.0, 0.0, -0.75], [1e-3, 2.5, 10.0]])  # float64, exact in the bag


@pytest.fixture
def context() -> Iterator[Any]:
    """A ROS context of the test's own, shut down after it."""
    ctx = rclpy_context.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def _cloud() -> Any:
    msg = sensor_msgs.PointCloud2()
    msg.header.frame_id, msg.header.stamp.sec, msg.header.stamp.nanosec = "base_link", 12, 250_000_000
    msg.fields = [sensor_msgs.PointField(name=n, offset=8 * i, datatype=sensor_msgs.PointField.FLOAT64, count=1)
                  for i, n in enumerate("xyz")]  # fmt: skip
    msg.height, msg.width, msg.point_step, msg.row_step = 1, len(POINTS), 24, 24 * len(POINTS)
    msg.is_bigendian, msg.is_dense, msg.data = False, True, POINTS.astype("<f8").tobytes()
    return msg


def test_a_recording_reads_back_what_another_node_published(context: Any, tmp_path: Path) -> None:
    suffix = uuid.uuid4().hex[:8]
    recorder_node = rclpy.create_node(f"bag_recorder_{suffix}", context=context)
    talker = rclpy.create_node(f"bag_talker_{suffix}", context=context)
    points, status, clock = f"points_{suffix}", f"planlearn/status_{suffix}", f"clock_{suffix}"
    text, tick = std_msgs.String(data="hello from the drive"), rosgraph_msgs.Clock()
    tick.clock.sec, tick.clock.nanosec = 7, 5
    published = [  # reliable publishers and a best-effort one: the recorder's best-effort subscriptions hear both
        (talker.create_publisher(sensor_msgs.PointCloud2, points, 10), _cloud()),
        (talker.create_publisher(std_msgs.String, status, 10), text),
        (talker.create_publisher(rosgraph_msgs.Clock, clock, rclpy_qos.qos_profile_sensor_data), tick),
    ]
    executor = rclpy_executors.SingleThreadedExecutor(context=context)
    executor.add_node(recorder_node)
    executor.add_node(talker)
    path = tmp_path / "run.mcap"
    topics = [(points, "sensor_msgs/msg/PointCloud2"), (status, "std_msgs/msg/String"),
              (clock, "rosgraph_msgs/msg/Clock")]  # fmt: skip
    with BagRecorder(recorder_node, path, topics) as recorder:
        deadline = time.monotonic() + 30  # discovery takes a moment; a generous bound, not a timing check
        while min(recorder.counts().values()) == 0 and time.monotonic() < deadline:
            for publisher, msg in published:
                publisher.publish(msg)
            executor.spin_once(timeout_sec=0.05)
    recorder.close()  # again: nothing happens
    counts = recorder.counts()
    executor.shutdown()
    assert set(counts) == {f"/{points}", f"/{status}", f"/{clock}"}  # resolved, as ros2 bag records them
    assert min(counts.values()) >= 1, counts

    messages = list(read_bag(path))
    assert Counter(m.topic for m in messages) == counts
    assert all(a.log_time_ns <= b.log_time_ns for a, b in itertools.pairwise(messages))
    first = {m.topic: m for m in reversed(messages)}
    cloud = first[f"/{points}"]
    assert cloud.type_name == "sensor_msgs/msg/PointCloud2"
    header = cloud.message.header
    assert (header.frame_id, header.stamp.sec, header.stamp.nanosec) == ("base_link", 12, 250_000_000)
    assert [(f.name, f.offset, f.datatype, f.count) for f in cloud.message.fields] == [
        (n, 8 * i, sensor_msgs.PointField.FLOAT64, 1) for i, n in enumerate("xyz")
    ]
    assert (cloud.message.width, cloud.message.point_step, cloud.message.is_dense) == (3, 24, True)
    np.testing.assert_array_equal(np.frombuffer(bytes(cloud.message.data), "<f8").reshape(-1, 3), POINTS)
    assert first[f"/{status}"].message.data == "hello from the drive"
    assert (first[f"/{clock}"].message.clock.sec, first[f"/{clock}"].message.clock.nanosec) == (7, 5)

    with path.open("rb") as f:  # what Foxglove and ros2 bag look for
        reader = mcap_reader.make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
    schemas = {s.name: s for s in summary.schemas.values()}
    assert {s.encoding for s in schemas.values()} == {"ros2msg"}
    cloud_schema = schemas["sensor_msgs/msg/PointCloud2"].data.decode()
    for dependency in ("std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/PointField"):
        assert cloud_schema.count(f"{'=' * 80}\nMSG: {dependency}\n") == 1, dependency
    assert replay(path).topics == counts and replay(path).outcome is None
    assert {m.message for m in read_bag(path, decode=lambda topic: False)} == {None}


@pytest.mark.parametrize("type_name", [
    "sensor_msgs/msg/PointCloud2", "nav_msgs/msg/Odometry", "sensor_msgs/msg/Imu", "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped", "std_msgs/msg/Bool", "std_msgs/msg/String",
    "std_msgs/msg/Float64MultiArray", "rosgraph_msgs/msg/Clock",
])  # fmt: skip
def test_every_type_a_run_records_has_a_schema_mcap_ros2_decodes(type_name: str) -> None:
    """The rover's topics' types (planlearn.ros.topics): the schema built from the .msg files decodes rclpy's CDR."""
    pkg, _, name = type_name.partition("/msg/")
    cls = getattr(pytest.importorskip(f"{pkg}.msg", reason=WHY), name)
    serialization = importlib.import_module("rclpy.serialization")
    records, decoder = importlib.import_module("mcap.records"), importlib.import_module("mcap_ros2.decoder")
    schema = records.Schema(id=1, name=type_name, encoding="ros2msg", data=_definition(type_name).encode())
    decoded = decoder.DecoderFactory().decoder_for("cdr", schema)(serialization.serialize_message(cls()))
    assert sorted(cls.get_fields_and_field_types()) == sorted(decoded.__slots__)


def _drive(decision: int, action: str | None, from_s: float | None, ms: float | None, stopped: str | None) -> str:
    return json.dumps({"node": "drive", "controller": "envisage", "stamp_s": 10.0 + decision, "decision": decision,
                       "action": action, "decided_from_s": from_s, "decision_ms": ms, "map_known_share": 0.42,
                       "stopped": stopped, "outcome": "running"})  # fmt: skip


def _sim(actions: int, outcome: str, progress: float, detail: str = "") -> str:
    return json.dumps({"node": "sim", "field_id": "rubble-s3", "stamp_s": float(actions), "actions": actions,
                       "action": "forward", "outcome": outcome, "detail": detail, "pose": [0.4, 0.01, 0.02],
                       "progress_m": progress})  # fmt: skip


def _status_bag(path: Path, messages: list[tuple[str, str]]) -> Path:
    """A bag of std_msgs/String messages, written by mcap_ros2 as another recorder would."""
    with path.open("wb") as f, mcap_ros2_writer.Writer(f) as writer:
        schema = writer.register_msgdef("std_msgs/msg/String", "string data\n")
        for i, (topic, data) in enumerate(messages):
            writer.write_message(topic, schema, {"data": data}, log_time=1_000_000 * (i + 1))
    return path


@pytest.mark.parametrize("namespace", ["", "/rover1"])
def test_a_run_replays_as_its_decisions_and_outcome(tmp_path: Path, namespace: str) -> None:
    drive, sim = f"{namespace}/planlearn/status", f"{namespace}/planlearn/sim/status"
    path = _status_bag(tmp_path / "run.mcap", [
        (drive, _drive(0, None, None, None, "points is 0.61 s old (limit 0.5 s)")),  # before the first decision
        (drive, _drive(1, "forward", 10.0, 310.5, None)),
        (drive, _drive(1, "forward", 10.0, 310.5, None)),  # republished
        (sim, _sim(1, "running", 1.1)),
        (drive, _drive(2, "spin-left", 11.5, 295.25, None)),
        (drive, _drive(2, None, None, None, "e-stop")),  # only the stop reason changed
        (drive, _drive(2, None, None, None, None)),  # and cleared: the row keeps the reason it stopped for
        (sim, _sim(2, "success", 2.87)),
        ("/odom", "not a status"),
    ])  # fmt: skip
    run = replay(path)
    assert run.decisions == (
        ReplayDecision(0, None, 10.0, None, "points is 0.61 s old (limit 0.5 s)"),
        ReplayDecision(1, "forward", 10.0, 310.5, None),
        ReplayDecision(2, "spin-left", 11.5, 295.25, "e-stop"),
    )
    assert (run.outcome, run.detail, run.actions, run.progress_m) == ("success", "", 2, 2.87)
    assert (run.controller, run.field_id, run.skipped) == ("envisage", "rubble-s3", 0)
    assert run.topics == {drive: 6, sim: 2, "/odom": 1}
    table = run.table()
    assert "outcome: success after 2 actions, 2.87 m (field rubble-s3)" in table.splitlines()
    rows = [line.split() for line in table.splitlines() if line.strip()[:1].isdigit()]
    assert [row[:3] for row in rows] == [["0", "10.00", "-"], ["1", "10.00", "forward"], ["2", "11.50", "spin-left"]]
    assert rows[1][3:] == ["310.5", "-"] and rows[2][3:] == ["295.2", "e-stop"]


def test_malformed_statuses_are_skipped_and_counted(tmp_path: Path) -> None:
    path = _status_bag(tmp_path / "run.mcap", [
        ("/planlearn/status", "{not json"),
        ("/planlearn/status", "[1, 2]"),
        ("/planlearn/status", json.dumps({"decision": "three", "decided_from_s": 1.0})),
        ("/planlearn/status", _drive(1, "forward", 1.0, 200.0, None)),
        ("/planlearn/sim/status", json.dumps({"actions": 1})),  # no outcome
        ("/planlearn/sim/status", _sim(1, "stuck", 0.4, "wheels spinning")),
        ("/planlearn/sim/status", ""),
    ])  # fmt: skip
    run = replay(path)
    assert run.skipped == 5
    assert [d.decision for d in run.decisions] == [1]
    assert (run.outcome, run.detail) == ("stuck", "wheels spinning")  # the last good status
    assert "outcome: stuck after 1 action, 0.40 m (field rubble-s3): wheels spinning" in run.table()
    assert "skipped: 5" in run.table()


def test_a_bag_without_statuses_replays_as_nothing(tmp_path: Path) -> None:
    run = replay(_status_bag(tmp_path / "other.mcap", [("/chatter", "hi")]))
    assert run == Replay(topics={"/chatter": 1})
    assert "no decisions" in run.table() and "outcome: none" in run.table()


def test_a_missing_a_foreign_or_a_cut_file_is_one_error_naming_it(tmp_path: Path) -> None:
    missing = tmp_path / "missing.mcap"
    with pytest.raises(InputError, match=r"missing\.mcap: no such file"):
        read_bag(missing)  # at once, before the first message is asked for
    with pytest.raises(InputError, match=r"missing\.mcap"):
        replay(missing)
    with pytest.raises(InputError, match="not a file"):
        read_bag(tmp_path)
    foreign = tmp_path / "notes.mcap"
    foreign.write_text("not a bag\n")
    with pytest.raises(InputError, match=r"notes\.mcap: not an MCAP file"):
        read_bag(foreign)
    whole = _status_bag(tmp_path / "whole.mcap", [("/chatter", "x" * 200)] * 20).read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole[: len(whole) // 2])
    with pytest.raises(InputError, match=r"cut\.mcap: cut short or damaged") as caught:
        list(read_bag(cut))
    assert "\n" not in str(caught.value)


def test_bad_types_and_directories_are_refused_before_a_file_is_made(context: Any, tmp_path: Path) -> None:
    node = rclpy.create_node(f"bag_refuser_{uuid.uuid4().hex[:8]}", context=context)
    path = tmp_path / "run.mcap"
    for bad in ("sensor_msgs/PointCloud2", "PointCloud2", "sensor_msgs/msg/pointcloud2", "nosuch_msgs/msg/Thing",
                "sensor_msgs/msg/NoSuchType"):  # fmt: skip
        with pytest.raises(InputError, match=f"topic 'points'.*{bad}"):
            BagRecorder(node, path, [("chatter", "std_msgs/msg/String"), ("points", bad)])
    with pytest.raises(InputError, match=r"no directory .*absent"):
        BagRecorder(node, tmp_path / "absent" / "run.mcap", [("chatter", "std_msgs/msg/String")])
    assert not path.exists() and not list(node.subscriptions)


def test_without_the_packages_the_error_says_what_to_install(
    context: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    node = rclpy.create_node(f"bag_bare_{uuid.uuid4().hex[:8]}", context=context)
    path = _status_bag(tmp_path / "run.mcap", [("/chatter", "hi")])
    monkeypatch.setitem(sys.modules, "mcap.writer", None)  # None in sys.modules fails the import, as absence does
    monkeypatch.setitem(sys.modules, "mcap_ros2.decoder", None)
    message = "ROS 2 bags need the ROS wheels and mcap: pip install 'planlearn[ros]'"
    for call in (lambda: BagRecorder(node, tmp_path / "x.mcap", [("chatter", "std_msgs/msg/String")]),
                 lambda: read_bag(path), lambda: replay(path)):  # fmt: skip
        with pytest.raises(MissingDependencyError) as caught:
            call()
        assert str(caught.value) == message
