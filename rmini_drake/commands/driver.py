"""`rmini driver`: the process that bridges LCM (Drake's Panda messages) and the arm's serial link."""

from __future__ import annotations

from rmini_drake.lcm_conventions import (
    COMMAND_CHANNEL,
    DEFAULT_LCM_URL,
    DIAG_CHANNEL,
    RESET_CHANNEL,
    STATUS_CHANNEL,
)


def add_parser(subparsers):
    parser = subparsers.add_parser(
        "driver", help="bridge LCM commands/status and the arm's serial protocol (a separate process)",
        description="Subscribes to lcmt_panda_command on the command channel, sends framed COMMANDs to the "
                    "arm at --rate, publishes lcmt_panda_status for every STATUS the arm sends, and "
                    "diagnostics (lcmt_drake_signal) on the diag channel. See hardware/PROTOCOL.md.")
    parser.add_argument("--port", required=True, help="the arm's serial device, e.g. /dev/ttyACM0")
    parser.add_argument("--baud", type=int, default=115200, help="serial rate (default 115200)")
    parser.add_argument("--lcm-url", default=DEFAULT_LCM_URL, help=f"LCM URL (default {DEFAULT_LCM_URL})")
    parser.add_argument("--command-channel", default=COMMAND_CHANNEL)
    parser.add_argument("--status-channel", default=STATUS_CHANNEL)
    parser.add_argument("--reset-channel", default=RESET_CHANNEL,
                        help="lcmt_panda_command with the current pose: clears latched faults")
    parser.add_argument("--diag-channel", default=DIAG_CHANNEL)
    parser.add_argument("--rate", type=float, default=100.0, help="control rate [Hz] (default 100)")
    safety = parser.add_argument_group("safety")
    safety.add_argument("--command-expiry", type=float, default=0.1,
                        help="hold when the latest command is older than this [s] (default 0.1)")
    safety.add_argument("--startup-guard", type=float, default=0.5,
                        help="refuse commands this long after the link comes up [s] (default 0.5)")
    safety.add_argument("--jump-threshold", type=float, default=0.3,
                        help="reject and latch a command this far from the measured pose [rad] (default 0.3)")
    safety.add_argument("--limit-margin", type=float, default=0.05,
                        help="clamp commands this far inside the joint limits [rad] (default 0.05)")
    safety.add_argument("--reset-tolerance", type=float, default=0.05,
                        help="a reset must name the measured pose within this [rad] (default 0.05)")
    safety.add_argument("--status-timeout", type=float, default=0.1,
                        help="arm silent after this long without a valid STATUS [s] (default 0.1)")
    safety.add_argument("--max-link-latency", type=float, default=0.1,
                        help="link too slow when a command is unacknowledged this long [s] (default 0.1)")
    parser.add_argument("--connect-timeout", type=float, default=3.0,
                        help="how long to wait for the arm's first reply [s] (default 3)")
    parser.add_argument("--duration", type=float, help="exit after this many seconds")
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.hardware.driver import DriverConfig, run_driver

    config = DriverConfig(
        port=args.port, baud=args.baud, lcm_url=args.lcm_url, command_channel=args.command_channel,
        status_channel=args.status_channel, reset_channel=args.reset_channel, diag_channel=args.diag_channel,
        rate=args.rate, command_expiry=args.command_expiry, startup_guard=args.startup_guard,
        jump_threshold=args.jump_threshold, limit_margin=args.limit_margin,
        reset_tolerance=args.reset_tolerance, status_timeout=args.status_timeout,
        max_link_latency=args.max_link_latency, connect_timeout=args.connect_timeout, duration=args.duration)
    return run_driver(config, announce=lambda line: print(line, flush=True))
