"""The re-run rule of the hardware tests: only a failure during a host stall runs again.

The probe is stopped with SIGSTOP for a while, which is exactly what a host stall looks
like to it (it wakes up late). The rule itself is tested on this directory's own
conftest.py, harness.py and host_stalls.py, copied beside three small tests and run by a
second pytest: a failure during a stall is re-run and passes, a failure without one fails
at once, a test that passes runs once.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
import tty
from pathlib import Path

from host_stalls import STALL_S, HostStallWatch, _pty_delivery

HERE = Path(__file__).parent


def _wait_for_probe(watch: HostStallWatch, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while watch.policy == "unknown" and time.monotonic() < deadline:
        time.sleep(0.01)
    assert watch.policy in ("fifo", "time-shared")


def test_the_probe_reports_the_time_it_was_not_running():
    watch = HostStallWatch()
    try:
        _wait_for_probe(watch)
        start = time.monotonic()
        os.kill(watch.probe_pid, signal.SIGSTOP)
        time.sleep(0.15)
        os.kill(watch.probe_pid, signal.SIGCONT)
        time.sleep(0.1)
        worst, total = watch.stall_between(start, time.monotonic())
        # The stop shows as a late wake-up, or as a late pty delivery if it caught the probe
        # timing one (then the wake-ups' total may miss it).
        assert 0.13 <= worst <= 1.0
        assert watch.stalled_between(start, time.monotonic())
    finally:
        watch.stop()


def test_a_late_pty_delivery_is_a_stall_but_ordinary_delays_do_not_add_up_to_one():
    watch = HostStallWatch()
    try:
        watch._pty[:] = [(10.0, STALL_S)]
        assert watch.stalled_between(9.0, 12.0)
        assert not watch.stalled_between(10.5, 12.0)
        watch._pty[:] = [(10.0 + 0.01 * k, 0.003) for k in range(60)]  # 180 ms of 3 ms deliveries in 0.6 s
        assert not watch.stalled_between(9.9, 10.7)
    finally:
        watch.stop()


def test_the_pty_delivery_is_timed_and_gives_up_after_its_timeout():
    master, slave = os.openpty()
    other_master, other_slave = os.openpty()
    try:
        tty.setraw(slave)
        assert _pty_delivery(master, slave) < 0.5
        assert 0.05 <= _pty_delivery(other_master, slave, timeout=0.05) < 0.5  # nothing arrives on slave
    finally:
        for fd in (master, slave, other_master, other_slave):
            os.close(fd)


def test_a_stall_is_one_long_wake_up_or_a_busy_share_of_the_attempt():
    watch = HostStallWatch()
    try:
        watch._late[:] = [(10.0, STALL_S - 0.001), (10.5, 0.003)]
        assert not watch.stalled_between(9.0, 12.0)  # 42 ms lost in 3 s: under 5 %
        assert watch.stalled_between(9.9, 10.6)  # the same 42 ms in 0.7 s: over 5 %
        watch._late.append((11.0, STALL_S))
        assert watch.stalled_between(9.0, 12.0)
        assert not watch.stalled_between(11.5, 12.0)  # outside the window
        watch._late[:] = [(20.0 + 0.01 * k, 0.003) for k in range(4)]
        assert not watch.stalled_between(19.95, 20.15)  # 12 ms in 0.2 s: timer slack, under BUSY_FLOOR_S
        watch._late += [(20.05 + 0.01 * k, 0.003) for k in range(4)]
        assert watch.stalled_between(19.95, 20.15)  # 24 ms in 0.2 s
    finally:
        watch.stop()


INNER_TESTS = '''
import os, signal, time

ATTEMPTS = {"stalled": 0, "bug": 0, "fine": 0}


def test_fails_once_during_a_stall(procs, request):
    ATTEMPTS["stalled"] += 1
    if ATTEMPTS["stalled"] == 1:
        pid = request.config.pluginmanager.getplugin("rmini_host_stalls").probe_pid
        time.sleep(0.3)  # the probe is up
        os.kill(pid, signal.SIGSTOP)
        time.sleep(0.15)
        os.kill(pid, signal.SIGCONT)
        raise AssertionError("missed a deadline")


def test_fails_without_a_stall(procs):
    ATTEMPTS["bug"] += 1
    raise AssertionError(f"a real bug, attempt {ATTEMPTS['bug']}")


def test_passes(procs):
    ATTEMPTS["fine"] += 1
'''


def test_only_a_failure_during_a_host_stall_is_run_again(tmp_path):
    for name in ("conftest.py", "harness.py", "host_stalls.py"):
        shutil.copy(HERE / name, tmp_path / name)
    (tmp_path / "test_inner.py").write_text(INNER_TESTS)
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rA",
                          "--rootdir", str(tmp_path), str(tmp_path / "test_inner.py")],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    out = run.stdout
    assert run.returncode == 1, out
    assert "1 failed, 2 passed, 1 rerun" in out, out
    assert "FAILED test_inner.py::test_fails_without_a_stall" in out, out
    assert "AssertionError: a real bug, attempt 1" in out and "attempt 2" not in out, out  # not re-run
    assert "re-run after a host stall" in out and "test_inner.py::test_fails_once_during_a_stall: host stalled" \
        in out, out
