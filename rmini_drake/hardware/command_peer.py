"""A minimal LCM peer for the driver: stream joint commands, or reset latched faults at the current pose.

    rmini command-peer [--lcm-url URL] [--amplitude 0.1 --frequency 0.5]
    rmini command-peer --reset

It waits for the driver's first status (so it starts from the arm's real pose, as a
diagram must), prints one "streaming ..." line, then publishes lcmt_panda_command at
--rate: the first pose plus --offset plus a sine of --amplitude on --joint. With --reset
it publishes one reset at the measured pose instead, waits until the driver reports
the fault cleared, and exits (0 cleared, 1 not). Tests kill it to play a lost peer.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware import lcm_bridge
from rmini_drake.lcm_conventions import (
    COMMAND_CHANNEL,
    DEFAULT_LCM_URL,
    RESET_CHANNEL,
    STATUS_CHANNEL,
    RobotMode,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's flags (`rmini command-peer`)."""
    parser.add_argument("--lcm-url", default=DEFAULT_LCM_URL)
    parser.add_argument("--command-channel", default=COMMAND_CHANNEL)
    parser.add_argument("--status-channel", default=STATUS_CHANNEL)
    parser.add_argument("--reset-channel", default=RESET_CHANNEL)
    parser.add_argument("--rate", type=float, default=100.0, help="commands per second (default 100)")
    parser.add_argument("--joint", type=int, default=1, help="joint 1..6 that moves (default 1)")
    parser.add_argument("--offset", type=float, default=0.0, help="constant offset on that joint [rad]")
    parser.add_argument("--amplitude", type=float, default=0.0, help="sine amplitude [rad]")
    parser.add_argument("--frequency", type=float, default=0.5, help="sine frequency [Hz]")
    parser.add_argument("--duration", type=float, default=math.inf, help="stop after this long [s]")
    parser.add_argument("--reset", action="store_true", help="reset latched faults at the current pose, exit")


def main(args: argparse.Namespace) -> int:
    try:
        if not 1 <= args.joint <= 6 or args.rate <= 0:
            raise RminiUserError("--joint must be 1..6 and --rate positive")
        lcm = lcm_bridge.open_lcm(args.lcm_url)
        latest = []
        lcm.Subscribe(args.status_channel, lambda data: latest.append(lcm_bridge.decode_status(data)))
        deadline = time.monotonic() + 10.0
        while not latest and time.monotonic() < deadline:
            lcm.HandleSubscriptions(10)
        if not latest:
            raise RminiUserError(f"no status on {args.status_channel} within 10 s (is the driver running?)")
        q0 = list(latest[-1].joint_position)
        if args.reset:
            return _reset(lcm, args, latest)
        print(f"streaming from q0 = {[round(v, 6) for v in q0]}", flush=True)
        t0 = next_send = time.monotonic()
        while (now := time.monotonic()) < t0 + args.duration:
            if now >= next_send:
                q = list(q0)
                wave = args.amplitude * math.sin(2 * math.pi * args.frequency * (now - t0))
                q[args.joint - 1] += args.offset + wave
                lcm.Publish(args.command_channel, lcm_bridge.encode_command(q))
                next_send += 1.0 / args.rate
            lcm.HandleSubscriptions(1)
            latest[:-1] = []
        return 0
    except RminiUserError as error:
        print(f"command_peer: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


def _reset(lcm, args, latest) -> int:
    latest[:] = latest[-1:]
    lcm.Publish(args.reset_channel, lcm_bridge.encode_command(list(latest[-1].joint_position)))
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline:
        lcm.HandleSubscriptions(10)
        mode = latest[-1].robot_mode
        if mode in (RobotMode.kIdle, RobotMode.kMove):
            print(f"reset: robot_mode {RobotMode(mode).name}", flush=True)
            return 0
    print(f"reset: still robot_mode {RobotMode(latest[-1].robot_mode).name}", flush=True)
    return 1

