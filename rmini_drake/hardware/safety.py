"""The driver's command safety filter: what to send the arm each control period.

Pure logic with explicit times (no I/O, no clock), so every rule can be tested alone:
* commands are refused during a start-up guard after the first arm status;
* a command is clamped into the joint limits minus a margin;
* a command farther than `jump_threshold` from the measured pose is rejected and latches
  JUMP, which clears only on a reset at the current pose (within `reset_tolerance`);
* while the arm reports a latched fault, commands are refused;
* a command older than `command_expiry` makes the arm hold;
* each period the target moves at most velocity limit x period toward the command.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from rmini_drake.lcm_conventions import DriverFault


@dataclass(frozen=True)
class SafetyConfig:
    lower: np.ndarray  # joint limits [rad]
    upper: np.ndarray
    velocity_limits: np.ndarray  # [rad/s]
    period: float = 0.01  # control period [s]
    limit_margin: float = 0.05  # [rad] kept clear of each limit
    jump_threshold: float = 0.3  # [rad] largest accepted distance from the measured pose
    command_expiry: float = 0.1  # [s]
    startup_guard: float = 0.5  # [s] after the first arm status
    reset_tolerance: float = 0.05  # [rad] a reset must name the current pose this closely
    reset_timeout: float = 0.5  # [s] to wait for the arm to confirm a reset


class Action(enum.Enum):
    NOTHING = "nothing"  # no arm status yet: nothing sensible to send
    TRACK = "track"
    HOLD = "hold"
    RESET = "reset"


@dataclass(frozen=True)
class Decision:
    action: Action
    target: np.ndarray | None = None  # [rad]; for HOLD and RESET the current measured pose


@dataclass
class SafetyCounters:
    commands_received: int = 0
    commands_accepted: int = 0
    rejected_startup: int = 0
    rejected_faulted: int = 0
    rejected_jump: int = 0
    rejected_joint_count: int = 0
    rejected_control_mode: int = 0
    rejected_non_finite: int = 0
    rejected_malformed: int = 0
    commands_repeated: int = 0  # republished with the same utime: not fresh
    commands_clamped: int = 0
    commands_expired: int = 0
    resets_accepted: int = 0
    resets_rejected: int = 0
    resets_failed: int = 0


@dataclass
class _Command:
    target: np.ndarray
    received_at: float


@dataclass
class SafetyFilter:
    """Turns the latest command, the measured pose and the fault state into a Decision."""

    config: SafetyConfig
    counters: SafetyCounters = field(default_factory=SafetyCounters)

    def __post_init__(self):
        margin = self.config.limit_margin
        self._lower = np.asarray(self.config.lower, dtype=float) + margin
        self._upper = np.asarray(self.config.upper, dtype=float) - margin
        self._max_step = np.asarray(self.config.velocity_limits, dtype=float) * self.config.period
        self.measured: np.ndarray | None = None
        self.arm_faults = 0
        self.first_status_at: float | None = None
        self.jump_latched = False
        self.jump_detail = ""  # why the latch was set, for the driver's log
        self.bad_command = False
        self.tracking = False
        self._latest: _Command | None = None
        self._last_target: np.ndarray | None = None
        self._reset_requested = False
        self._reset_sent_at: float | None = None
        self._was_fresh = False

    # -- inputs ----------------------------------------------------------------------------

    def on_status(self, measured, arm_faults: int, now: float) -> None:
        self.measured = np.asarray(measured, dtype=float)
        self.arm_faults = int(arm_faults)
        if self.first_status_at is None:
            self.first_status_at = now

    def restart_session(self) -> None:
        """The arm (re)connected or rebooted: start the guard again and forget older commands."""
        self.first_status_at = None
        self._latest = None
        self._last_target = None

    def on_reset_confirmed(self) -> None:
        """The arm acknowledged the RESET_FAULT command and reports no fault."""
        self._reset_sent_at = None

    def offer_command(self, positions, now: float) -> str | None:
        """Validates a command on arrival; returns the rejection reason (counted) or None."""
        self.counters.commands_received += 1
        if self._in_startup_guard(now):
            return self._reject("startup")
        if self._latched() or self._reset_sent_at is not None or self._reset_requested:
            return self._reject("faulted")
        q = np.asarray(positions, dtype=float)
        clamped = np.clip(q, self._lower, self._upper)
        if np.any(clamped != q):
            self.counters.commands_clamped += 1
        distance = np.abs(clamped - self.measured)
        if np.max(distance) > self.config.jump_threshold:
            joint = int(np.argmax(distance))
            self.jump_detail = (f"joint {joint + 1} commanded {distance[joint]:.3f} rad from the measured pose "
                                f"(limit {self.config.jump_threshold:g})")
            self.jump_latched = True
            self._latest = None
            return self._reject("jump")
        self.counters.commands_accepted += 1
        self.bad_command = False
        self._latest = _Command(clamped, now)
        return None

    def reject_malformed(self, reason: str) -> None:
        """A command that could not be used: 'joint_count', 'control_mode', 'non_finite', 'malformed'."""
        self.counters.commands_received += 1
        self.bad_command = True
        self._reject(reason)

    def offer_reset(self, positions, now: float) -> str | None:
        """A reset names the current pose; returns the rejection reason or None."""
        if self.measured is None:
            self.counters.resets_rejected += 1
            return "no arm status yet"
        q = np.asarray(positions, dtype=float)
        if q.shape != self.measured.shape or not np.all(np.isfinite(q)):
            self.counters.resets_rejected += 1
            return "malformed reset"
        distance = float(np.max(np.abs(q - self.measured)))
        if distance > self.config.reset_tolerance:
            self.counters.resets_rejected += 1
            return f"reset pose is {distance:.3f} rad from the measured pose"
        self.counters.resets_accepted += 1
        self.jump_latched = False
        self.bad_command = False
        self._latest = None
        self._last_target = None
        self._reset_requested = True
        return None

    # -- output ----------------------------------------------------------------------------

    def decide(self, now: float, link_ok: bool = True) -> Decision:
        """What to send this period. `link_ok=False` (link lost, silent or slow) forces a hold."""
        self.tracking = False
        if self.measured is None:
            return Decision(Action.NOTHING)
        hold = Decision(Action.HOLD, self.measured.copy())
        if self._reset_requested:
            self._reset_requested = False
            self._reset_sent_at = now
        if self._reset_sent_at is not None:
            if now - self._reset_sent_at > self.config.reset_timeout:
                self._reset_sent_at = None
                self.counters.resets_failed += 1
            else:
                return Decision(Action.RESET, self.measured.copy())  # resent until confirmed
        fresh = self._latest is not None and now - self._latest.received_at <= self.config.command_expiry
        if self._was_fresh and not fresh:
            self.counters.commands_expired += 1
        self._was_fresh = fresh
        if not link_ok or not fresh or self._latched() or self._in_startup_guard(now):
            self._last_target = None  # resume from the measured pose, not from a stale target
            return hold
        base = self.measured if self._last_target is None else self._last_target
        target = base + np.clip(self._latest.target - base, -self._max_step, self._max_step)
        self._last_target = target
        self.tracking = True
        return Decision(Action.TRACK, target)

    def faults(self, now: float) -> int:
        bits = 0
        if self._in_startup_guard(now):
            bits |= DriverFault.STARTUP_GUARD
        if self._latest is None or now - self._latest.received_at > self.config.command_expiry:
            bits |= DriverFault.COMMAND_STALE
        if self.bad_command:
            bits |= DriverFault.BAD_COMMAND
        if self.jump_latched:
            bits |= DriverFault.JUMP
        if self.arm_faults:
            bits |= DriverFault.ARM_FAULT
        if self._reset_requested or self._reset_sent_at is not None:
            bits |= DriverFault.RESET_PENDING
        return int(bits)

    # -- internals ---------------------------------------------------------------------------

    def _in_startup_guard(self, now: float) -> bool:
        return self.first_status_at is None or now - self.first_status_at < self.config.startup_guard

    def _latched(self) -> bool:
        return self.jump_latched or bool(self.arm_faults)

    def _reject(self, reason: str) -> str:
        name = f"rejected_{reason}"
        setattr(self.counters, name, getattr(self.counters, name) + 1)
        return reason
