"""The driver's end of the serial link: handshake, command framing, status decoding, link health.

`ArmLink` owns the serial port and the host-side `StreamDecoder`. It greets the arm
(HELLO until INFO), numbers and sends COMMAND frames, remembers when each was sent so an
acknowledgement (`STATUS.ack_seq`) gives the round trip, and judges the link: LINK_LOST
when the port fails (it then retries opening the device every `reopen_interval`),
ARM_SILENT when no valid STATUS arrived within `status_timeout`, LINK_SLOW when a command
stays unacknowledged longer than `max_latency`.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware.protocol import (
    HOST_ACCEPTS,
    NUM_JOINTS,
    PROTOCOL_VERSION,
    SEQ_MODULUS,
    Command,
    Hello,
    Info,
    Status,
    StatusFlag,
    StreamDecoder,
    encode_frame,
    to_micro_vector,
)
from rmini_drake.hardware.serial_port import LinkLost, SerialPort, open_serial
from rmini_drake.lcm_conventions import DriverFault


@dataclass
class LinkCounters:
    tx_frames: int = 0
    tx_dropped: int = 0  # the port's output buffer was full (the arm is not reading)
    link_losses: int = 0
    reopen_attempts: int = 0
    hellos_sent: int = 0


@dataclass(frozen=True)
class SentCommand:
    seq: int
    sent_at: float
    flags: int
    target: np.ndarray


class IncompatibleArm(RminiUserError):
    """The arm answered but speaks another protocol version or has another joint count."""


def check_info(info: Info, path: str) -> None:
    if info.protocol_version != PROTOCOL_VERSION:
        raise IncompatibleArm(f"--port {path}: the arm speaks protocol version {info.protocol_version}, "
                              f"this driver speaks {PROTOCOL_VERSION}")
    if info.num_joints != NUM_JOINTS:
        raise IncompatibleArm(f"--port {path}: joint-count mismatch: the arm reports {info.num_joints} "
                              f"joints, r_mini has {NUM_JOINTS}")


class ArmLink:
    """Serial port + protocol state of the host side."""

    def __init__(self, path: str, baud: int, status_timeout: float = 0.1, max_latency: float = 0.1,
                 reopen_interval: float = 0.5, hello_interval: float = 0.2):
        self.path, self.baud = path, baud
        self.status_timeout, self.max_latency = status_timeout, max_latency
        self.reopen_interval, self.hello_interval = reopen_interval, hello_interval
        self.port: SerialPort | None = None
        self.decoder = StreamDecoder(HOST_ACCEPTS)
        self.counters = LinkCounters()
        self.info: Info | None = None
        self.last_status: Status | None = None
        self.last_status_at: float | None = None
        self.round_trip: float | None = None
        self.sessions = 0  # INFO frames accepted: a new one means a new (or rebooted) arm session
        self.lost_reason = ""
        self._seq = 0
        self._sent: deque[SentCommand] = deque(maxlen=256)
        self._oldest_unacked: float | None = None
        self._last_hello_at = -1e9
        self._last_reopen_at = -1e9
        self._ack_window: deque[bool] = deque(maxlen=100)
        self._last_ack_seq: int | None = None
        self._arm_clock_high = 0
        self._last_arm_time: int | None = None

    # -- connection ---------------------------------------------------------------------------

    def open(self) -> None:
        """Opens the port; RminiUserError if it cannot be opened (used at start-up)."""
        self.port = open_serial(self.path, self.baud)
        self.port.write(b"\x00")
        self.info = None

    def handshake(self, timeout: float) -> Info:
        """Blocks until the arm answers a HELLO (start-up only); RminiUserError on timeout."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            now = time.monotonic()
            self.service(now)
            self.poll(now)
            if self.info is not None:
                return self.info
            if self.port is None:
                raise RminiUserError(f"--port {self.path}: the device closed during the handshake "
                                     f"({self.lost_reason})")
            time.sleep(0.005)
        rejected = self.decoder.counters.rejected
        raise RminiUserError(f"--port {self.path}: no valid reply from the arm within {timeout:g} s at "
                             f"{self.baud} baud ({rejected} frames rejected; wrong --baud, wrong port, "
                             "or the firmware is not running?)")

    def service(self, now: float) -> None:
        """Once per control period: reopen a lost port, greet an arm that has not answered."""
        if self.port is None:
            if now - self._last_reopen_at >= self.reopen_interval:
                self._last_reopen_at = now
                self.counters.reopen_attempts += 1
                try:
                    self.open()
                    self.lost_reason = ""
                except RminiUserError:
                    return
        if self.port is not None and self.info is None and now - self._last_hello_at >= self.hello_interval:
            self._last_hello_at = now
            self.counters.hellos_sent += 1
            self._write(Hello(seq=self._next_seq(), time_us=self._time_us(now)))

    def close(self) -> None:
        if self.port is not None:
            self.port.close()
            self.port = None

    def fileno(self) -> int | None:
        return None if self.port is None else self.port.fileno()

    # -- traffic --------------------------------------------------------------------------------

    def poll(self, now: float) -> list[Status]:
        """Reads what arrived; returns the accepted STATUS messages (INFO is handled here)."""
        if self.port is None:
            return []
        try:
            data = self.port.read()
        except LinkLost as error:
            self._lose(str(error))
            return []
        statuses = []
        for message in self.decoder.feed(data):
            if isinstance(message, Info):
                check_info(message, self.path)
                self.info = message
                self.sessions += 1
                self._last_ack_seq = None
                self._last_arm_time = None
            elif isinstance(message, Status):
                self._on_status(message, now)
                statuses.append(message)
        return statuses

    def send_command(self, flags: int, target: np.ndarray, now: float) -> int | None:
        """Sends one COMMAND (positions in rad); returns its seq, None if the link is not ready."""
        if self.port is None or self.info is None:
            return None
        seq = self._next_seq()
        self._write(Command(seq=seq, time_us=self._time_us(now), flags=int(flags),
                            position_urad=to_micro_vector(target)))
        if self.port is None:
            return None
        self._sent.append(SentCommand(seq, now, int(flags), np.array(target, dtype=float)))
        if self._oldest_unacked is None:
            self._oldest_unacked = now
        return seq

    def acknowledged(self, seq: int) -> SentCommand | None:
        """The sent command with this seq, if still remembered."""
        for sent in reversed(self._sent):
            if sent.seq == seq:
                return sent
        return None

    def covers(self, ack_seq: int, seq: int) -> bool:
        """True if an acknowledgement of `ack_seq` means `seq` was sent before or is it."""
        return (ack_seq - seq) % SEQ_MODULUS < SEQ_MODULUS // 2

    # -- health ---------------------------------------------------------------------------------

    def faults(self, now: float) -> int:
        if self.port is None:
            return int(DriverFault.LINK_LOST)
        bits = 0
        if (self.info is None or self.last_status_at is None
                or now - self.last_status_at > self.status_timeout):
            bits |= DriverFault.ARM_SILENT
        waited = self.unacknowledged_for(now)
        if waited is not None and waited > self.max_latency:
            bits |= DriverFault.LINK_SLOW
        return int(bits)

    def unacknowledged_for(self, now: float) -> float | None:
        """Seconds the oldest command not yet acknowledged has waited; None if all are."""
        return None if self._oldest_unacked is None else now - self._oldest_unacked

    def success_rate(self) -> float:
        return sum(self._ack_window) / len(self._ack_window) if self._ack_window else 0.0

    def arm_time_us(self, status: Status) -> int:
        """The arm's clock of a STATUS, unwrapped to 64 bits."""
        if self._last_arm_time is not None and status.time_us < self._last_arm_time - 2**31:
            self._arm_clock_high += 1
        self._last_arm_time = status.time_us
        return self._arm_clock_high * 2**32 + status.time_us

    # -- internals ------------------------------------------------------------------------------

    def _on_status(self, status: Status, now: float) -> None:
        self.last_status, self.last_status_at = status, now
        if not status.flags & StatusFlag.ACK_VALID or status.ack_seq == self._last_ack_seq:
            return
        previous, self._last_ack_seq = self._last_ack_seq, status.ack_seq
        sent = self.acknowledged(status.ack_seq)
        if sent is None:
            return
        self.round_trip = now - sent.sent_at
        skipped = 0 if previous is None else max(0, (status.ack_seq - previous) % SEQ_MODULUS - 1)
        self._ack_window.extend([False] * min(skipped, 100) + [True])
        later = [s.sent_at for s in self._sent if not self.covers(status.ack_seq, s.seq)]
        self._oldest_unacked = min(later) if later else None

    def _write(self, message) -> None:
        try:
            if self.port.write(encode_frame(message)):
                self.counters.tx_frames += 1
            else:
                self.counters.tx_dropped += 1
        except LinkLost as error:
            self._lose(str(error))

    def _lose(self, reason: str) -> None:
        self.lost_reason = reason
        self.counters.link_losses += 1
        self.close()
        self.info = None
        self._oldest_unacked = None
        self.decoder.reset_sequence()
        self._last_reopen_at = time.monotonic()

    def _next_seq(self) -> int:
        seq = self._seq
        self._seq = (self._seq + 1) % SEQ_MODULUS
        return seq

    @staticmethod
    def _time_us(now: float) -> int:
        return int(now * 1e6) % 2**32

