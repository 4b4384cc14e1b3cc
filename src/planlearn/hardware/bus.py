"""The Dynamixel bus through the Robotis ``dynamixel-sdk`` (Protocol 1.0): open the port, ping, read, write, sync
write; every result and status error byte checked, a failed exchange retried, and then a clear fault.

AX-12s have neither BULK_READ (an MX-series instruction) nor SYNC_READ (Protocol 2.0), so positions are read one
servo at a time: a READ instruction and its status packet each (docs/hardware.md, "Bus timing").

The SDK's reads spin on a serial port opened with ``timeout=0``; :class:`_WaitingPort` gives the port a short read
time-out instead, so a read waits in the kernel for the status packet's bytes. That frees the CPU (two cores are
shared with the simulator on a laptop) and, against the emulated bus, lets the emulator's thread run while the
caller waits instead of fighting it for the interpreter lock. The SDK's own packet time-out still applies; on the
emulated bus it gets :data:`EMULATED_REPLY_SLACK_MS` more, since the emulated servos are a thread of this process and
a busy machine can hold that thread back for longer than a real servo ever takes to answer.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from planlearn.errors import MissingDependencyError
from planlearn.hardware import protocol as p
from planlearn.hardware.faults import CommunicationFault
from planlearn.hardware.safety import check_error

SERVO_MODELS = {12: "AX-12", 18: "AX-18"}  # model number → name (the same control table)
READ_WAIT_S = 0.002  # longest a single port read blocks; the SDK loops until its packet time-out
# Added to the SDK's packet time-out (bytes × byte time + 34 ms) on the emulated bus only: a scheduler stall of the
# emulator's thread (a loaded 2-core machine) is not a lost packet. A silent emulated servo still fails every try.
EMULATED_REPLY_SLACK_MS = 250.0


def sdk() -> Any:
    """The ``dynamixel_sdk`` module, or an error saying how to install it."""
    try:
        import dynamixel_sdk
    except ImportError:
        raise MissingDependencyError(
            "the robot backend needs the Robotis Dynamixel SDK: pip install 'planlearn[hardware]'"
        ) from None
    return dynamixel_sdk


def waiting_port(port_name: str, slack_ms: float = 0.0) -> Any:
    """The SDK's ``PortHandler`` whose reads wait in the kernel (``READ_WAIT_S``) instead of spinning, and whose
    packet time-out is ``slack_ms`` longer (the emulated bus's :data:`EMULATED_REPLY_SLACK_MS`)."""
    dxl = sdk()

    class _WaitingPort(dxl.PortHandler):  # type: ignore[name-defined]
        def setupPort(self, cflag_baud: int) -> bool:
            ok = bool(super().setupPort(cflag_baud))
            self.ser.timeout = READ_WAIT_S
            return ok

        def setPacketTimeout(self, packet_length: int) -> None:
            super().setPacketTimeout(packet_length)
            self.packet_timeout += slack_ms

    return _WaitingPort(port_name)


class DynamixelBus:
    """One serial port, Protocol 1.0. ``names`` (id → joint name) makes every message say which servo it means."""

    def __init__(
        self,
        port_name: str,
        baud_rate: int,
        retries: int = 1,
        names: Mapping[int, str] | None = None,
        reply_slack_ms: float = 0.0,
    ) -> None:
        self.port_name, self.baud_rate, self.retries = port_name, baud_rate, retries
        self.reply_slack_ms = reply_slack_ms  # added to the SDK's packet time-out (the emulated bus's)
        self.names = dict(names or {})
        self._dxl = sdk()
        self._port: Any = None
        self._packets: Any = None
        self.bytes_sent = 0  # instruction bytes, for the timing figures
        self.bytes_received = 0
        self.exchanges = 0

    def who(self, servo_id: int) -> str:
        name = self.names.get(servo_id)
        return f"servo {servo_id} ({name})" if name else f"id {servo_id}"

    # ---- the port ---------------------------------------------------------------------------------------------
    def open(self) -> None:
        port = waiting_port(self.port_name, self.reply_slack_ms)
        try:
            opened = port.openPort() and port.setBaudRate(self.baud_rate)
        except Exception as exc:  # pyserial's SerialException (an OSError on POSIX), or a bad name
            raise CommunicationFault(f"cannot open the servo port {self.port_name!r}: {exc}") from None
        if not opened:
            raise CommunicationFault(f"cannot open the servo port {self.port_name!r} at {self.baud_rate} baud")
        self._port, self._packets = port, self._dxl.PacketHandler(1.0)

    def close(self) -> None:
        if self._port is not None and self._port.is_open:
            self._port.closePort()
        self._port = None

    @property
    def is_open(self) -> bool:
        return self._port is not None

    def _need_port(self) -> tuple[Any, Any]:
        if self._port is None:
            raise CommunicationFault(f"the servo port {self.port_name!r} is not open")
        # The SDK marks the port in use for the length of an exchange. One thread drives the bus, so a mark still
        # set is an exchange a signal cut short: without clearing it every later packet, the torque-off's too, is
        # refused ("port is in use"). The SDK flushes the input before each packet, so a late reply is dropped.
        self._port.is_using = False
        return self._port, self._packets

    # ---- exchanges ------------------------------------------------------------------------------------------------
    def _exchange(self, servo_id: int, what: str, call: Any, sent: int, reply: int, check: bool = True) -> Any:
        """Run ``call()`` → (value, comm result, error byte) with retries; the value once the status is clean
        (with ``check=False``: (value, error byte), error bits not raised)."""
        port, packets = self._need_port()
        problem = ""
        for _ in range(self.retries + 1):
            try:
                value, result, error = call(port, packets)
            except OSError as exc:  # pyserial's SerialException: the adapter was unplugged, the emulator stopped
                raise CommunicationFault(f"{self.who(servo_id)}: {what}: the port failed: {exc}") from None
            self.exchanges += 1
            self.bytes_sent += sent
            if result == self._dxl.COMM_SUCCESS:
                self.bytes_received += reply
                if error == p.ErrorBit.CHECKSUM:  # the servo saw a corrupt instruction: the bus's fault, retry
                    problem = "reports a checksum error in the instruction it received"
                    continue
                if not check:
                    return value, error
                check_error(error, servo_id, self.names.get(servo_id, f"id {servo_id}"))
                return value
            problem = str(packets.getTxRxResult(result)).removeprefix("[TxRxResult] ").rstrip("!").lower()
        tries = self.retries + 1
        raise CommunicationFault(f"{self.who(servo_id)}: {what}: {problem} ({tries} tr{'y' if tries == 1 else 'ies'})")

    def ping(self, servo_id: int) -> int:
        """The model number (12 for an AX-12); SDK 1.0 pings, then reads address 0."""

        def call(port: Any, packets: Any) -> tuple[int, int, int]:
            model, result, error = packets.ping(port, servo_id)
            return model, result, error

        return int(self._exchange(servo_id, "ping", call, 6 + 8, 6 + 8))

    def _read_call(self, servo_id: int, address: int, length: int) -> Any:
        def call(port: Any, packets: Any) -> tuple[bytes, int, int]:
            data, result, error = packets.readTxRx(port, servo_id, address, length)
            if result == self._dxl.COMM_SUCCESS and len(data) != length:  # a short status packet
                return b"", self._dxl.COMM_RX_CORRUPT, 0
            return bytes(data), result, error

        return call

    def read(self, servo_id: int, address: int, length: int) -> bytes:
        call = self._read_call(servo_id, address, length)
        return bytes(self._exchange(servo_id, f"read of address {address}", call, 8, 6 + length))

    def read_status(self, servo_id: int, address: int, length: int) -> tuple[bytes, int]:
        """(data, error byte) of a READ: error bits are returned, not raised (``robot check`` reports them)."""
        call = self._read_call(servo_id, address, length)
        data, error = self._exchange(servo_id, f"read of address {address}", call, 8, 6 + length, check=False)
        return bytes(data), int(error)

    def read_word(self, servo_id: int, address: int) -> int:
        return p.unword(self.read(servo_id, address, 2))

    def write(self, servo_id: int, address: int, data: bytes) -> None:
        def call(port: Any, packets: Any) -> tuple[None, int, int]:
            result, error = packets.writeTxRx(port, servo_id, address, len(data), list(data))
            return None, result, error

        self._exchange(servo_id, f"write of address {address}", call, 7 + len(data), 6)

    def _send_only(self, what: str, send: Any, n_bytes: int) -> None:
        """An instruction no status packet answers (broadcast, sync write): only the transmission can fail."""
        port, packets = self._need_port()
        try:
            result = send(port, packets)
        except OSError as exc:
            raise CommunicationFault(f"{what}: the port failed: {exc}") from None
        self.bytes_sent += n_bytes
        if result != self._dxl.COMM_SUCCESS:
            problem = str(packets.getTxRxResult(result)).removeprefix("[TxRxResult] ").rstrip("!").lower()
            raise CommunicationFault(f"{what} on {self.port_name}: {problem}")

    def broadcast_write(self, address: int, data: bytes) -> None:
        """A WRITE to every device at once (no status packets come back): how torque goes off."""

        def send(port: Any, packets: Any) -> int:
            return int(packets.writeTxOnly(port, p.BROADCAST_ID, address, len(data), list(data)))

        self._send_only(f"broadcast write of address {address}", send, 7 + len(data))

    def sync_write(self, address: int, length: int, rows: Mapping[int, bytes]) -> None:
        """One SYNC_WRITE of ``length`` bytes at ``address`` for every servo of ``rows`` (no status packets)."""

        def send(port: Any, packets: Any) -> int:
            group = self._dxl.GroupSyncWrite(port, packets, address, length)
            for servo_id, data in rows.items():
                if len(data) != length or not group.addParam(servo_id, list(data)):
                    raise ValueError(f"sync write row for id {servo_id}: {len(data)} bytes, expected {length}")
            return int(group.txPacket())

        self._send_only(f"sync write of address {address}", send, 8 + len(rows) * (1 + length))


def find_devices(bus: DynamixelBus, servos: Mapping[int, str], board_id: int) -> None:
    """Ping every servo (id → joint name) and the foot-sensor board.

    Raises:
        CommunicationFault: the ids that do not answer and those of another model, in one line.
    """
    missing, wrong = [], []
    for servo_id, name in servos.items():
        try:
            model = bus.ping(servo_id)
        except CommunicationFault:
            missing.append(f"{servo_id} ({name})")
            continue
        if model not in SERVO_MODELS:
            wrong.append(f"{servo_id} ({name}) is model {model}")
    try:
        if (model := bus.ping(board_id)) != p.FOOT_BOARD_MODEL_NUMBER:
            wrong.append(f"{board_id} (foot sensors) is model {model}, not the sensor board")
    except CommunicationFault:
        missing.append(f"{board_id} (foot sensors)")
    if missing or wrong:
        found = [f"no answer from id {', '.join(missing)}"] if missing else []
        where = f" on {bus.port_name}: check power, wiring and ids (`planlearn robot check`)"
        raise CommunicationFault("; ".join([*found, *wrong]) + where)
