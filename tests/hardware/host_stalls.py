"""Evidence that the host, not the code, missed a deadline: a stall probe and a re-run rule.

The hardware tests run real processes against real deadlines (a 100 Hz driver loop, 100 ms
link timeouts, the arm's 200 ms watchdog). The driver and the emulated arm run SCHED_RR
where permitted, yet on a shared virtual machine the whole guest is sometimes not scheduled
for tens of milliseconds, or for a while runs slow; in CI that failed six rig tests at once
while the same tests passed 154 of 154 just after. No code of ours can meet a deadline while
the machine is not running it, so those failures say nothing about the code.

`python host_stalls.py` is the probe: a process at SCHED_FIFO priority 20 (above the driver
and the emulator; time-shared where that is refused) that sleeps 2 ms at a time and prints
one JSON line for every wake-up more than `REPORT_S` late. After each wake-up it also sends
one byte through a pty of its own and times its delivery: the kernel moves pty bytes in a
time-shared worker thread, which a loaded host can leave waiting while every real-time
process runs on time (CI on c52a7ca: a command to the emulated arm acknowledged 163 ms late
while the emulator's loop and the driver's both ran on time). Idle, delivery takes 0.03-0.09
ms (median); beside the README steps, up to 8-16 ms here. `HostStallWatch` runs it for the
test session and reads its lines; a hardware test that fails is run again
(pytest-rerunfailures' `flaky` marker, its condition asked after the attempt) only if the
probe saw the host stall during that attempt: one wake-up or one pty delivery at least
`STALL_S` late, or wake-up lateness summing to at least `BUSY_FRACTION` of the attempt (and
to `BUSY_FLOOR_S`). A failure without a stall fails at once; a re-run that fails fails; each
re-run is listed at the end of the session with the stall that allowed it.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import threading
import time
import tty

SLEEP_S = 0.002
REPORT_S = 0.002  # lateness below this is ordinary timer slack
STALL_S = 0.040  # a top-priority process 40 ms late: the host was not running us
BUSY_FRACTION = 0.05  # or 5 % of the attempt lost to lateness (a slowed host)
# ... and never less than half a stall in all: 5 % of a 0.2 s attempt is timer slack (a test
# failing at once was re-run in CI after 12 ms of 2-4 ms wake-ups).
BUSY_FLOOR_S = STALL_S / 2
PROBE_PRIORITY = 20
PLUGIN_NAME = "rmini_host_stalls"
RERUN_CONDITION = f"config.pluginmanager.getplugin({PLUGIN_NAME!r}).stalled_in_this_attempt()"


def probe(out=sys.stdout) -> None:
    """The probe's loop (runs until killed)."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(PROBE_PRIORITY))
        policy = "fifo"
    except (AttributeError, OSError):
        policy = "time-shared"
    out.write(json.dumps({"policy": policy}) + "\n")
    out.flush()
    master, slave = os.openpty()
    tty.setraw(slave)
    while True:
        before = time.monotonic()
        time.sleep(SLEEP_S)
        late = time.monotonic() - before - SLEEP_S
        if late >= REPORT_S:
            out.write(json.dumps({"t": before + SLEEP_S, "late": late}) + "\n")
            out.flush()
        sent = time.monotonic()
        delivery = _pty_delivery(master, slave)
        if delivery >= REPORT_S:
            out.write(json.dumps({"t": sent, "pty": delivery}) + "\n")
            out.flush()


def _pty_delivery(master: int, slave: int, timeout: float = 1.0) -> float:
    """Seconds one byte written to the pty's master takes to be readable on its slave."""
    sent = time.monotonic()
    os.write(master, b"\0")
    if select.select([slave], [], [], timeout)[0]:
        os.read(slave, 64)
    return time.monotonic() - sent


class HostStallWatch:
    """The probe as a child process, its reports, and the current test attempt's window."""

    def __init__(self):
        self.policy = "unknown"
        self._late: list[tuple[float, float]] = []  # (due time, lateness) [monotonic s, s]
        self._pty: list[tuple[float, float]] = []  # (sent, delivery time) [monotonic s, s]
        self._lock = threading.Lock()
        self._attempt_start: float | None = None
        self._verdict: bool | None = None  # the current attempt's, once asked
        self.reruns: list[str] = []
        self._process = subprocess.Popen([sys.executable, __file__], stdout=subprocess.PIPE, text=True,
                                         bufsize=1)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self._process.stdout:
            report = json.loads(line)
            with self._lock:
                if "policy" in report:
                    self.policy = report["policy"]
                elif "pty" in report:
                    self._pty.append((report["t"], report["pty"]))
                else:
                    self._late.append((report["t"], report["late"]))

    @property
    def probe_pid(self) -> int:
        return self._process.pid

    def stop(self) -> None:
        self._process.kill()
        self._process.wait(timeout=5)

    def begin_attempt(self) -> None:
        self._attempt_start, self._verdict = time.monotonic(), None

    def stall_between(self, start: float, end: float) -> tuple[float, float]:
        """(worst single lateness, total lateness) [s] the probe reported for wake-ups in [start, end];
        the worst also counts pty deliveries (not the total: a few ms of delivery is ordinary under load)."""
        with self._lock:
            late = [x for t, x in self._late if start <= t <= end]
            pty = [x for t, x in self._pty if start <= t <= end]
        return max(late + pty, default=0.0), sum(late)

    def stalled_between(self, start: float, end: float) -> bool:
        worst, total = self.stall_between(start, end)
        return worst >= STALL_S or total >= max(BUSY_FRACTION * (end - start), BUSY_FLOOR_S)

    # -- pytest hooks: this object is registered as the plugin PLUGIN_NAME ----------------------

    def stalled_in_this_attempt(self) -> bool:
        """rerunfailures' condition, asked once the attempt is over: did the host stall during it?"""
        if self._attempt_start is None:
            return False
        if self._verdict is None:  # asked for each of the attempt's reports: judge once
            time.sleep(0.05)  # the probe's last lines may still be in the pipe
            self._verdict = self.stalled_between(self._attempt_start, time.monotonic())
        return self._verdict

    def pytest_runtest_setup(self, item) -> None:
        if item.get_closest_marker("flaky") is not None:
            self.begin_attempt()

    def pytest_runtest_logreport(self, report) -> None:
        if report.outcome == "rerun" and report.when == "call":
            worst, total = self.stall_between(self._attempt_start or 0.0, time.monotonic())
            self.reruns.append(f"{report.nodeid}: host stalled {1e3 * worst:.0f} ms at worst, "
                               f"{1e3 * total:.0f} ms in all during the failed attempt")

    def pytest_terminal_summary(self, terminalreporter) -> None:
        if self.reruns:
            terminalreporter.write_sep("=", f"re-run after a host stall (probe: {self.policy})")
            for line in self.reruns:
                terminalreporter.write_line(line)


if __name__ == "__main__":
    try:
        probe()
    except (KeyboardInterrupt, BrokenPipeError):
        pass
