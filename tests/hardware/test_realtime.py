"""The driver's real-time scheduling request (rmini_drake/hardware/realtime.py)."""

import os
import subprocess
import sys

import pytest
from test_driver_cli import assert_one_line_error, run_driver

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware.realtime import FIFO_PRIORITY, request_realtime


def _refused(priority):
    raise PermissionError(1, "Operation not permitted")


def test_try_runs_time_shared_and_says_why_when_fifo_is_refused():
    got = request_realtime("try", set_fifo=_refused)
    assert got.startswith("time-shared") and "Operation not permitted" in got


def test_require_refuses_to_run_without_fifo_and_says_how_to_get_it():
    with pytest.raises(RminiUserError, match=r"--realtime require: SCHED_FIFO was refused .*CAP_SYS_NICE"):
        request_realtime("require", set_fifo=_refused)


def test_off_does_not_ask():
    asked = []
    assert request_realtime("off", set_fifo=asked.append).startswith("time-shared")
    assert asked == []


def _in_a_child(policy: str) -> tuple[str, int]:
    code = ("import os; from rmini_drake.hardware.realtime import request_realtime; "
            f"print(request_realtime({policy!r})); print(os.sched_getscheduler(0))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    said, scheduler = out.stdout.strip().splitlines()
    return said, int(scheduler)


def test_try_gets_fifo_where_permitted_and_off_stays_time_shared():
    said, scheduler = _in_a_child("try")
    if not said.startswith("SCHED_FIFO"):
        pytest.skip(f"this machine refuses SCHED_FIFO to this user: {said}")
    assert said == f"SCHED_FIFO priority {FIFO_PRIORITY}" and scheduler == os.SCHED_FIFO
    assert _in_a_child("off")[1] == os.SCHED_OTHER


def test_an_unknown_policy_is_a_one_line_error(lcm_url):
    assert_one_line_error(*run_driver("--port", "/dev/null", "--realtime", "sometimes", "--lcm-url", lcm_url),
                          "--realtime 'sometimes'", "try, require, off")
