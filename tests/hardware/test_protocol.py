"""Messages, fixed point and the counting stream decoder (hardware/PROTOCOL.md)."""

import random

import pytest

from rmini_drake.hardware.protocol import (
    ARM_ACCEPTS,
    HOST_ACCEPTS,
    INT32_MAX,
    PAYLOAD_LENGTH,
    Command,
    CommandFlag,
    FrameError,
    Hello,
    Info,
    MsgType,
    Status,
    StreamDecoder,
    decode_payload,
    encode_frame,
    encode_payload,
    from_micro,
    to_micro,
)


def status(seq=1, **overrides):
    values = dict(seq=seq, time_us=1000 + seq, ack_seq=seq, mode=1, flags=2, faults=0, rx_rejected=0,
                  position_urad=(1, -2, 3, -4, 5, -6), velocity_urad_s=(0, 10, -10, 0, 0, 7))
    values.update(overrides)
    return Status(**values)


def command(seq=1, flags=0, position=(0, 1, 2, 3, 4, 5)):
    return Command(seq=seq, time_us=seq, flags=flags, position_urad=tuple(position))


def test_payload_lengths_match_the_spec():
    assert PAYLOAD_LENGTH == {MsgType.HELLO: 11, MsgType.INFO: 23, MsgType.COMMAND: 34, MsgType.STATUS: 65}
    assert len(encode_frame(status())) <= 67


def test_header_is_little_endian_at_the_documented_offsets():
    payload = encode_payload(status(seq=0x1234, time_us=0x89ABCDEF))
    assert payload[0] == 0x20
    assert payload[1:3] == b"\x34\x12"
    assert payload[3:7] == b"\xef\xcd\xab\x89"
    assert payload[15:19] == (1).to_bytes(4, "little")  # joint 1 position


@pytest.mark.parametrize("message", [
    Hello(seq=3, time_us=9),
    Info(seq=4, time_us=10, capabilities=1, watchdog_ms=200, firmware="rmini-c"),
    command(flags=int(CommandFlag.HOLD), position=(INT32_MAX, -INT32_MAX, -2**31, 0, 1, -1)),
    status(mode=3, faults=0xFFFF, rx_rejected=65535),
], ids=["hello", "info", "command", "status"])
def test_every_message_round_trips(message):
    assert decode_payload(encode_payload(message)) == message
    assert StreamDecoder(frozenset(MsgType)).feed(encode_frame(message)) == [message]


@pytest.mark.parametrize("radians, micro", [
    (0.0, 0), (1e-6, 1), (5e-7, 1), (-5e-7, -1), (2.5e-6, 3), (-2.5e-6, -3), (4.999999e-7, 0),
    (3.141592653589793, 3141593), (3000.0, INT32_MAX), (-3000.0, -INT32_MAX)])
def test_fixed_point_rounds_half_away_from_zero_and_saturates(radians, micro):
    assert to_micro(radians) == micro


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_fixed_point_refuses_non_finite_values(bad):
    with pytest.raises(ValueError):
        to_micro(bad)


def test_fixed_point_resolution_is_one_microradian():
    rng = random.Random(0)
    for _ in range(1000):
        x = rng.uniform(-7, 7)
        assert abs(from_micro(to_micro(x)) - x) <= 0.5e-6 + 1e-12


def test_decoder_reports_the_reason_for_each_bad_payload():
    good = encode_payload(command())
    with pytest.raises(FrameError) as info:
        decode_payload(good[:-1] + bytes([good[-1] ^ 1]))
    assert info.value.reason == "crc_error"
    with pytest.raises(FrameError) as info:
        decode_payload(encode_payload(command()), accept=HOST_ACCEPTS)
    assert info.value.reason == "unexpected_type"


def test_stream_decoder_handles_frames_split_across_reads():
    wire = b"".join(encode_frame(status(seq=s)) for s in range(1, 11))
    decoder = StreamDecoder(HOST_ACCEPTS)
    got = []
    for i in range(0, len(wire), 7):
        got += decoder.feed(wire[i:i + 7])
    assert [m.seq for m in got] == list(range(1, 11))
    assert decoder.counters.rejected == 0


def test_duplicate_and_older_frames_are_dropped_and_counted():
    decoder = StreamDecoder(HOST_ACCEPTS)
    accepted = decoder.feed(b"".join(encode_frame(status(seq=s)) for s in (5, 6, 6, 4, 9)))
    assert [m.seq for m in accepted] == [5, 6, 9]
    assert (decoder.counters.duplicate, decoder.counters.out_of_order, decoder.counters.lost) == (1, 1, 2)


def test_a_greeting_resynchronises_a_restarted_peer():
    decoder = StreamDecoder(HOST_ACCEPTS)
    decoder.feed(encode_frame(status(seq=500)))
    assert decoder.feed(encode_frame(status(seq=3))) == []  # the arm rebooted: looks older
    info = Info(seq=0, time_us=0)
    assert [m.seq for m in decoder.feed(encode_frame(info) + encode_frame(status(seq=1)))] == [0, 1]


def test_a_truncated_frame_is_dropped_and_the_next_one_is_accepted():
    frame = encode_frame(status(seq=1))
    decoder = StreamDecoder(HOST_ACCEPTS)
    accepted = decoder.feed(frame[:30] + b"\x00" + encode_frame(status(seq=2)))
    assert [m.seq for m in accepted] == [2]
    assert decoder.counters.rejected == 1


def test_an_endless_frame_is_dropped_without_unbounded_buffering():
    decoder = StreamDecoder(ARM_ACCEPTS)
    decoder.feed(b"\x01" * 100_000)
    assert len(decoder._buffer) <= 128
    assert decoder.feed(b"\x00" + encode_frame(command())) == [command()]
    assert decoder.counters.oversize == 1


def test_no_corrupted_frame_is_ever_accepted_under_random_bit_flips():
    """20 % of frames get 1-3 flipped bits (seeded); none of them may come out of the decoder."""
    rng = random.Random(2024)
    decoder = StreamDecoder(HOST_ACCEPTS)
    sent_clean, corrupted, accepted_corrupt = 0, 0, 0
    for seq in range(1, 5001):
        message = status(seq=seq, position_urad=tuple(rng.randrange(-3_000_000, 3_000_000) for _ in range(6)))
        frame = bytearray(encode_frame(message))
        if rng.random() < 0.2:
            for _ in range(rng.randint(1, 3)):
                bit = rng.randrange(len(frame) * 8)
                frame[bit // 8] ^= 1 << (bit % 8)
        changed = bytes(frame) != encode_frame(message)
        corrupted += changed
        sent_clean += not changed
        for out in decoder.feed(bytes(frame) + (b"\x00" if changed else b"")):
            accepted_corrupt += changed or out != message
    assert corrupted > 800
    assert accepted_corrupt == 0
    assert decoder.counters.frames_ok == sent_clean
    assert decoder.counters.rejected >= corrupted
