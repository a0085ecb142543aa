"""The arm-side protocol state machine (PROTOCOL.md §5): the Python twin of hardware/firmware/rmini_arm.c.

It decodes host frames, keeps the mode (IDLE, TRACKING, HOLDING, FAULT), the latched
faults, the joint target and the 200 ms command watchdog, and says which frame to send
next. It does no I/O and keeps no clock: the caller passes `now_us` (the arm's µs clock,
wrapping at 2**32) and the current joint positions. The emulated arm runs it; the shared
test vectors replay the same scenario through it and through the C version.
"""

from __future__ import annotations

from dataclasses import dataclass

from rmini_drake.hardware.protocol import (
    ARM_ACCEPTS,
    NUM_JOINTS,
    PROTOCOL_VERSION,
    TIME_MODULUS,
    ArmFault,
    ArmMode,
    Capability,
    Command,
    CommandFlag,
    Hello,
    Info,
    Status,
    StatusFlag,
    StreamDecoder,
    encode_frame,
)


@dataclass(frozen=True)
class ArmConfig:
    """Joint limits [µrad], watchdog and status heartbeat [µs], capabilities, firmware name."""

    lower_urad: tuple[int, ...]
    upper_urad: tuple[int, ...]
    watchdog_us: int = 200_000
    status_interval_us: int = 50_000
    capabilities: int = 0
    firmware: str = "rmini-py"


def _elapsed(now_us: int, then_us: int) -> int:
    return (now_us - then_us) % TIME_MODULUS


class ArmFirmware:
    """Mode, faults, target and watchdog of the arm, driven by decoded frames and ticks."""

    def __init__(self, config: ArmConfig, now_us: int, position_urad):
        self.config = config
        self.decoder = StreamDecoder(ARM_ACCEPTS)
        self.mode = ArmMode.IDLE
        self.faults = 0
        self.target_urad = tuple(int(p) for p in position_urad)
        self.ack_seq = 0
        self.ack_valid = False
        self.tx_seq = 0
        self.last_command_us = now_us
        self.last_status_us = now_us
        self._info_pending = True
        self._status_pending = False
        self._booted = False

    # -- events ----------------------------------------------------------------------------

    def receive(self, data: bytes, now_us: int, position_urad) -> list:
        """Feeds received bytes; acts on every accepted message; returns them."""
        messages = self.decoder.feed(data)
        for message in messages:
            self.handle(message, now_us, position_urad)
        return messages

    def handle(self, message, now_us: int, position_urad) -> None:
        if isinstance(message, Hello):
            self.ack_valid = False
            self._info_pending = True
            return
        if not isinstance(message, Command):
            return
        self.ack_seq, self.ack_valid = message.seq, True
        self.last_command_us = now_us
        self._status_pending = True
        current = tuple(int(p) for p in position_urad)
        if message.flags & CommandFlag.RESET_FAULT:
            self.faults = 0
            self._enter(ArmMode.HOLDING, current)
        elif self.mode == ArmMode.FAULT:
            return
        elif message.flags & CommandFlag.HOLD:
            if self.mode != ArmMode.HOLDING:
                self._enter(ArmMode.HOLDING, current)
        elif self._inside_limits(message.position_urad):
            self._enter(ArmMode.TRACKING, tuple(message.position_urad))
        else:
            self._latch(ArmFault.LIMIT, current)

    def tick(self, now_us: int, position_urad) -> None:
        """Checks the watchdog; call every main-loop pass, before `receive`."""
        if (self.mode in (ArmMode.TRACKING, ArmMode.HOLDING)
                and _elapsed(now_us, self.last_command_us) >= self.config.watchdog_us):
            self._latch(ArmFault.WATCHDOG, position_urad)

    def latch_hardware_fault(self, position_urad) -> None:
        """Board code: an e-stop input or a motor-driver alarm."""
        self._latch(ArmFault.HARDWARE, position_urad)

    # -- output ----------------------------------------------------------------------------

    def next_frame(self, now_us: int, position_urad, velocity_urad_s) -> bytes | None:
        """The next frame to send (INFO if owed, else STATUS if due), or None."""
        prefix = b""
        if not self._booted:
            self._booted = True
            prefix = b"\x00"  # lets the host drop any partial frame it holds
        if self._info_pending:
            self._info_pending = False
            frame = encode_frame(Info(self._next_seq(), now_us, PROTOCOL_VERSION, NUM_JOINTS,
                                      self.config.capabilities, self.config.watchdog_us // 1000,
                                      self.config.firmware))
            return prefix + frame
        if self._status_pending or _elapsed(now_us, self.last_status_us) >= self.config.status_interval_us:
            self._status_pending = False
            self.last_status_us = now_us
            return prefix + encode_frame(self._status(now_us, position_urad, velocity_urad_s))
        return prefix or None

    def _status(self, now_us: int, position_urad, velocity_urad_s) -> Status:
        flags = StatusFlag.ACK_VALID if self.ack_valid else 0
        if self.config.capabilities & Capability.ENCODERLESS:
            flags |= StatusFlag.ESTIMATED
        return Status(self._next_seq(), now_us, self.ack_seq, int(self.mode),
                      int(flags), int(self.faults), self.decoder.counters.rejected % 65536,
                      tuple(int(p) for p in position_urad), tuple(int(v) for v in velocity_urad_s))

    # -- internals ---------------------------------------------------------------------------

    def _next_seq(self) -> int:
        seq = self.tx_seq
        self.tx_seq = (self.tx_seq + 1) % 65536
        return seq

    def _enter(self, mode: ArmMode, target) -> None:
        self.mode = mode
        self.target_urad = tuple(int(p) for p in target)

    def _latch(self, fault: ArmFault, position_urad) -> None:
        self.faults |= int(fault)
        if self.mode != ArmMode.FAULT:
            self._enter(ArmMode.FAULT, position_urad)

    def _inside_limits(self, position_urad) -> bool:
        return all(lo <= p <= hi for p, lo, hi in zip(position_urad, self.config.lower_urad,
                                                        self.config.upper_urad))
