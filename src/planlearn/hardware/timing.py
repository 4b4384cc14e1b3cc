"""Bus timing: the bytes of one control tick on paper, and the tick time measured on a bus (emulated or real).

On paper (Protocol 1.0, 10 bits a byte on the wire): the SYNC_WRITE of goal position and moving speed is
``8 + n * (1 + 4)`` bytes with no reply; each position READ is an 8-byte instruction and an 8-byte status packet,
plus the servo's return delay; the foot-sensor READ is 8 + 22 bytes; one servo's voltage and temperature, 8 + 8.
``planlearn robot timing ROBOT_FILE`` prints both figures (docs/hardware.md, "Bus timing").
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, replace

from planlearn.hardware import protocol as p
from planlearn.hardware.dynamixel import open_robot
from planlearn.hardware.robot_file import RobotFile

BITS_PER_BYTE = 10  # start bit, 8 data bits, stop bit


@dataclass(frozen=True)
class BusBudget:
    """The bytes and time of one control tick on paper (``paper_budget``)."""

    servos: int
    """Servos on the bus."""
    baud_rate: int
    """The bus's baud rate."""
    return_delay_us: float
    """Each servo's wait before its status packet (microseconds)."""
    period_s: float
    """The control period (seconds)."""
    sync_write_bytes: int
    """The goal-position and moving-speed SYNC_WRITE (no reply)."""
    position_read_bytes: int
    """The position READs: every servo read, instructions and status packets."""
    sensor_read_bytes: int
    """The foot-sensor board's READ."""
    health_read_bytes: int
    """One servo's voltage and temperature READ."""
    replies: int
    """Status packets, each after one return delay."""

    @property
    def total_bytes(self) -> int:
        """Every byte of the tick on the wire."""
        return self.sync_write_bytes + self.position_read_bytes + self.sensor_read_bytes + self.health_read_bytes

    @property
    def wire_s(self) -> float:
        """The bytes' time on the wire (seconds; 10 bits a byte)."""
        return self.total_bytes * BITS_PER_BYTE / self.baud_rate

    @property
    def tick_s(self) -> float:
        """The tick's time: the wire time and every return delay (seconds)."""
        return self.wire_s + self.replies * self.return_delay_us * 1e-6

    @property
    def period_fraction(self) -> float:
        """The tick's share of the control period."""
        return self.tick_s / self.period_s


def paper_budget(servos: int = 12, baud_rate: int = 1_000_000, return_delay_us: float = 0.0, period_s: float = 0.01,
                 reads_per_tick: int | None = None) -> BusBudget:  # fmt: skip
    """The bytes of one control tick on paper (Protocol 1.0): what the bus carries per period, before measuring.

    Args:
        servos: servos on the bus.
        baud_rate: the bus's baud rate.
        return_delay_us: each servo's wait before its status packet (microseconds).
        period_s: the control period (seconds).
        reads_per_tick: servo positions read per tick (round-robin when fewer than ``servos``); None: every servo.

    Returns:
        The bytes of each part of the tick, and its time.
    """
    reads = servos if reads_per_tick is None else reads_per_tick
    read = 8 + (p.MIN_PACKET + 2)  # READ of 2 bytes: instruction + status
    return BusBudget(
        servos=servos,
        baud_rate=baud_rate,
        return_delay_us=return_delay_us,
        period_s=period_s,
        sync_write_bytes=8 + servos * (1 + 4),
        position_read_bytes=reads * read,
        sensor_read_bytes=8 + p.MIN_PACKET + 2 * p.FOOT_CHANNELS,
        health_read_bytes=read,
        replies=reads + 2,
    )


def format_budget(b: BusBudget) -> str:
    ms = 1e3 * BITS_PER_BYTE / b.baud_rate
    return "\n".join([
        f"one control tick, {b.servos} servos at {b.baud_rate} baud, return delay {b.return_delay_us:g} us:",
        f"  sync write goal+speed   {b.sync_write_bytes:4d} bytes  {b.sync_write_bytes * ms:6.2f} ms",
        f"  position reads          {b.position_read_bytes:4d} bytes  {b.position_read_bytes * ms:6.2f} ms",
        f"  foot-sensor read        {b.sensor_read_bytes:4d} bytes  {b.sensor_read_bytes * ms:6.2f} ms",
        f"  voltage/temp (1 servo)  {b.health_read_bytes:4d} bytes  {b.health_read_bytes * ms:6.2f} ms",
        f"  return delays           {b.replies:4d} x {b.return_delay_us:g} us"
        f"   {b.replies * b.return_delay_us / 1e3:6.2f} ms",
        f"  total                   {b.total_bytes:4d} bytes  {b.tick_s * 1e3:6.2f} ms"
        f" = {100 * b.period_fraction:.0f}% of the {b.period_s * 1e3:g} ms period",
    ])  # fmt: skip


@dataclass(frozen=True)
class TickTiming:
    """Control ticks timed on a bus (``measure_ticks``)."""

    ticks: int
    """Ticks timed."""
    median_s: float
    """The median tick (seconds, wall clock)."""
    p90_s: float
    """The 90th percentile tick (seconds)."""
    max_s: float
    """The slowest tick (seconds)."""
    bytes_per_tick: float
    """Bytes sent and received per tick."""


def measure_ticks(robot_file: RobotFile, ticks: int = 200) -> TickTiming:
    """Hold the robot where it stands and time unpaced control ticks (wall clock, per tick).

    Pacing is off and the fall time at its longest, so that a robot hanging in its harness is timed too; torque is
    off and the port closed at the end.

    Args:
        robot_file: the robot (``port = "emulated"`` times the emulated bus).
        ticks: how many ticks to time (after one to warm up).

    Returns:
        The median, 90th percentile and slowest tick, and the bytes per tick.

    Raises:
        RobotFault: the robot stopped (torque is then off).
    """
    robot_file = replace(robot_file, control=replace(robot_file.control, pace=False),
                         safety=replace(robot_file.safety, fall_time_s=10.0))  # fmt: skip
    robot = open_robot(robot_file)
    try:
        robot.hold()
        robot.tick()  # the first tick pays for warming up
        sent, received = robot.bus.bytes_sent, robot.bus.bytes_received
        durations = []
        for _ in range(ticks):
            start = time.perf_counter()
            robot.tick()
            durations.append(time.perf_counter() - start)
        moved = (robot.bus.bytes_sent - sent) + (robot.bus.bytes_received - received)
    finally:
        robot.close()
    durations.sort()
    return TickTiming(ticks, statistics.median(durations), durations[int(0.9 * (ticks - 1))], durations[-1],
                      moved / ticks)  # fmt: skip
