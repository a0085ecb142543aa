"""The r_mini driver process: LCM (Drake's Panda messages) <-> the arm's serial protocol.

Like Drake's iiwa and Panda drivers it runs in its own process with its own DrakeLcm
(no Python LCM callbacks are ever pumped inside a Drake simulation). One loop, at
`rate` Hz (100 by default):

* a STATUS from the arm is published on the status channel as soon as it arrives;
* LCM is polled every millisecond (pydrake's subscriptions queue one message only); each
  command is validated on arrival (a repeated non-zero `utime` is a republished old
  command: it does not count as fresh), and each period the driver takes the *latest* one
  (older ones are superseded), runs it through the `SafetyFilter` (start-up guard,
  clamping, jump latch, expiry, velocity step limit) and sends one COMMAND frame: a
  target, HOLD, or RESET_FAULT;
* the link's health (`ArmLink.faults`) forces HOLD when the port fails, the arm falls
  silent or acknowledgements come too late, and shows in `robot_mode` (kOther); a lost
  port is reopened every 0.5 s, and a new session (INFO) restarts the start-up guard;
* diagnostics (fault bits, counters, rates) go out on the diag channel at 10 Hz.

Start-up problems (port, baud, LCM URL, an arm that does not answer or speaks another
protocol) raise `RminiUserError`: one line, exit code 2.
"""

from __future__ import annotations

import select
import signal
import sys
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware import lcm_bridge, realtime
from rmini_drake.hardware.arm_link import ArmLink
from rmini_drake.hardware.protocol import (
    PAYLOAD_LENGTH,
    CommandFlag,
    MsgType,
    StatusFlag,
    from_micro_vector,
)
from rmini_drake.hardware.safety import Action, SafetyConfig, SafetyFilter
from rmini_drake.hardware.serial_port import baud_constant
from rmini_drake.lcm_conventions import (
    COMMAND_CHANNEL,
    DEFAULT_LCM_URL,
    DIAG_CHANNEL,
    LATCHED_FAULTS,
    LINK_FAULTS,
    RESET_CHANNEL,
    STATUS_CHANNEL,
    DriverFault,
    robot_mode,
)
from rmini_drake.robot_description import load_robot_description

# wire bytes of one STATUS frame: COBS adds one byte, plus the 0x00 delimiter
STATUS_WIRE_BYTES = PAYLOAD_LENGTH[MsgType.STATUS] + 2
# pydrake's DrakeLcm gives each subscription a queue of ONE message (a message arriving while
# one waits is dropped) and HandleSubscriptions(timeout) holds the GIL while it blocks, so
# the loop polls LCM without blocking at least this often.
LCM_POLL_PERIOD = 0.001
# Faults the log names when they appear and clear (the start-up guard and a stale command are
# ordinary states the status already tells, not faults).
LOGGED_FAULTS = LATCHED_FAULTS | LINK_FAULTS | DriverFault.BAD_COMMAND | DriverFault.RESET_PENDING


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _knob(default, help: str, *, group: str = "", kind=None):
    """A DriverConfig field that is also a command-line flag (commands/driver.py generates them)."""
    return field(default=default, metadata={"help": help, "group": group,
                                            "type": kind or type(default)})


@dataclass(frozen=True)
class DriverConfig:
    """Every knob of `rmini driver`: each field is one flag (--field-name), its default written once."""

    port: str = field(metadata={"help": "the arm's serial device, e.g. /dev/ttyACM0", "group": "", "type": str})
    baud: int = _knob(115200, "serial rate")
    lcm_url: str = _knob(DEFAULT_LCM_URL, "LCM URL")
    command_channel: str = _knob(COMMAND_CHANNEL, "lcmt_panda_command from the diagram")
    status_channel: str = _knob(STATUS_CHANNEL, "lcmt_panda_status to the diagram")
    reset_channel: str = _knob(RESET_CHANNEL, "lcmt_panda_command with the current pose: clears latched faults")
    diag_channel: str = _knob(DIAG_CHANNEL, "lcmt_drake_signal diagnostics, 10 Hz")
    rate: float = _knob(100.0, "control rate [Hz]")
    command_expiry: float = _knob(0.1, "hold when the latest command is older than this [s]", group="safety")
    startup_guard: float = _knob(0.5, "refuse commands this long after the link comes up [s]", group="safety")
    jump_threshold: float = _knob(0.3, "reject and latch a command this far from the measured pose [rad]",
                                  group="safety")
    limit_margin: float = _knob(0.05, "clamp commands this far inside the joint limits [rad]", group="safety")
    reset_tolerance: float = _knob(0.05, "a reset must name the measured pose within this [rad]", group="safety")
    status_timeout: float = _knob(0.1, "arm silent after this long without a valid STATUS [s]", group="safety")
    max_link_latency: float = _knob(0.1, "link too slow when a command is unacknowledged this long [s]",
                                    group="safety")
    connect_timeout: float = _knob(3.0, "how long to wait for the arm's first reply [s]")
    realtime: str = _knob("try", "SCHED_FIFO scheduling: try (where permitted), require, off")
    duration: float | None = _knob(None, "exit after this many seconds", kind=float)

    def check(self) -> None:
        realtime.check_policy(self.realtime)
        baud_constant(self.baud)
        lcm_bridge.validate_lcm_url(self.lcm_url)
        if not 10.0 <= self.rate <= 1000.0:
            raise RminiUserError(f"--rate {self.rate:g}: must be between 10 and 1000 Hz")
        needed = self.rate * STATUS_WIRE_BYTES * 10
        if needed > self.baud:
            raise RminiUserError(f"--rate {self.rate:g} at --baud {self.baud}: one STATUS per command needs "
                                 f"{needed:.0f} baud (raise --baud or lower --rate)")
        for name in ("command_expiry", "jump_threshold", "reset_tolerance", "status_timeout",
                     "max_link_latency", "connect_timeout"):
            if not getattr(self, name) > 0:
                raise RminiUserError(f"--{name.replace('_', '-')} must be positive")
        for name in ("startup_guard", "limit_margin"):
            if not getattr(self, name) >= 0:
                raise RminiUserError(f"--{name.replace('_', '-')} must not be negative")
        channels = [self.command_channel, self.status_channel, self.reset_channel, self.diag_channel]
        if len(set(channels)) != len(channels) or not all(channels):
            raise RminiUserError("the command, status, reset and diag channels must be distinct "
                                 "and non-empty")


class RateMeter:
    """Events per second over a sliding one-second window."""

    def __init__(self, window: float = 1.0):
        self.window = window
        self._times: deque[float] = deque()

    def tick(self, now: float) -> None:
        self._times.append(now)

    def rate(self, now: float) -> float:
        while self._times and self._times[0] < now - self.window:
            self._times.popleft()
        return len(self._times) / self.window


class Driver:
    """The bridge. `run()` returns when stopped by a signal or after `duration`."""

    def __init__(self, config: DriverConfig, lcm, link: ArmLink, log=_stderr):
        self.config = config
        self.log = log
        self.lcm = lcm
        self.link = link
        description = load_robot_description()
        self.safety = SafetyFilter(SafetyConfig(
            lower=description.lower_limits, upper=description.upper_limits,
            velocity_limits=description.velocity_limits, period=1.0 / config.rate,
            limit_margin=config.limit_margin, jump_threshold=config.jump_threshold,
            command_expiry=config.command_expiry, startup_guard=config.startup_guard,
            reset_tolerance=config.reset_tolerance))
        self.loop_meter, self.status_meter = RateMeter(), RateMeter()
        self.loop_overruns = 0
        self._lateness: deque[float] = deque(maxlen=int(config.rate))  # the last second of ticks
        self._stop = False
        self._reset_seq: int | None = None
        self._session = link.sessions
        self._last_command_utime = 0
        self._last_diag = self._last_status_published = -1e9
        self._robot_utime = 0
        self._link_faults = 0
        self._logged_faults = 0
        self._started = time.monotonic()
        self._velocity = np.zeros(6)
        lcm.Subscribe(config.command_channel, self._on_command)
        lcm.Subscribe(config.reset_channel, self._on_reset)

    # -- LCM callbacks (run inside HandleSubscriptions, in this process's loop) -------------------

    def _on_command(self, data: bytes) -> None:
        command = lcm_bridge.decode_command(data)
        if command.problem:
            self.safety.reject_malformed(command.problem)
            return
        if command.utime and command.utime == self._last_command_utime:
            # LcmPublisherSystem republishes its last message every period; a diagram that has
            # nothing new keeps utime still (as the hardware station does while faulted).
            self.safety.counters.commands_repeated += 1
            return
        self._last_command_utime = command.utime
        self.safety.offer_command(command.positions, time.monotonic())

    def _on_reset(self, data: bytes) -> None:
        command = lcm_bridge.decode_command(data)
        if command.problem:
            self.safety.counters.resets_rejected += 1
            return
        self.safety.offer_reset(command.positions, time.monotonic())

    # -- the loop ---------------------------------------------------------------------------------

    def run(self) -> int:
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, self._request_stop)
        period = 1.0 / self.config.rate
        start = next_tick = time.monotonic()
        try:
            while not self._stop:
                now = time.monotonic()
                if self.config.duration is not None and now - start >= self.config.duration:
                    break
                self._wait_for_serial(min(next_tick - now, LCM_POLL_PERIOD))
                now = time.monotonic()
                statuses = self.link.poll(now)
                if self.link.sessions != self._session:  # reconnected, or the arm rebooted
                    if self._session:
                        self.safety.restart_session()
                    self._session = self.link.sessions
                for status in statuses:
                    self._on_status(status, now)
                self.lcm.HandleSubscriptions(0)
                if now >= next_tick:
                    self._lateness.append(now - next_tick)
                    self._control_step(now)
                    next_tick += period
                    if next_tick < now:  # fell behind by more than a period: do not burst
                        self.loop_overruns += 1
                        next_tick = now + period
        finally:
            self._shutdown()
        return 0

    def _wait_for_serial(self, timeout: float) -> None:
        fd = self.link.fileno()
        timeout = max(0.0, timeout)
        if fd is None:
            time.sleep(timeout)
            return
        try:
            select.select([fd], [], [], timeout)
        except (OSError, ValueError):
            time.sleep(timeout)

    def _on_status(self, status, now: float) -> None:
        measured = np.array(from_micro_vector(status.position_urad))
        self._velocity = np.array(from_micro_vector(status.velocity_urad_s))
        self.safety.on_status(measured, status.faults, now)
        if (self._reset_seq is not None and status.flags & StatusFlag.ACK_VALID
                and self.link.covers(status.ack_seq, self._reset_seq) and status.faults == 0):
            self.safety.on_reset_confirmed()
            self._reset_seq = None
        self.status_meter.tick(now)
        self._publish_status(now, status)

    def _control_step(self, now: float) -> None:
        self.loop_meter.tick(now)
        self.lcm.HandleSubscriptions(0)  # the filter keeps the latest command
        self.link.service(now)
        link_faults = self.link.faults(now)
        decision = self.safety.decide(now, link_ok=not link_faults)
        if decision.action is Action.TRACK:
            self.link.send_command(0, decision.target, now)
        elif decision.action is Action.HOLD:
            self.link.send_command(int(CommandFlag.HOLD), decision.target, now)
        elif decision.action is Action.RESET:
            seq = self.link.send_command(int(CommandFlag.RESET_FAULT), decision.target, now)
            if self._reset_seq is None:
                self._reset_seq = seq
        if self._reset_seq is not None and not self.safety.faults(now) & DriverFault.RESET_PENDING:
            self._reset_seq = None  # confirmed or timed out
        # Writing the command can itself find the port gone: judge the link again, so that a loss
        # found while writing is told in this step's status, not first in a diag.
        link_faults = self.link.faults(now)
        news = link_faults & ~self._link_faults  # a link fault that just appeared: say so at once
        self._link_faults = link_faults
        if link_faults and self.safety.measured is not None and (
                news or now - self._last_status_published >= 0.05):
            self._publish_status(now, None)  # and while no STATUS arrives, every 50 ms
        if now - self._last_diag >= 0.1:
            self._last_diag = now
            self._publish_diag(now)
        self._log_fault_changes(now)

    def _log_fault_changes(self, now: float) -> None:
        """One line when a fault appears or clears, naming it and, where known, why."""
        bits = self.fault_bits(now) & LOGGED_FAULTS
        raised, cleared = bits & ~self._logged_faults, self._logged_faults & ~bits
        self._logged_faults = bits
        for change, verb in ((raised, "fault"), (cleared, "cleared")):
            if not change:
                continue
            why = []
            if verb == "fault" and change & DriverFault.JUMP and self.safety.jump_detail:
                why.append(self.safety.jump_detail)
            if verb == "fault" and change & DriverFault.ARM_SILENT and self.link.last_status_at is not None:
                why.append(f"no valid STATUS for {1e3 * (now - self.link.last_status_at):.0f} ms")
            if verb == "fault" and change & DriverFault.LINK_SLOW:
                why.append(self._link_slow_detail(now))
            if verb == "fault" and change & DriverFault.ARM_FAULT:
                why.append(f"arm fault bits 0x{self.safety.arm_faults:x}")
            names = "|".join(flag.name for flag in DriverFault if change & flag)
            self.log(f"rmini driver: {now - self._started:.3f} s: {verb} {names}"
                     + (f" ({'; '.join(why)})" if why else ""))

    def _link_slow_detail(self, now: float) -> str:
        """How late the acknowledgement is, and whether the arm is silent or answering without it."""
        waited = self.link.unacknowledged_for(now) or 0.0
        detail = f"a command unacknowledged for {1e3 * waited:.0f} ms"
        if self.link.last_status_at is not None:
            detail += f"; the arm's last STATUS came {1e3 * (now - self.link.last_status_at):.0f} ms ago"
        return detail

    # -- publishing -------------------------------------------------------------------------------

    def fault_bits(self, now: float) -> int:
        return self.safety.faults(now) | self.link.faults(now)

    def _publish_status(self, now: float, status) -> None:
        measured = self.safety.measured
        faults = self.fault_bits(now)
        desired = measured
        unreachable = faults & (DriverFault.LINK_LOST | DriverFault.ARM_SILENT)
        velocity = np.zeros(6) if unreachable else self._velocity
        if status is not None:
            self._robot_utime = self.link.arm_time_us(status)
            if status.flags & StatusFlag.ACK_VALID:
                sent = self.link.acknowledged(status.ack_seq)
                if sent is not None:
                    desired = sent.target
        self.lcm.Publish(self.config.status_channel, lcm_bridge.encode_status(
            utime=int(time.time() * 1e6), position=measured, velocity=velocity, position_desired=desired,
            robot_mode=robot_mode(faults, self.safety.tracking), robot_utime=self._robot_utime,
            success_rate=self.link.success_rate()))
        self._last_status_published = now

    def diagnostics(self, now: float) -> dict:
        faults = self.fault_bits(now)
        status = self.link.last_status
        d = self.link.decoder.counters
        values = {
            "fault_bits": faults, "arm_faults": status.faults if status else 0,
            "arm_mode": status.mode if status else -1,
            "encoderless": bool(status and status.flags & StatusFlag.ESTIMATED),
            "link_up": not self.link.faults(now), "robot_mode": int(robot_mode(faults, self.safety.tracking)),
            "loop_rate_hz": self.loop_meter.rate(now), "status_rate_hz": self.status_meter.rate(now),
            "round_trip_ms": 1e3 * self.link.round_trip if self.link.round_trip is not None else -1.0,
            "command_success_rate": self.link.success_rate(),
            "frames_ok": d.frames_ok, "frames_rejected": d.rejected, "frames_lost": d.lost,
            "arm_rx_rejected": status.rx_rejected if status else 0,
            "tx_frames": self.link.counters.tx_frames, "tx_dropped": self.link.counters.tx_dropped,
            "link_losses": self.link.counters.link_losses, "loop_overruns": self.loop_overruns,
            "tick_late_max_ms": 1e3 * max(self._lateness, default=0.0),
        }
        for name in d.REJECTIONS:
            values.setdefault(name, getattr(d, name))
        values.update(vars(self.safety.counters))
        return values

    def _publish_diag(self, now: float) -> None:
        self.lcm.Publish(self.config.diag_channel, lcm_bridge.encode_diag(self.diagnostics(now),
                                                                          int(time.time() * 1e6)))

    def _shutdown(self) -> None:
        """Stop the arm before leaving: a last HOLD (its watchdog then latches, as it should)."""
        if self.safety.measured is not None:
            self.link.send_command(int(CommandFlag.HOLD), self.safety.measured, time.monotonic())
        self.link.close()

    def _request_stop(self, signum, frame) -> None:
        self._stop = True


def connect(config: DriverConfig):
    """Checks the configuration, opens LCM and the port, and greets the arm; RminiUserError on failure."""
    config.check()
    lcm = lcm_bridge.open_lcm(config.lcm_url)
    link = ArmLink(config.port, config.baud, status_timeout=config.status_timeout,
                   max_latency=config.max_link_latency)
    link.open()
    try:
        info = link.handshake(config.connect_timeout)
    except BaseException:
        link.close()
        raise
    return lcm, link, info


def run_driver(config: DriverConfig, announce=print) -> int:
    lcm, link, info = connect(config)
    try:
        scheduling = realtime.request_realtime(config.realtime)
    except BaseException:
        link.close()
        raise
    announce(f"rmini driver: {config.port} at {config.baud} baud, arm firmware {info.firmware!r} "
             f"(protocol {info.protocol_version}, {info.num_joints} joints, watchdog {info.watchdog_ms} ms"
             f"{', encoderless' if info.capabilities & 1 else ''}); LCM {config.lcm_url}: "
             f"{config.command_channel} -> arm -> {config.status_channel} at {config.rate:g} Hz; {scheduling}")
    return Driver(config, lcm, link).run()
