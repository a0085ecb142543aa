"""CRC-16/CCITT-FALSE and COBS against published values, and COBS round trips."""

import random

import pytest

from rmini_drake.hardware import cobs
from rmini_drake.hardware.crc import crc16_ccitt_false


def test_crc_has_the_ccitt_false_check_value():
    assert crc16_ccitt_false(b"123456789") == 0x29B1
    assert crc16_ccitt_false(b"") == 0xFFFF


def test_crc_continues_across_chunks():
    data = bytes(range(200))
    assert crc16_ccitt_false(data[120:], crc16_ccitt_false(data[:120])) == crc16_ccitt_false(data)


# The examples of the COBS article (Cheshire & Baker; Wikipedia's table).
PUBLISHED = [
    (b"\x00", b"\x01\x01"),
    (b"\x00\x00", b"\x01\x01\x01"),
    (b"\x00\x11\x00", b"\x01\x02\x11\x01"),
    (b"\x11\x22\x00\x33", b"\x03\x11\x22\x02\x33"),
    (b"\x11\x22\x33\x44", b"\x05\x11\x22\x33\x44"),
    (b"\x11\x00\x00\x00", b"\x02\x11\x01\x01\x01"),
    (bytes(range(1, 255)), b"\xff" + bytes(range(1, 255))),
    (bytes(range(0, 255)), b"\x01\xff" + bytes(range(1, 255))),
    (bytes(range(1, 256)), b"\xff" + bytes(range(1, 255)) + b"\x02\xff"),
    (bytes(range(2, 256)) + b"\x00", b"\xff" + bytes(range(2, 256)) + b"\x01\x01"),
    (bytes(range(3, 256)) + b"\x00\x01", b"\xfe" + bytes(range(3, 256)) + b"\x02\x01"),
]


@pytest.mark.parametrize("decoded, encoded", PUBLISHED)
def test_cobs_matches_the_published_examples(decoded, encoded):
    assert cobs.encode(decoded) == encoded
    assert cobs.decode(encoded) == decoded


def test_cobs_round_trips_and_never_emits_zero():
    rng = random.Random(3)
    for length in list(range(0, 300)) + [508, 509, 510, 763]:
        data = bytes(rng.choice([0, 0, 1, 255, rng.randrange(256)]) for _ in range(length))
        encoded = cobs.encode(data)
        assert 0 not in encoded
        assert len(encoded) <= length + length // 254 + 1
        assert cobs.decode(encoded) == data


@pytest.mark.parametrize("bad", [b"\x00", b"\x05\x11\x22", b"\x03\x11\x00", b"\x02"],
                         ids=["zero byte", "code past the end", "zero inside a block", "missing byte"])
def test_cobs_rejects_what_no_encoder_produces(bad):
    with pytest.raises(cobs.CobsError):
        cobs.decode(bad)
