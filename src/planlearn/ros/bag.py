"""MCAP bags of a planlearn ROS run: record topics, read them back, replay a run's decisions and outcome.

The files are what ``ros2 bag record`` writes (MCAP, ``ros2`` profile, ``ros2msg`` schemas, CDR as received), read by
Foxglove, ``ros2 bag`` and, with no ROS, ``mcap_ros2``. The extra's packages are imported on use, as in ``messages``."""

from __future__ import annotations

import importlib
import json
import re
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from types import ModuleType, TracebackType
from typing import TYPE_CHECKING, Any

from planlearn.errors import InputError, MissingDependencyError

if TYPE_CHECKING:
    from rclpy.node import Node

_TYPE = re.compile(r"([A-Za-z][A-Za-z0-9_]*)/msg/([A-Z][A-Za-z0-9]*)")
# a .msg field of a message type, pkg/Type or (same package) Type: primitives, constants' too, are lower case
_NESTED = re.compile(r"^\s*(?:([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?)?([A-Z][A-Za-z0-9]*)(?=[\s\[])", re.MULTILINE)
_STATUS = re.compile(r"(?:.*/)?planlearn/(sim/)?status")  # the drive's or the simulator's JSON, in any namespace


def _module(name: str) -> ModuleType:
    """The module ``name`` (``"mcap.writer"``), or the error that says to install the extra."""
    try:
        return importlib.import_module(name)
    except ImportError:
        raise MissingDependencyError("ROS 2 bags need the ROS wheels and mcap: pip install 'planlearn[ros]'") from None


def _message_class(type_name: str, where: str) -> Any:
    """The Python class of ``pkg/msg/Type``, or an InputError naming ``where`` (a topic) and the type."""
    if (match := _TYPE.fullmatch(type_name)) is None:
        raise InputError(where, f"message type {type_name!r} is not of the form pkg/msg/Type (std_msgs/msg/String)")
    try:
        return getattr(importlib.import_module(f"{match[1]}.msg"), match[2])
    except (ImportError, AttributeError):
        raise InputError(where, f"message type {type_name!r}: {match[1]}.msg.{match[2]} cannot be imported") from None


def _definition(type_name: str) -> str:
    """The ``ros2msg`` schema of a checked ``pkg/msg/Type`` as rosbag2 writes it: its .msg text, then each type it
    depends on (breadth first, once each) after a line of 80 ``=`` and ``MSG: pkg/Type``."""
    pkg, _, name = type_name.partition("/msg/")
    queue, parts = [(pkg, name)], list[str]()
    for pkg, name in queue:  # grows as dependencies are found, each once
        # the .msg rosbag2 reads: share/ of the prefix the Python package is in (ROS's, colcon's, the wheels' venv)
        prefixes = Path(importlib.import_module(pkg).__file__ or ".").resolve().parents
        files = [f for prefix in prefixes if (f := prefix / "share" / pkg / "msg" / f"{name}.msg").is_file()]
        if not files:
            raise InputError(f"message type {pkg}/msg/{name}", f"no share/{pkg}/msg/{name}.msg by its Python package")
        text = files[0].read_text(encoding="utf-8").rstrip("\n") + "\n"
        parts.append(f"{'=' * 80}\nMSG: {pkg}/{name}\n{text}" if parts else text)
        for dep_pkg, dep_name in _NESTED.findall(text):
            if (dep := (dep_pkg or pkg, dep_name)) not in queue:
                queue.append(dep)
    return "".join(parts)


class BagRecorder:
    """Records topics to an MCAP bag through a node's raw subscriptions (no deserialising) until closed.

    Subscriptions are best effort (hearing reliable and best-effort publishers alike), keep last ``depth``, volatile.
    ``log_time`` is when a message arrived (wall time), ``publish_time`` when it was sent, both ns. Topics are
    recorded and counted by resolved name (``/points``), as by ``ros2 bag``, so a bag plays back where the run
    published. The file fills a chunk (1 MiB) at a time and is complete after :meth:`close`.

    Args:
        node: the node that subscribes; the caller spins it.
        path: the ``.mcap`` file to write (replaced if it exists); its directory must exist.
        topics: ``(topic, type)`` pairs, the type ``pkg/msg/Type``: ``("points", "sensor_msgs/msg/PointCloud2")``.
        depth: each subscription's queue: a burst the executor is slow to drain is kept, not dropped.
        qos: the QoS profile to subscribe to a topic with, by its resolved name (None: best effort, keep last
            ``depth``, volatile); a run's own recorder asks its reliable topics reliably and its latched statuses
            with their history, so that it loses nothing.

    Raises:
        InputError: no such directory, or a type malformed, not importable or without its .msg file.
        MissingDependencyError: the ROS wheels or mcap are not installed.
    """

    def __init__(self, node: Node, path: str | Path, topics: Sequence[tuple[str, str]], depth: int = 50,
                 qos: Any = None) -> None:  # fmt: skip
        rclpy_qos, mcap_writer = _module("rclpy.qos"), _module("mcap.writer")
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise InputError(self.path, f"cannot write a bag there: no directory {self.path.parent}")
        resolved = [(node.resolve_topic_name(t), kind, _message_class(kind, f"topic {t!r}")) for t, kind in topics]
        definitions = {kind: _definition(kind) for _, kind, _ in resolved}  # all found before the file is made
        self._node, self._lock, self._closed = node, threading.Lock(), False  # lock: an executor's thread records
        self._counts = {name: 0 for name, _, _ in resolved}
        self._stream = self.path.open("wb")
        self._writer = mcap_writer.Writer(self._stream, compression=mcap_writer.CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="planlearn")
        schemas = {t: self._writer.register_schema(t, "ros2msg", text.encode()) for t, text in definitions.items()}
        best_effort = rclpy_qos.QoSProfile(depth=depth, reliability=rclpy_qos.ReliabilityPolicy.BEST_EFFORT)
        self._subscriptions: list[Any] = []
        try:
            for name, kind, cls in resolved:
                # two parameters left, so rclpy passes the MessageInfo too, with the publisher's time
                receive = partial(self._record, name, self._writer.register_channel(name, "cdr", schemas[kind]))
                profile = best_effort if qos is None else qos(name)
                self._subscriptions.append(node.create_subscription(cls, name, receive, profile, raw=True))
        except BaseException:
            self.close()
            raise

    def _record(self, topic: str, channel: int, data: bytes, info: Mapping[str, Any]) -> None:
        log_time = time.time_ns()
        with self._lock:
            if self._closed:  # taken by the executor before close()
                return
            publish_time = int(info.get("source_timestamp") or log_time)  # sequence: MCAP's is a uint32
            self._writer.add_message(channel, log_time, bytes(data), publish_time, self._counts[topic] % 2**32)
            self._counts[topic] += 1

    def counts(self) -> dict[str, int]:
        """Messages recorded so far per topic.

        Returns:
            A copy of the counts, by resolved name (``/points``), topics with none included.
        """
        with self._lock:
            return dict(self._counts)

    def close(self) -> None:
        """Stops the subscriptions and finishes the file (its summary and footer); closing again does nothing."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._writer.finish()  # the file first: it is what matters, whatever the node's state
            self._stream.close()
            for subscription in self._subscriptions:
                self._node.destroy_subscription(subscription)  # a no-op once the node is destroyed

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


@dataclass(frozen=True)
class BagMessage:
    """One message of a bag, its ``topic``, when it was recorded (ns since the epoch), its type and its fields."""

    topic: str
    log_time_ns: int
    type_name: str
    message: Any


def read_bag(path: str | Path, decode: Callable[[str], bool] = lambda topic: True) -> Iterator[BagMessage]:
    """The messages of an MCAP bag in log-time order, decoded from its ``ros2msg`` schemas (no ROS needed).

    Args:
        path: the ``.mcap`` file.
        decode: which topics to decode; the others' messages, like those not CDR with a ``ros2msg`` schema, are None.

    Returns:
        The messages, read as they are iterated.

    Raises:
        InputError: no such file or not an MCAP file (at once), a damaged one (while iterating).
        MissingDependencyError: mcap or mcap-ros2-support is not installed.
    """
    reader, ros2 = _module("mcap.reader"), _module("mcap_ros2.decoder")
    if not Path(path).is_file():  # a rosbag2 directory: the .mcap in it is the bag
        raise InputError(path, "no such file" if not Path(path).exists() else "not a file: name the .mcap bag itself")
    with Path(path).open("rb") as start:
        if start.read(8) != b"\x89MCAP0\r\n":  # MCAP's magic
            raise InputError(path, "not an MCAP file (it does not start with MCAP's magic bytes)")

    def messages() -> Iterator[BagMessage]:
        factory = ros2.DecoderFactory()
        with Path(path).open("rb") as stream:
            try:
                for schema, channel, message in reader.make_reader(stream).iter_messages():
                    decoder = factory.decoder_for(channel.message_encoding, schema) if decode(channel.topic) else None
                    decoded = decoder(message.data) if decoder else None
                    yield BagMessage(channel.topic, message.log_time, schema.name if schema else "", decoded)
            except Exception as e:  # a cut or damaged file: mcap's, zstd's, struct's, the schema parser's errors
                raise InputError(path, f"cut short or damaged: {e or type(e).__name__}") from None

    return messages()


@dataclass(frozen=True)
class ReplayDecision:
    """A drive node's decision: its number, ``action`` (None if only a stop was reported), ``decided_from_s`` (its
    data's time), ``decision_ms`` and ``stopped``, the last stop reason reported while it was the latest, or None."""

    decision: int
    action: str | None
    decided_from_s: float
    decision_ms: float | None
    stopped: str | None


@dataclass(frozen=True)
class Replay:
    """A run as its bag tells it: the drive's decisions (by number, once each however often republished) and
    ``controller``; the simulator's last ``outcome`` (None without its statuses), ``detail``, ``actions``,
    ``progress_m`` and ``field_id``; messages per topic; ``skipped``, status messages not the JSON expected."""

    decisions: tuple[ReplayDecision, ...] = ()
    outcome: str | None = None
    detail: str = ""
    actions: int = 0
    progress_m: float | None = None
    controller: str | None = None
    field_id: str | None = None
    topics: dict[str, int] = field(default_factory=dict)
    skipped: int = 0

    def table(self) -> str:
        """The run as plain text: a line per decision (``decision  from (s)  action  ms  stopped``), then the outcome.

        Returns:
            The table's lines, joined by newlines.
        """
        lines = [f"controller: {self.controller}"] if self.controller else []
        lines.append(f"{'decision':>8}  {'from (s)':>8}  {'action':<13}  {'ms':>7}  stopped")
        for d in self.decisions:  # 13: the longest action's name, forward-right
            ms = "-" if d.decision_ms is None else f"{d.decision_ms:.1f}"
            row = f"{d.decision:>8}  {d.decided_from_s:>8.2f}  {d.action or '-':<13}  {ms:>7}  "
            lines.append(row + (d.stopped or "-"))
        lines += [] if self.decisions else ["no decisions (no planlearn/status messages)"]
        outcome = f"outcome: {self.outcome} after {self.actions} action{'' if self.actions == 1 else 's'}"
        outcome += "" if self.progress_m is None else f", {self.progress_m:.2f} m"
        outcome += (f" (field {self.field_id})" if self.field_id else "") + (f": {self.detail}" if self.detail else "")
        lines.append(outcome if self.outcome else "outcome: none (no planlearn/sim/status messages)")
        lines += [f"skipped: {self.skipped} malformed status message(s)"] if self.skipped else []
        return "\n".join(lines)


def _number(value: object) -> float | None:
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def _text(value: object) -> str | None:
    return value if isinstance(value, str) else None


def _merge(decisions: dict[int, ReplayDecision], status: dict[str, Any]) -> bool:
    """Adds a drive status to the decisions; False if it is not one. A decision's first status gives its action
    and times; later ones (republished, or a stop reason changing) only a stop reason."""
    number, from_s = status.get("decision"), _number(status.get("decided_from_s"))
    from_s = _number(status.get("stamp_s")) if from_s is None else from_s  # a stop-only status: its own time
    if type(number) is not int or from_s is None:
        return False
    stopped, old = _text(status.get("stopped")), decisions.get(number)
    if old is None:  # the drive numbers a decision as it acts on it: its first status has its action
        ms = _number(status.get("decision_ms"))
        decisions[number] = ReplayDecision(number, _text(status.get("action")), from_s, ms, stopped)
    elif stopped:
        decisions[number] = replace(old, stopped=stopped)
    return True


def replay(path: str | Path) -> Replay:
    """What a run did, from its bag: the drive node's decisions and the simulator's outcome (only their status
    topics decoded, every topic counted); a bag without them gives no decisions and outcome None.

    Args:
        path: the ``.mcap`` file; its status topics may be in a namespace (``/rover1/planlearn/status``).

    Returns:
        The replay.

    Raises:
        InputError: no such file, not an MCAP file, or a damaged one.
        MissingDependencyError: mcap or mcap-ros2-support is not installed.
    """
    topics, decisions, sim = dict[str, int](), dict[int, ReplayDecision](), dict[str, Any]()
    controller, skipped = None, 0
    for msg in read_bag(path, lambda topic: _STATUS.fullmatch(topic) is not None):
        topics[msg.topic] = topics.get(msg.topic, 0) + 1
        if (which := _STATUS.fullmatch(msg.topic)) is None:
            continue
        try:
            status = json.loads(msg.message.data)
        except (ValueError, AttributeError, TypeError):  # not JSON, or not a std_msgs/String
            status = None
        if not isinstance(status, dict):
            skipped += 1
        elif not which[1]:  # the drive's
            skipped += not _merge(decisions, status)
            controller = _text(status.get("controller")) or controller
        elif _text(status.get("outcome")) and type(status.get("actions", 0)) is int:
            sim = status  # the last one is the run's outcome
        else:
            skipped += 1
    return Replay(tuple(decisions[n] for n in sorted(decisions)), sim.get("outcome"), _text(sim.get("detail")) or "",
                  int(sim.get("actions", 0)), _number(sim.get("progress_m")), controller, _text(sim.get("field_id")),
                  topics, skipped)  # fmt: skip
