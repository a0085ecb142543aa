"""Real processes for tests and the benchmark: the emulated arm, the driver, LCM peers.

Everything here starts the same commands a user runs (`rmini emulate-arm --pty`,
`rmini driver`, `rmini command-peer`) as separate processes,
reads their output on background threads (so no pipe ever fills), bounds every wait in
time, and kills what it started (`stop()`, or `ProcessGroup` as a context manager).
`LcmPeer` is an in-process LCM endpoint (a DrakeLcm pumped only by explicit calls, never
inside a simulation) that publishes commands and collects status and diagnostics.
`ensure_multicast_route` adds the loopback multicast route udpm:// needs on one machine.
"""

from __future__ import annotations

import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field

from rmini_drake.hardware import lcm_bridge
from rmini_drake.lcm_conventions import COMMAND_CHANNEL, DIAG_CHANNEL, RESET_CHANNEL, STATUS_CHANNEL

PYTHON = sys.executable
_port_counter = itertools.count()


def unique_lcm_url() -> str:
    """A udpm URL on a port no other test or process of this run uses (no crosstalk)."""
    port = 20000 + (os.getpid() * 37 + next(_port_counter) * 7) % 20000
    return f"udpm://239.255.76.67:{port}?ttl=0"


def ensure_multicast_route() -> tuple[bool, str]:
    """(True, "") if udpm on loopback works, adding `224.0.0.0/4 dev lo` if needed and allowed."""
    if shutil.which("ip"):
        have = subprocess.run(["ip", "route", "show", "224.0.0.0/4"], capture_output=True, text=True)
        if have.returncode == 0 and "224.0.0.0/4" not in have.stdout:
            subprocess.run(["ip", "route", "add", "224.0.0.0/4", "dev", "lo"], capture_output=True, text=True)
    try:
        lcm_bridge.open_lcm(unique_lcm_url(), probe_timeout=1.0)
    except Exception as error:  # RminiUserError naming the problem
        return False, f"LCM udpm:// does not work on this machine ({error}); as root run: " \
                      "ip route add 224.0.0.0/4 dev lo"
    return True, ""


class ManagedProcess:
    """A child process whose stdout and stderr lines are collected on threads."""

    def __init__(self, args: list[str], name: str):
        self.name = name
        self.args = args
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     bufsize=1)
        self.stderr: list[str] = []
        self._lines: list[str] = []
        self._cursor = 0
        self._new_line = threading.Condition()
        threading.Thread(target=self._pump, args=(self.proc.stdout, self._lines), daemon=True).start()
        threading.Thread(target=self._pump, args=(self.proc.stderr, self.stderr), daemon=True).start()

    def _pump(self, stream, into: list[str]) -> None:
        for line in stream:
            with self._new_line:
                into.append(line.rstrip("\n"))
                self._new_line.notify_all()

    def wait_for_line(self, predicate, timeout: float, start: int = 0) -> tuple[int, str] | None:
        """(index, line) of the first stdout line from `start` on that satisfies predicate."""
        deadline = time.monotonic() + timeout
        with self._new_line:
            index = start
            while True:
                while index < len(self._lines):
                    if predicate(self._lines[index]):
                        return index, self._lines[index]
                    index += 1
                remaining = deadline - time.monotonic()
                if remaining <= 0 or (self.proc.poll() is not None and index >= len(self._lines)):
                    return None
                self._new_line.wait(min(remaining, 0.1))

    def next_line(self, timeout: float) -> str | None:
        """The next stdout line not yet returned by next_line."""
        found = self.wait_for_line(lambda line: True, timeout, self._cursor)
        if found is None:
            return None
        self._cursor = found[0] + 1
        return found[1]

    @property
    def output(self) -> list[str]:
        with self._new_line:
            return list(self._lines)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self) -> float:
        """SIGKILL (a crash); returns the time.monotonic() of the kill."""
        t = time.monotonic()
        if self.alive():
            self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=5)
        return t

    def stop(self, timeout: float = 3.0) -> int | None:
        """SIGTERM, then SIGKILL after `timeout`; returns the exit code."""
        if self.alive():
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)
        return self.proc.returncode

    def wait(self, timeout: float) -> int | None:
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None


def _parse_event(line: str) -> dict | None:
    try:
        event = json.loads(line)
    except json.JSONDecodeError:
        return None
    return event if isinstance(event, dict) else None


class EmulatorProcess(ManagedProcess):
    """`rmini emulate-arm --pty ...`; `path` is the pty, `events()` its JSON event lines."""

    def __init__(self, *extra: str, start_timeout: float = 20.0):
        super().__init__([PYTHON, "-m", "rmini_drake.cli", "emulate-arm", "--pty", *extra], "emulator")
        self.path = self.next_line(start_timeout)
        if not self.path or not self.path.startswith("/dev/"):
            self.stop()
            raise RuntimeError(f"the emulator did not print its pty path: {self.path!r} {self.stderr[-3:]}")

    def events(self) -> list[dict]:
        """Every event so far, in order."""
        return [e for e in (_parse_event(line) for line in self.output[1:]) if e is not None]

    def wait_for_event(self, predicate, timeout: float, after: float = -1.0) -> dict | None:
        """The first event with t > `after` that satisfies predicate, waiting up to `timeout` s."""
        def matches(line):
            event = _parse_event(line)
            return event is not None and event.get("t", 0) > after and predicate(event)
        found = self.wait_for_line(matches, timeout, start=1)
        return None if found is None else _parse_event(found[1])

    def last_stats(self) -> dict | None:
        stats = [e for e in self.events() if e.get("event") == "stats"]
        return stats[-1] if stats else None


def mode_is(mode: str):
    return lambda e: e.get("event") == "mode" and e.get("mode") == mode


class DriverProcess(ManagedProcess):
    """`rmini driver --port PATH --lcm-url URL ...`."""

    def __init__(self, port: str, lcm_url: str, *extra: str):
        super().__init__([PYTHON, "-m", "rmini_drake.cli", "driver", "--port", port, "--lcm-url", lcm_url,
                          *extra], "driver")


class PeerProcess(ManagedProcess):
    """`rmini command-peer ...`: a separate LCM command source."""

    def __init__(self, lcm_url: str, *extra: str):
        super().__init__([PYTHON, "-m", "rmini_drake.cli", "command-peer", "--lcm-url", lcm_url, *extra],
                         "peer")

    def wait_streaming(self, timeout: float) -> bool:
        """True once the peer reports that it has started streaming commands."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            line = self.next_line(max(0.0, deadline - time.monotonic()))
            if line and line.startswith("streaming"):
                return True
            if not self.alive():
                return False
        return False


@dataclass
class ReceivedStatus:
    t: float
    message: object


@dataclass
class LcmPeer:
    """An in-process LCM endpoint: publishes commands and resets, records status and diag."""

    url: str
    status_channel: str = STATUS_CHANNEL
    diag_channel: str = DIAG_CHANNEL
    command_channel: str = COMMAND_CHANNEL
    reset_channel: str = RESET_CHANNEL
    statuses: list[ReceivedStatus] = field(default_factory=list)
    diags: list[tuple[float, dict]] = field(default_factory=list)

    def __post_init__(self):
        self.lcm = lcm_bridge.open_lcm(self.url)
        self.lcm.Subscribe(self.status_channel, self._on_status)
        self.lcm.Subscribe(self.diag_channel, self._on_diag)

    def _on_status(self, data: bytes) -> None:
        self.statuses.append(ReceivedStatus(time.monotonic(), lcm_bridge.decode_status(data)))

    def _on_diag(self, data: bytes) -> None:
        self.diags.append((time.monotonic(), lcm_bridge.decode_diag(data)))

    def pump(self, duration: float = 0.0) -> None:
        """Handles LCM traffic for `duration` seconds (at least once)."""
        deadline = time.monotonic() + duration
        while True:
            self.lcm.HandleSubscriptions(1)
            if time.monotonic() >= deadline:
                return

    def publish_command(self, positions) -> None:
        self.lcm.Publish(self.command_channel, lcm_bridge.encode_command(positions))

    def publish_raw(self, data: bytes, channel: str | None = None) -> None:
        self.lcm.Publish(channel or self.command_channel, data)

    def publish_reset(self, positions) -> None:
        self.lcm.Publish(self.reset_channel, lcm_bridge.encode_command(positions))

    def wait_for_status(self, predicate=lambda s: True, timeout: float = 10.0, command=None):
        """The first status (received from now on) satisfying predicate; streams `command` meanwhile."""
        start = len(self.statuses)
        deadline = time.monotonic() + timeout
        next_send = 0.0
        while time.monotonic() < deadline:
            if command is not None and time.monotonic() >= next_send:
                self.publish_command(command)
                next_send = time.monotonic() + 0.01
            self.lcm.HandleSubscriptions(2)
            for received in self.statuses[start:]:
                if predicate(received.message):
                    return received.message
            start = len(self.statuses)
        return None

    def stream(self, command, duration: float, rate: float = 100.0) -> None:
        """Publishes `command` (a list, or a function of elapsed time) at `rate` for `duration` s."""
        t0 = time.monotonic()
        next_send = t0
        while (now := time.monotonic()) < t0 + duration:
            if now >= next_send:
                self.publish_command(command(now - t0) if callable(command) else command)
                next_send += 1.0 / rate
            self.lcm.HandleSubscriptions(1)

    def latest_status(self):
        return self.statuses[-1].message if self.statuses else None

    def latest_diag(self, after: float = -1.0) -> dict | None:
        diags = [d for t, d in self.diags if t > after]
        return diags[-1] if diags else None

    def wait_for_diag(self, predicate, timeout: float = 5.0, command=None) -> dict | None:
        start = len(self.diags)
        deadline = time.monotonic() + timeout
        next_send = 0.0
        while time.monotonic() < deadline:
            if command is not None and time.monotonic() >= next_send:
                self.publish_command(command)
                next_send = time.monotonic() + 0.01
            self.lcm.HandleSubscriptions(2)
            for _, diag in self.diags[start:]:
                if predicate(diag):
                    return diag
            start = len(self.diags)
        return None


def realtime(process: ManagedProcess) -> ManagedProcess:
    """SCHED_RR for the arm's emulator, as a board's firmware would have its own core, where
    allowed (root); as it is otherwise. On this shared 2-core machine its 1 kHz loop was
    otherwise starved past the arm's 200 ms watchdog and the step-timing bounds in CI.

    Apply it once the process has started (EmulatorProcess returns after its pty is printed).
    Not for the driver: it asks for SCHED_FIFO itself once connected (`--realtime try`), as it
    would on a cell. Set from spawn, its CPU-heavy start-up (pydrake's import) ran real-time,
    tripped the kernel's RT throttling and stalled every real-time process here ~100 ms: an
    independent SCHED_FIFO probe saw 98-105 ms gaps in 5 of 5 runs of the README steps, 0 of 7
    with the driver left to itself."""
    try:
        os.sched_setscheduler(process.proc.pid, os.SCHED_RR, os.sched_param(10))
    except (AttributeError, PermissionError, OSError):
        pass
    return process


class ProcessGroup:
    """Starts processes and guarantees they are all stopped (context manager)."""

    def __init__(self):
        self.processes: list[ManagedProcess] = []

    def add(self, process: ManagedProcess) -> ManagedProcess:
        self.processes.append(process)
        return process

    def emulator(self, *extra: str) -> EmulatorProcess:
        return self.add(realtime(EmulatorProcess(*extra)))

    def driver(self, port: str, lcm_url: str, *extra: str) -> DriverProcess:
        return self.add(DriverProcess(port, lcm_url, *extra))  # real-time by its own request

    def peer(self, lcm_url: str, *extra: str) -> PeerProcess:
        return self.add(PeerProcess(lcm_url, *extra))

    def stop_all(self) -> None:
        for process in reversed(self.processes):
            try:
                process.stop(timeout=2.0)
            except Exception:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop_all()
        return False
