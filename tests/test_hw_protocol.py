"""Wire protocols: every frame and packet round-trips; corruption, truncation and noise are caught."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.hardware import protocol_can as C
from hidex.hardware import protocol_serial as S
from hidex.hardware.busload import FD_LENGTHS

nodes = st.integers(0, 15)
angles = st.lists(st.floats(-C.ANGLE_MAX, C.ANGLE_MAX), min_size=4, max_size=4).map(np.array)
u16 = st.integers(0, 0xFFFF)
drive_states = st.sampled_from(list(C.DriveState))
drive_errors = st.sampled_from(list(C.DriveError))


def test_every_can_frame_is_a_valid_fd_length():
    assert all(size in FD_LENGTHS for size in C.SIZES.values())
    assert C.SIZES[C.FrameId.SETPOINT] == 12


@given(nodes, st.integers(0, 10**9), angles)
def test_setpoint_round_trip(node, index, targets):
    decoded = C.decode_setpoint(node, C.encode_setpoint(node, index, targets))
    assert decoded.seq == index & 0xFFFF
    assert np.all(np.abs(decoded.targets - targets) <= C.ANGLE_LSB / 2 + 1e-12)


@given(nodes, u16, u16, drive_states, drive_errors, angles)
def test_feedback_round_trip(node, seq, level, state, error, positions):
    fb = C.decode_feedback(node, C.encode_feedback(node, C.Feedback(seq, level, state, error, positions)))
    assert (fb.played_seq, fb.queue_level, fb.state, fb.error) == (seq, level, state, error)
    assert np.allclose(fb.positions, positions, atol=C.ANGLE_LSB / 2 + 1e-12)


@given(nodes, st.integers(0, 2**32 - 1), u16, u16, u16, drive_states, drive_errors, u16)
def test_status_round_trip(node, tick, under, crc, seq, state, error, cap):
    st_ = C.Status(tick, under, crc, seq, state, error, cap)
    assert C.decode_status(node, C.encode_status(node, st_)) == st_


@given(nodes, st.sampled_from(list(C.Command)), st.integers(0, 2**32 - 1), u16, drive_errors)
def test_command_heartbeat_brake_fault_round_trip(node, command, arg, counter, error):
    assert C.decode_command(node, C.encode_command(node, command, arg)) == (command, arg)
    assert C.decode_heartbeat(node, C.encode_heartbeat(node, counter)) == counter
    assert C.decode_brake(node, C.encode_brake(node, error)) == error
    f = C.Fault(error, C.DriveState.FAULT, arg, counter, counter)
    assert C.decode_fault(node, C.encode_fault(node, f)) == f


@given(nodes, u16, angles, st.data())
def test_any_single_bit_flip_in_a_setpoint_is_caught(node, seq, targets, data):
    frame = bytearray(C.encode_setpoint(node, seq, targets))
    bit = data.draw(st.integers(0, 8 * len(frame) - 1))
    frame[bit // 8] ^= 1 << (bit % 8)
    with pytest.raises(C.ProtocolError, match="CRC"):
        C.decode_setpoint(node, bytes(frame))


def test_truncated_frame_and_wrong_node_are_caught():
    frame = C.encode_setpoint(0, 7, np.zeros(4))
    with pytest.raises(C.LengthError):
        C.decode_setpoint(0, frame[:-1])
    with pytest.raises(C.ProtocolError, match="CRC"):
        C.decode_setpoint(1, frame)  # the CRC is seeded with the arbitration id


def test_out_of_range_angle_is_refused_not_wrapped():
    with pytest.raises(C.ProtocolError, match="outside"):
        C.encode_setpoint(0, 0, np.array([0.0, 0.0, 3.3, 0.0]))


@given(st.integers(0, 10**7), st.integers(0, 1023))
def test_unwrap_recovers_the_full_index_within_a_queue(reference, behind):
    index = reference - behind
    assert C.unwrap_seq(index & 0xFFFF, reference) == index


# ---- serial -----------------------------------------------------------------------------

waypoints = st.integers(1, S.MAX_WAYPOINTS).flatmap(
    lambda n: st.lists(st.lists(st.integers(0, 0xFFFF), min_size=12, max_size=12), min_size=n, max_size=n))


@settings(max_examples=40)
@given(st.integers(0, 2**32 - 1), st.integers(1, 255), waypoints, st.integers(0, 255), u16)
def test_chunk_packet_round_trip(start, interval, rows, module, seq):
    chunk = S.Chunk(start, interval, np.array(rows, dtype=np.uint16))
    packet = S.Packet(S.PacketType.CHUNK, module, seq, S.chunk_payload(chunk))
    (back,) = S.PacketReader().feed(S.encode_packet(packet))
    assert back == packet
    parsed = S.parse_chunk(back.payload)
    assert (parsed.start_tick, parsed.interval) == (start, interval)
    assert np.array_equal(parsed.positions, chunk.positions)


@given(u16, st.sampled_from(list(S.ModuleError)), st.sampled_from(list(S.ModuleState)), st.integers(0, 2**32 - 1),
       st.integers(0, 255), u16, u16, st.lists(st.integers(0, 0xFFFF), min_size=12, max_size=12))
def test_reply_round_trip(seq, result, state, tick, free, under, crc, pos):
    r = S.Reply(seq, result, state, result, tick, free, under, crc, np.array(pos, dtype=np.uint16))
    back = S.parse_reply(S.reply_payload(r))
    assert back.positions.tolist() == pos
    assert (back.acked_seq, back.result, back.state, back.tick, back.chunks_free) == (seq, result, state, tick, free)
    assert S.encode_packet(S.Packet(S.PacketType.REPLY, 1, seq, S.reply_payload(r)))[:2] == S.SYNC
    assert len(S.encode_packet(S.Packet(S.PacketType.REPLY, 1, seq, S.reply_payload(r)))) == S.REPLY_SIZE


@settings(max_examples=50)
@given(st.lists(st.integers(0, 255), min_size=0, max_size=40), st.data())
def test_reader_resynchronises_through_noise_split_feeds_and_a_corrupted_packet(noise, data):
    good = [S.encode_packet(S.Packet(S.PacketType.POLL, m, m, S.arg_payload(m))) for m in range(1, 4)]
    bad = bytearray(good[1])
    bad[len(bad) // 2] ^= 0x01
    stream = bytes(noise) + good[0] + bytes(bad) + good[2]
    cuts = sorted(data.draw(st.lists(st.integers(0, len(stream)), max_size=6)))
    reader = S.PacketReader()
    got = []
    for a, b in zip([0] + cuts, cuts + [len(stream)]):
        got += reader.feed(stream[a:b])
    modules = [p.module for p in got]
    assert 1 in modules and 3 in modules and 2 not in modules
    assert reader.errors >= 1


def test_dropped_bytes_lose_only_the_damaged_packet():
    packets = [S.encode_packet(S.Packet(S.PacketType.POLL, m, m, b"")) for m in range(1, 4)]
    damaged = packets[1][:5] + packets[1][6:]
    got = S.PacketReader().feed(packets[0] + damaged + packets[2])
    assert [p.module for p in got] == [1, 3]


def test_positions_outside_the_u16_scale_are_refused():
    with pytest.raises(S.ProtocolError):
        S.metres_to_counts(np.array([0.2]))
    assert S.counts_to_metres(S.metres_to_counts(np.array([0.0985])))[0] == pytest.approx(0.0985, abs=1e-6)


def test_the_in_process_bus_delivers_like_pythons_virtual_bus_without_sharing_a_message():
    import uuid

    import can

    from hidex.sim.peers.links import InProcessBus

    channel = f"test-{uuid.uuid4().hex[:8]}"
    host, drive = InProcessBus(channel=channel, fd=True), InProcessBus(channel=channel, fd=True)
    sniffer = can.Bus(interface="virtual", channel=channel, fd=True)  # the stock bus on the same channel
    try:
        host.send(can.Message(arbitration_id=0x101, data=b"\x01\x02", is_extended_id=False, is_fd=True))
        got, seen = drive.recv(timeout=1.0), sniffer.recv(timeout=1.0)
        assert got is not None and seen is not None and got is not seen
        assert (got.arbitration_id, bytes(got.data), got.is_rx) == (0x101, b"\x01\x02", True)
        assert bytes(seen.data) == b"\x01\x02" and host.recv(timeout=0.0) is None  # not to itself
        sniffer.send(can.Message(arbitration_id=0x181, data=b"\x07", is_extended_id=False, is_fd=True))
        assert bytes(host.recv(timeout=1.0).data) == b"\x07" and bytes(drive.recv(timeout=1.0).data) == b"\x07"
    finally:
        for bus in (host, drive, sniffer):
            bus.shutdown()
