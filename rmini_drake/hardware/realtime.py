"""Real-time scheduling for `rmini driver`, as libfranka's RealtimeConfig does for the Panda.

The driver's deadlines are short (100 ms without a STATUS is ARM_SILENT, a command 100 ms
unacknowledged is LINK_SLOW, the arm's watchdog latches after 200 ms), and an ordinary
time-shared process on a busy machine can miss them; the driver then faults and the arm
holds, as it should, but the run is lost. So the driver asks for SCHED_FIFO at a modest
priority: `try` (the default) takes it where permitted (root, CAP_SYS_NICE, or an rtprio
limit in /etc/security/limits.conf) and otherwise runs as it is, saying so; `require`
refuses to run without it; `off` does not ask. The kernel's RT throttling (95 % of each
second, by default) still leaves the rest of the machine its share.
"""

from __future__ import annotations

import os

from rmini_drake.errors import RminiUserError

POLICIES = ("try", "require", "off")
FIFO_PRIORITY = 10  # above every time-shared process, below the kernel's own RT threads (50+)


def _set_fifo(priority: int) -> None:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))


def check_policy(policy: str) -> None:
    if policy not in POLICIES:
        raise RminiUserError(f"--realtime {policy!r}: must be one of {', '.join(POLICIES)}")


def request_realtime(policy: str, *, set_fifo=_set_fifo) -> str:
    """Applies `policy` to this process; returns what it got, for the driver's start-up line."""
    check_policy(policy)
    if policy == "off":
        return "time-shared (--realtime off)"
    try:
        set_fifo(FIFO_PRIORITY)
    except (AttributeError, OSError) as error:  # PermissionError; AttributeError off Linux
        why = getattr(error, "strerror", None) or str(error)
        if policy == "require":
            raise RminiUserError(f"--realtime require: SCHED_FIFO was refused ({why}); run as root, grant "
                                 "CAP_SYS_NICE, or set an rtprio limit in /etc/security/limits.conf "
                                 "(or pass --realtime try)") from None
        return f"time-shared (SCHED_FIFO refused: {why}; deadlines may be missed on a busy machine)"
    return f"SCHED_FIFO priority {FIFO_PRIORITY}"
