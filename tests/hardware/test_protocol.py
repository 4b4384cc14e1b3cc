"""Protocol 1.0 packets: known bytes, round trips, clear errors, and a decoder that random bytes never crash."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import fuzz
from planlearn.hardware import protocol as p


def test_a_ping_is_the_e_manuals_bytes() -> None:
    # e-manual: PING to id 1 is FF FF 01 02 01 FB
    assert p.InstructionPacket(1, p.Instruction.PING).encode() == bytes.fromhex("ffff010201fb")


def test_a_read_of_the_present_position_and_its_status() -> None:
    read = p.InstructionPacket(1, p.Instruction.READ, p.read_params(p.PRESENT_POSITION, 2)).encode()
    assert read == bytes.fromhex("ffff0104022402d2")
    status = p.StatusPacket(1, 0, p.word(512)).encode()
    assert p.decode_status(status) == p.StatusPacket(1, 0, b"\x00\x02")
    assert p.unword(p.decode_status(status).params) == 512


def test_a_sync_write_of_goal_and_speed_for_two_servos() -> None:
    rows = {1: p.word(512) + p.word(100), 2: p.word(600) + p.word(100)}
    packet = p.InstructionPacket(p.BROADCAST_ID, p.Instruction.SYNC_WRITE, p.sync_write_params(30, 4, rows))
    data = packet.encode()
    assert len(data) == 8 + 2 * 5 and data[2] == 0xFE and data[4] == 0x83
    assert p.decode_instruction(data) == packet


@pytest.mark.parametrize(
    ("data", "words"),
    [
        (b"\xff\xff\x01\x02", "shortest is 6"),
        (b"\xfe\xff\x01\x02\x01\xfb", "expected the header"),
        (b"\xff\xff\x01\x05\x01\xf8", "length byte 5 says 9"),
        (b"\xff\xff\x01\x02\x01\xfa", "checksum 0xFA, expected 0xFB"),
        (b"\xff\xff\x01\x01\x01\xfc", "at least 2"),
        (b"\xff\xff\xff\x02\x01\xfd", "id 0xFF"),
    ],
)
def test_a_corrupt_packet_is_a_clear_error(data: bytes, words: str) -> None:
    with pytest.raises(p.PacketError, match=words):
        p.decode_instruction(data)


def test_a_status_with_bit_7_or_from_broadcast_is_refused() -> None:
    body = bytes((1, 2, 0x80))
    with pytest.raises(p.PacketError, match="bit 7"):
        p.decode_status(p.HEADER + body + bytes((p.checksum(body),)))
    with pytest.raises(p.PacketError, match="broadcast"):
        p.decode_status(p.InstructionPacket(p.BROADCAST_ID, 0).encode())


def test_error_bits_in_words() -> None:
    assert p.describe_error(p.ErrorBit.OVERLOAD | p.ErrorBit.OVERHEATING) == "overheating, overload"
    assert p.describe_error(0) == "none"
    assert p.describe_error(p.ErrorBit.INPUT_VOLTAGE) == "input voltage"


def test_the_reader_skips_garbage_and_frames_packets_split_anywhere() -> None:
    a = p.InstructionPacket(3, p.Instruction.PING).encode()
    b = p.InstructionPacket(4, p.Instruction.WRITE, p.write_params(30, p.word(512))).encode()
    stream = b"\x00\x13\xff" + a + b"\xff\xff\xff" + b
    reader, frames = p.PacketReader(), []
    for k in range(len(stream)):
        reader.feed(stream[k : k + 1])
        while (f := reader.next_frame()) is not None:
            frames.append(f)
    assert frames == [a, b] and reader.dropped == 6  # 00 13 ff, then three of the five ff before b


def test_units() -> None:
    assert p.angle_to_position(0.0) == 512 and p.angle_to_position(p.SERVO_MAX_RAD) == 1023
    assert p.position_to_angle(0) == pytest.approx(-math.radians(150.15), abs=1e-3)
    assert p.speed_to_raw(1e-9) == 1  # 0 would mean "no speed control"
    assert p.raw_to_speed(p.speed_to_raw(1.0)) == pytest.approx(1.0, abs=p.SPEED_UNIT_RAD_S)
    assert p.signed_load(0x400 | 512) == pytest.approx(-512 / 1023)
    for bad in (math.nan, math.inf, 3.0):
        with pytest.raises(ValueError):
            p.angle_to_position(bad)
    for bad in (0.0, -1.0, math.nan, 12.0):
        with pytest.raises(ValueError):
            p.speed_to_raw(bad)


@fuzz(300)
@given(st.binary(max_size=64))
def test_random_bytes_never_crash_the_decoders(data: bytes) -> None:
    for decode in (p.decode_instruction, p.decode_status):
        try:
            packet = decode(data)
        except p.PacketError as exc:
            assert str(exc) and "\n" not in str(exc)
        else:
            assert packet.encode() == data  # what decodes is exactly the packet it encodes to


@fuzz(200)
@given(st.lists(st.binary(max_size=40), max_size=8))
def test_the_reader_never_crashes_and_only_frames_whole_packets(chunks: list[bytes]) -> None:
    reader = p.PacketReader()
    for chunk in chunks:
        reader.feed(chunk)
        while (frame := reader.next_frame()) is not None:
            assert frame[:2] == p.HEADER and len(frame) == frame[3] + 4 and frame[2] != 0xFF


@fuzz(200)
@given(st.integers(0, p.BROADCAST_ID), st.integers(0, 255), st.binary(max_size=p.MAX_PARAMS))
def test_instruction_round_trip(servo_id: int, code: int, params: bytes) -> None:
    packet = p.InstructionPacket(servo_id, code, params)
    assert p.decode_instruction(packet.encode()) == packet


@fuzz(100)
@given(st.integers(0, p.MAX_ID), st.integers(0, 0x7F), st.binary(max_size=40), st.integers(0, 39))
def test_a_flipped_byte_never_passes_as_the_same_status(servo_id: int, error: int, params: bytes, k: int) -> None:
    data = bytearray(p.StatusPacket(servo_id, error, params).encode())
    k = 2 + k % (len(data) - 2)
    data[k] ^= 0x01
    try:
        decoded = p.decode_status(bytes(data))
    except p.PacketError:
        return
    raise AssertionError(f"a corrupt packet decoded: {decoded}")  # one flipped bit always breaks the checksum
