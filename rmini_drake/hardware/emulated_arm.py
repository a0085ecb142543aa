"""An emulated r_mini microcontroller on a pseudo-terminal, for tests and benchmarks.

`EmulatedArm` opens a pty (os.openpty) and behaves like the arm's board: it runs the
protocol state machine (`arm_firmware.ArmFirmware`, the Python twin of the C reference,
with its 200 ms watchdog), first-order velocity-limited joints (`joint_model`), a UART
paced at the configured baud, and optional seeded link faults (`fault_injection`): frame
drops, duplicates, bit flips, a fixed delay, a freeze of the whole board, and a
disconnect (the pty closes, as a USB cable pulled out). If the host configures a
different baud on the pty, every byte is garbled, as on a real mismatched UART.

Output on stdout: the first line is the pty's slave path (open it as the arm's serial
port); every later line is a JSON event: {"event": "mode", ...} on each change of mode
or faults, "hello", "freeze", "unfreeze", "baud_mismatch", "disconnect", and a "stats"
line every `stats_interval` seconds and at exit. Times `t` are time.monotonic() (the
system-wide monotonic clock, comparable across processes). Fault times are counted
from the first HELLO the arm receives, so they do not depend on how fast the host starts.
"""

from __future__ import annotations

import json
import math
import os
import random
import select
import signal
import sys
import time
from collections import deque
from dataclasses import dataclass, field

from rmini_drake.hardware.arm_firmware import ArmConfig, ArmFirmware
from rmini_drake.hardware.fault_injection import FrameMangler, FrameSplitter, LinkFaults
from rmini_drake.hardware.joint_model import JointModel
from rmini_drake.hardware.protocol import (
    ArmMode,
    Capability,
    Hello,
    fault_names,
    from_micro_vector,
    to_micro_vector,
)
from rmini_drake.hardware.serial_port import baud_of, configure_raw
from rmini_drake.robot_description import RobotDescription

LOOP_PERIOD = 1e-3
# A pass of the loop that starts this long after the previous one is told as a `loop_stall`
# event: a real board never stalls, so a stall is the host machine's (a test's failure on a
# late acknowledgement can then be laid at the emulator's door, not the driver's).
LOOP_STALL_S = 0.03


@dataclass(frozen=True)
class EmulatorConfig:
    """Everything that defines one emulated arm; see `rmini emulate-arm --help`."""

    initial_position: tuple[float, ...]
    baud: int = 115200
    watchdog_ms: int = 200
    tau: float = 0.05
    encoderless: bool = False
    encoder_counts: int = 16384
    faults: LinkFaults = field(default_factory=LinkFaults)
    freeze_after: float | None = None
    freeze_for: float = math.inf
    disconnect_after: float | None = None
    duration: float | None = None
    seed: int = 0
    stats_interval: float = 1.0


class PacedLine:
    """A UART at `baud` (8N1: 10 bits per byte): a byte arrives one byte-time after it starts."""

    def __init__(self, baud: int):
        self.bytes_per_second = baud / 10.0
        self._chunks: deque[list] = deque()  # [start time of the first byte, bytearray]
        self._busy_until = 0.0

    def push(self, data: bytes, now: float) -> None:
        if not data:
            return
        start = max(now, self._busy_until)
        self._busy_until = start + len(data) / self.bytes_per_second
        self._chunks.append([start, bytearray(data)])

    def pop(self, now: float) -> bytes:
        """The bytes that have finished arriving by `now`."""
        out = bytearray()
        while self._chunks:
            chunk = self._chunks[0]
            done = min(len(chunk[1]), int((now - chunk[0]) * self.bytes_per_second))
            if done <= 0:
                break
            out += chunk[1][:done]
            del chunk[1][:done]
            chunk[0] += done / self.bytes_per_second
            if chunk[1]:
                break
            self._chunks.popleft()
        return bytes(out)


class EventLog:
    """JSON lines on a stream, flushed at once (tests read them while the arm runs)."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stdout

    def line(self, text: str) -> None:
        self.stream.write(text + "\n")
        self.stream.flush()

    def event(self, name: str, **values) -> None:
        self.line(json.dumps({"event": name, "t": round(time.monotonic(), 6), **values}))


class EmulatedArm:
    """The emulated board: pty I/O, firmware state machine, joints and injected faults."""

    def __init__(self, config: EmulatorConfig, description: RobotDescription, events: EventLog | None = None):
        self.config = config
        self.events = events or EventLog()
        self.rng = random.Random(config.seed)
        self.joints = JointModel(config.initial_position, description.velocity_limits, config.tau,
                                 0 if config.encoderless else config.encoder_counts)
        self.arm_config = ArmConfig(
            lower_urad=to_micro_vector(description.lower_limits),
            upper_urad=to_micro_vector(description.upper_limits),
            watchdog_us=config.watchdog_ms * 1000,
            capabilities=int(Capability.ENCODERLESS) if config.encoderless else 0,
            firmware="emulator")
        self.master, self._slave = os.openpty()
        configure_raw(self._slave, config.baud)
        os.set_blocking(self.master, False)
        self.slave_path = os.ttyname(self._slave)
        self.rx_line, self.tx_line = PacedLine(config.baud), PacedLine(config.baud)
        self.rx_split, self.tx_split = FrameSplitter(), FrameSplitter()
        self.rx_faults = FrameMangler(config.faults, random.Random(self.rng.random()))
        self.tx_faults = FrameMangler(config.faults, random.Random(self.rng.random()))
        self.rx_corrupted_accepted = 0
        self.tx_frames = 0
        self.connected_at: float | None = None
        self.baud_mismatch = False
        self._stop = False
        self._frozen = False
        self._pending_corrupt = False
        self._reported = None
        self._start = time.monotonic()
        self.loop_stalls = 0
        self.loop_stall_max_s = 0.0
        self.firmware = ArmFirmware(self.arm_config, 0, self._position_urad())

    # -- public ----------------------------------------------------------------------------

    def run(self) -> int:
        """The board's main loop, until SIGTERM/SIGINT, the duration, or the disconnect."""
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, self._request_stop)
        last_physics = last_stats = last_pass = time.monotonic()
        asleep = 0.0
        reason = "signal"
        try:
            while not self._stop:
                now = time.monotonic()
                if now - last_pass > LOOP_STALL_S:
                    self._tell_stall(now - last_pass, asleep)
                last_pass = now
                if self.config.duration is not None and now - self._start >= self.config.duration:
                    reason = "duration"
                    break
                since_hello = None if self.connected_at is None else now - self.connected_at
                if (since_hello is not None and self.config.disconnect_after is not None
                        and since_hello >= self.config.disconnect_after):
                    self.events.event("disconnect", after=round(since_hello, 6))
                    reason = "disconnect"
                    break
                if self._is_frozen(since_hello):
                    time.sleep(LOOP_PERIOD)
                    last_physics = last_pass = time.monotonic()  # a frozen board does not step its motors
                    continue
                self.joints.step(from_micro_vector(self.firmware.target_urad), now - last_physics)
                last_physics = now
                self._step(now)
                if now - last_stats >= self.config.stats_interval:
                    last_stats = now
                    self.events.event("stats", **self.stats())
                asleep = self._wait(now)
        finally:
            self.events.event("stats", reason=reason, **self.stats())
            self.close()
        return 0

    def stats(self) -> dict:
        return {"mode": ArmMode(self.firmware.mode).name.lower(), "faults": fault_names(self.firmware.faults),
                "rx": self.firmware.decoder.counters.as_dict(),
                "rx_injected": vars(self.rx_faults.counters).copy(),
                "tx_injected": vars(self.tx_faults.counters).copy(),
                "rx_corrupted_accepted": self.rx_corrupted_accepted, "tx_frames": self.tx_frames,
                "loop_stalls": self.loop_stalls, "loop_stall_max_ms": round(1e3 * self.loop_stall_max_s, 1),
                "position": [round(q, 6) for q in self.joints.q]}

    def close(self) -> None:
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
        self.master = self._slave = -1

    # -- one pass of the main loop ------------------------------------------------------------

    def _clock_us(self, now: float) -> int:
        return int((now - self._start) * 1e6) % 2**32

    def _position_urad(self):
        return to_micro_vector(self.joints.measured_position())

    def _step(self, now: float) -> None:
        now_us = self._clock_us(now)
        position = self._position_urad()
        self.firmware.tick(now_us, position)  # the watchdog first, as the firmware does
        self._read(now)
        for frame in self.rx_split.feed(self.rx_line.pop(now)):
            self.rx_faults.push(frame, now)
        for frame, corrupted in self.rx_faults.pop_due(now):
            self._receive(frame, corrupted, now, now_us, position)
        self._report_mode(now_us)
        out = self.firmware.next_frame(now_us, position, to_micro_vector(self.joints.v))
        if out:
            for frame in self.tx_split.feed(out):
                self.tx_frames += 1
                self.tx_faults.push(frame, now)
        for frame, _ in self.tx_faults.pop_due(now):
            self.tx_line.push(frame, now)
        self._write(self.tx_line.pop(now))

    def _receive(self, frame: bytes, corrupted: bool, now: float, now_us: int, position) -> None:
        tainted = corrupted or self._pending_corrupt
        self._pending_corrupt = corrupted and not frame.endswith(b"\x00")  # its delimiter was hit
        messages = self.firmware.receive(frame, now_us, position)
        if tainted and messages:
            self.rx_corrupted_accepted += len(messages)
        if any(isinstance(m, Hello) for m in messages) and self.connected_at is None:
            self.connected_at = now
            self.events.event("hello")

    def _read(self, now: float) -> None:
        try:
            data = os.read(self.master, 4096)
        except (BlockingIOError, OSError):
            return  # nothing waiting (EIO: no host has the port open)
        if self._check_baud():
            data = self._garble(data)
        self.rx_line.push(data, now)

    def _write(self, data: bytes) -> None:
        if not data:
            return
        if self._check_baud():  # checked at the moment of sending, as a real UART mismatch would bite
            data = self._garble(data)
        try:
            os.write(self.master, data)
        except OSError:
            pass  # nobody is reading: a UART sends into the void

    def _wait(self, now: float) -> float:
        """Waits out the rest of the period (or until the host writes); returns the seconds it took."""
        began = time.monotonic()
        timeout = LOOP_PERIOD - (began - now)
        if timeout > 0:
            try:
                select.select([self.master], [], [], timeout)
            except (OSError, ValueError):
                time.sleep(timeout)
        return time.monotonic() - began

    def _tell_stall(self, gap: float, asleep: float) -> None:
        """A loop pass started `gap` s after the previous; `asleep` of it was the wait for at most
        one period, so asleep close to gap means the process was not scheduled in time."""
        self.loop_stalls += 1
        self.loop_stall_max_s = max(self.loop_stall_max_s, gap)
        self.events.event("loop_stall", ms=round(1e3 * gap, 1), asleep_ms=round(1e3 * asleep, 1))

    # -- faults ---------------------------------------------------------------------------------

    def _is_frozen(self, since_hello: float | None) -> bool:
        c = self.config
        frozen = (since_hello is not None and c.freeze_after is not None
                  and c.freeze_after <= since_hello < c.freeze_after + c.freeze_for)
        if frozen != self._frozen:
            self._frozen = frozen
            self.events.event("freeze" if frozen else "unfreeze")
        return frozen

    def _check_baud(self) -> bool:
        """True while the host's end of the pty is set to another baud than the arm's."""
        try:
            host_baud = baud_of(self.master)
        except OSError:
            return self.baud_mismatch
        mismatch = host_baud is not None and host_baud != self.config.baud
        if mismatch != self.baud_mismatch:
            self.baud_mismatch = mismatch
            self.events.event("baud_mismatch" if mismatch else "baud_match", host_baud=host_baud,
                              arm_baud=self.config.baud)
        return mismatch

    def _garble(self, data: bytes) -> bytes:
        return bytes(self.rng.randrange(256) for _ in data)

    def _report_mode(self, now_us: int) -> None:
        state = (int(self.firmware.mode), self.firmware.faults)
        if state != self._reported:
            self._reported = state
            since_command = ((now_us - self.firmware.last_command_us) % 2**32) / 1000.0
            self.events.event("mode", mode=ArmMode(state[0]).name.lower(), faults=fault_names(state[1]),
                              arm_us=now_us, since_command_ms=round(since_command, 3),
                              position=[round(q, 6) for q in self.joints.q])

    def _request_stop(self, signum, frame) -> None:
        self._stop = True
