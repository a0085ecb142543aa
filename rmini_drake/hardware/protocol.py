"""The r_mini serial protocol (hardware/PROTOCOL.md): messages, fixed point, frames, stream decoding.

A message is a 7-byte header (type, seq, time_us), a fixed body per type and a
CRC-16/CCITT-FALSE, all little endian; on the wire it is COBS-encoded and ends with 0x00.
`StreamDecoder` turns a byte stream back into messages: every frame that is corrupted,
truncated, of the wrong type or length, a duplicate or out of order is dropped and
counted under its reason (`DecoderCounters`), never returned.
"""

from __future__ import annotations

import enum
import math
import struct
from dataclasses import dataclass, fields

from rmini_drake.hardware import cobs
from rmini_drake.hardware.crc import crc16_ccitt_false

PROTOCOL_VERSION = 1
NUM_JOINTS = 6
MAX_ENCODED_FRAME = 128  # a receiver drops longer frames (the longest, STATUS, is 66 + 0x00)
INT32_MAX = 2**31 - 1
SEQ_MODULUS = 1 << 16
TIME_MODULUS = 1 << 32

_HEADER = struct.Struct("<BHI")
_CRC = struct.Struct("<H")


class MsgType(enum.IntEnum):
    HELLO = 0x01
    INFO = 0x02
    COMMAND = 0x10
    STATUS = 0x20


class CommandFlag(enum.IntFlag):
    RESET_FAULT = 0x01
    HOLD = 0x02


class StatusFlag(enum.IntFlag):
    ESTIMATED = 0x01  # positions/velocities are the firmware's own (encoderless) estimate
    ACK_VALID = 0x02  # ack_seq names a COMMAND accepted since the last HELLO


class Capability(enum.IntFlag):
    ENCODERLESS = 0x01


class ArmMode(enum.IntEnum):
    IDLE = 0
    TRACKING = 1
    HOLDING = 2
    FAULT = 3


class ArmFault(enum.IntFlag):
    WATCHDOG = 0x0001
    LIMIT = 0x0002
    HARDWARE = 0x0004


def fault_names(bits: int, flag_type=ArmFault) -> list[str]:
    """['watchdog', ...] for the set bits; unknown bits as 'bit<n>'."""
    names = []
    for bit in range(32):
        if bits >> bit & 1:
            try:
                names.append(flag_type(1 << bit).name.lower())
            except ValueError:
                names.append(f"bit{bit}")
    return names


# ---- fixed point ---------------------------------------------------------------------------

def to_micro(value: float) -> int:
    """Radians (or rad/s) to int32 micro-units: round half away from zero, saturate."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"cannot encode a non-finite value ({value!r})")
    scaled = abs(value * 1e6)
    whole = math.floor(scaled)
    if scaled - whole >= 0.5:
        whole += 1
    return int(math.copysign(min(whole, INT32_MAX), value)) if whole else 0


def from_micro(value: int) -> float:
    """int32 micro-units to radians (or rad/s)."""
    return value / 1e6


def to_micro_vector(values) -> tuple[int, ...]:
    values = tuple(values)
    if len(values) != NUM_JOINTS:
        raise ValueError(f"expected {NUM_JOINTS} joint values, got {len(values)}")
    return tuple(to_micro(v) for v in values)


def from_micro_vector(values) -> tuple[float, ...]:
    return tuple(from_micro(v) for v in values)


# ---- messages ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Hello:
    """Host -> arm: open a session (restarts the arm's sequence check; answered by INFO)."""

    seq: int
    time_us: int
    protocol_version: int = PROTOCOL_VERSION
    num_joints: int = NUM_JOINTS

    TYPE = MsgType.HELLO
    BODY = struct.Struct("<BB")


@dataclass(frozen=True)
class Info:
    """Arm -> host: protocol version, joint count, capabilities, watchdog, firmware name."""

    seq: int
    time_us: int
    protocol_version: int = PROTOCOL_VERSION
    num_joints: int = NUM_JOINTS
    capabilities: int = 0
    watchdog_ms: int = 200
    firmware: str = ""

    TYPE = MsgType.INFO
    BODY = struct.Struct("<BBBBH8s")


@dataclass(frozen=True)
class Command:
    """Host -> arm: target joint positions [µrad] and flags (RESET_FAULT, HOLD)."""

    seq: int
    time_us: int
    flags: int
    position_urad: tuple[int, ...]

    TYPE = MsgType.COMMAND
    BODY = struct.Struct("<B6i")


@dataclass(frozen=True)
class Status:
    """Arm -> host: mode, latched faults, measured or estimated positions [µrad] and velocities [µrad/s]."""

    seq: int
    time_us: int
    ack_seq: int
    mode: int
    flags: int
    faults: int
    rx_rejected: int
    position_urad: tuple[int, ...]
    velocity_urad_s: tuple[int, ...]

    TYPE = MsgType.STATUS
    BODY = struct.Struct("<HBBHH6i6i")


MESSAGE_CLASSES = {cls.TYPE: cls for cls in (Hello, Info, Command, Status)}
PAYLOAD_LENGTH = {t: _HEADER.size + cls.BODY.size + _CRC.size for t, cls in MESSAGE_CLASSES.items()}


def _body_values(msg) -> tuple:
    if isinstance(msg, Hello):
        return (msg.protocol_version, msg.num_joints)
    if isinstance(msg, Info):
        name = msg.firmware.encode("ascii")
        if len(name) > 8:
            raise ValueError(f"firmware name longer than 8 bytes: {msg.firmware!r}")
        return (msg.protocol_version, msg.num_joints, msg.capabilities, 0, msg.watchdog_ms, name)
    if isinstance(msg, Command):
        return (msg.flags, *_joints(msg.position_urad))
    if isinstance(msg, Status):
        return (msg.ack_seq, msg.mode, msg.flags, msg.faults, msg.rx_rejected,
                *_joints(msg.position_urad), *_joints(msg.velocity_urad_s))
    raise TypeError(f"not a protocol message: {msg!r}")


def _joints(values) -> tuple[int, ...]:
    values = tuple(int(v) for v in values)
    if len(values) != NUM_JOINTS:
        raise ValueError(f"expected {NUM_JOINTS} joint values, got {len(values)}")
    return values


def encode_payload(msg) -> bytes:
    """Header + body + CRC (the bytes before COBS)."""
    body = msg.BODY.pack(*_body_values(msg))
    head = _HEADER.pack(int(msg.TYPE), msg.seq % SEQ_MODULUS, msg.time_us % TIME_MODULUS)
    data = head + body
    return data + _CRC.pack(crc16_ccitt_false(data))


def encode_frame(msg) -> bytes:
    """The bytes on the wire: COBS(payload) followed by the 0x00 delimiter."""
    return cobs.encode(encode_payload(msg)) + b"\x00"


# ---- decoding ------------------------------------------------------------------------------

class FrameError(ValueError):
    """A frame that must be dropped; `reason` is the DecoderCounters field it is counted under."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason


def decode_payload(payload: bytes, accept: frozenset[MsgType] | None = None):
    """Checks and parses one COBS-decoded payload; raises FrameError naming the reason."""
    minimum = _HEADER.size + _CRC.size
    if len(payload) < minimum:
        raise FrameError("bad_length", f"{len(payload)} bytes, shorter than {minimum}")
    (crc,) = _CRC.unpack_from(payload, len(payload) - _CRC.size)
    if crc != crc16_ccitt_false(payload[:-_CRC.size]):
        raise FrameError("crc_error")
    msg_type, seq, time_us = _HEADER.unpack_from(payload)
    try:
        msg_type = MsgType(msg_type)
    except ValueError:
        raise FrameError("unknown_type", f"0x{msg_type:02x}") from None
    if accept is not None and msg_type not in accept:
        raise FrameError("unexpected_type", msg_type.name)
    if len(payload) != PAYLOAD_LENGTH[msg_type]:
        raise FrameError("bad_length", f"{msg_type.name} with {len(payload)} bytes, "
                                       f"expected {PAYLOAD_LENGTH[msg_type]}")
    cls = MESSAGE_CLASSES[msg_type]
    values = cls.BODY.unpack_from(payload, _HEADER.size)
    if msg_type is MsgType.HELLO:
        return Hello(seq, time_us, *values)
    if msg_type is MsgType.INFO:
        version, joints, capabilities, _reserved, watchdog_ms, name = values
        return Info(seq, time_us, version, joints, capabilities, watchdog_ms,
                    name.rstrip(b"\x00").decode("ascii", errors="replace"))
    if msg_type is MsgType.COMMAND:
        flags = values[0]
        if flags & ~int(CommandFlag.RESET_FAULT | CommandFlag.HOLD):
            raise FrameError("bad_field", f"unknown command flags 0x{flags:02x}")
        return Command(seq, time_us, flags, tuple(values[1:]))
    ack_seq, mode, flags, faults, rx_rejected = values[:5]
    if mode > max(ArmMode):
        raise FrameError("bad_field", f"unknown mode {mode}")
    return Status(seq, time_us, ack_seq, mode, flags, faults, rx_rejected,
                  tuple(values[5:11]), tuple(values[11:17]))


HOST_ACCEPTS = frozenset({MsgType.INFO, MsgType.STATUS})
ARM_ACCEPTS = frozenset({MsgType.HELLO, MsgType.COMMAND})
_GREETINGS = frozenset({MsgType.HELLO, MsgType.INFO})


@dataclass
class DecoderCounters:
    """What a StreamDecoder has seen; every field except frames_ok, empty and lost is a rejection."""

    frames_ok: int = 0
    empty: int = 0
    oversize: int = 0
    cobs_error: int = 0
    crc_error: int = 0
    bad_length: int = 0
    unknown_type: int = 0
    unexpected_type: int = 0
    bad_field: int = 0
    duplicate: int = 0
    out_of_order: int = 0
    lost: int = 0

    REJECTIONS = ("oversize", "cobs_error", "crc_error", "bad_length", "unknown_type",
                  "unexpected_type", "bad_field", "duplicate", "out_of_order")

    @property
    def rejected(self) -> int:
        return sum(getattr(self, name) for name in self.REJECTIONS)

    def as_dict(self) -> dict[str, int]:
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values["rejected"] = self.rejected
        return values


class StreamDecoder:
    """Bytes in, accepted messages out; one per direction of a link.

    `accept` is the set of message types this end may receive (HOST_ACCEPTS or
    ARM_ACCEPTS). Sequence numbers are checked as in PROTOCOL.md §4: a greeting (HELLO or
    INFO) restarts the check; a duplicate or older COMMAND/STATUS is dropped.
    """

    def __init__(self, accept: frozenset[MsgType]):
        self.accept = accept
        self.counters = DecoderCounters()
        self._buffer = bytearray()
        self._overflow = False
        self._last_seq: int | None = None

    def reset_sequence(self) -> None:
        """Forget the last accepted seq (the next frame is accepted whatever its seq)."""
        self._last_seq = None

    def feed(self, data: bytes) -> list:
        """Consumes bytes; returns the messages completed and accepted by them, in order."""
        accepted = []
        start = 0
        while True:
            end = data.find(0, start)
            chunk = data[start:] if end < 0 else data[start:end]
            if not self._overflow:
                if len(self._buffer) + len(chunk) > MAX_ENCODED_FRAME:
                    self._overflow = True
                    self._buffer.clear()
                else:
                    self._buffer += chunk
            if end < 0:
                return accepted
            message = self._end_of_frame()
            if message is not None:
                accepted.append(message)
            start = end + 1

    def _end_of_frame(self):
        frame = bytes(self._buffer)
        self._buffer.clear()
        if self._overflow:
            self._overflow = False
            self.counters.oversize += 1
            return None
        if not frame:
            self.counters.empty += 1
            return None
        try:
            payload = cobs.decode(frame)
        except cobs.CobsError:
            self.counters.cobs_error += 1
            return None
        try:
            message = decode_payload(payload, self.accept)
            self._check_sequence(message)
        except FrameError as error:
            setattr(self.counters, error.reason, getattr(self.counters, error.reason) + 1)
            return None
        self.counters.frames_ok += 1
        return message

    def _check_sequence(self, message) -> None:
        if message.TYPE in _GREETINGS or self._last_seq is None:
            self._last_seq = message.seq
            return
        step = (message.seq - self._last_seq) % SEQ_MODULUS
        if step == 0:
            raise FrameError("duplicate", f"seq {message.seq}")
        if step >= SEQ_MODULUS // 2:
            raise FrameError("out_of_order", f"seq {message.seq} after {self._last_seq}")
        self.counters.lost += step - 1
        self._last_seq = message.seq
