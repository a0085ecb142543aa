"""`rmini emulate-arm --pty`: an emulated r_mini microcontroller on a pseudo-terminal."""

from __future__ import annotations

import math

from rmini_drake.errors import RminiUserError


def add_parser(subparsers):
    parser = subparsers.add_parser(
        "emulate-arm", help="emulate the arm's microcontroller on a pseudo-terminal (for tests and benches)",
        description="Speaks the r_mini serial protocol (hardware/PROTOCOL.md) on a pseudo-terminal. "
                    "Prints the pty's path on the first stdout line, then JSON events. Fault times "
                    "count from the first HELLO received.")
    parser.add_argument("--pty", action="store_true", help="serve on a new pseudo-terminal (required)")
    parser.add_argument("--baud", type=int, default=115200, help="UART rate the arm runs at (default 115200)")
    parser.add_argument("--initial-pose", default="home",
                        help="a configuration name from rmini_drake/models/r_mini.yaml or 6 comma-separated radians")
    parser.add_argument("--encoderless", action="store_true",
                        help="report the firmware's own position estimate (STATUS flag ESTIMATED)")
    parser.add_argument("--encoder-counts", type=int, default=16384,
                        help="encoder counts per turn (default 16384)")
    parser.add_argument("--tau", type=float, default=0.05, help="joint time constant [s] (default 0.05)")
    parser.add_argument("--watchdog-ms", type=int, default=200, help="command watchdog [ms] (default 200)")
    faults = parser.add_argument_group("fault injection (seeded, per frame, both directions)")
    faults.add_argument("--drop", type=float, default=0.0, metavar="P", help="drop probability")
    faults.add_argument("--duplicate", type=float, default=0.0, metavar="P", help="duplicate probability")
    faults.add_argument("--bit-flips", type=float, default=0.0, metavar="P",
                        help="probability that a frame gets one flipped bit")
    faults.add_argument("--delay", type=float, default=0.0, metavar="S",
                        help="one-way delay of every frame [s]")
    faults.add_argument("--freeze-after", type=float, metavar="S", help="freeze the board S s after HELLO")
    faults.add_argument("--freeze-for", type=float, default=math.inf, metavar="S",
                        help="how long the freeze lasts [s] (default: for ever)")
    faults.add_argument("--disconnect-after", type=float, metavar="S",
                        help="close the pty (cable pulled) S s after HELLO, then exit")
    faults.add_argument("--seed", type=int, default=0, help="fault-injection seed (default 0)")
    parser.add_argument("--duration", type=float, metavar="S", help="exit after S seconds")
    parser.add_argument("--stats-interval", type=float, default=1.0, metavar="S",
                        help="seconds between stats events (default 1)")
    parser.set_defaults(func=run)


def _pose(text: str, description) -> tuple[float, ...]:
    if text in description.configurations:
        q = tuple(float(v) for v in description.configurations[text])
    else:
        try:
            q = tuple(float(v) for v in text.split(","))
        except ValueError:
            q = ()
        if len(q) != 6 or not all(math.isfinite(v) for v in q):
            names = ", ".join(sorted(description.configurations))
            raise RminiUserError(f"--initial-pose {text!r}: not a configuration name ({names}) "
                                 "nor 6 comma-separated numbers")
    for i, (v, lo, hi) in enumerate(zip(q, description.lower_limits, description.upper_limits)):
        if not lo <= v <= hi:
            raise RminiUserError(f"--initial-pose: joint {i + 1} = {v} is outside its limits [{lo}, {hi}]")
    return q


def config_from_args(args, description):
    from rmini_drake.hardware.emulated_arm import EmulatorConfig
    from rmini_drake.hardware.fault_injection import LinkFaults
    from rmini_drake.hardware.serial_port import baud_constant

    if not args.pty:
        raise RminiUserError("emulate-arm needs a transport: --pty (the only one so far)")
    baud_constant(args.baud)
    for name in ("drop", "duplicate", "bit_flips"):
        value = getattr(args, name)
        if not 0.0 <= value <= 1.0:
            raise RminiUserError(f"--{name.replace('_', '-')} {value}: a probability must be in [0, 1]")
    for name in ("delay", "freeze_after", "freeze_for", "disconnect_after", "duration", "tau"):
        value = getattr(args, name)
        if value is not None and not value >= 0:
            raise RminiUserError(f"--{name.replace('_', '-')} {value}: must not be negative")
    if args.tau <= 0 or args.watchdog_ms <= 0 or args.encoder_counts < 0 or args.stats_interval <= 0:
        raise RminiUserError("--tau, --watchdog-ms and --stats-interval must be positive, "
                             "--encoder-counts not negative")
    return EmulatorConfig(
        initial_position=_pose(args.initial_pose, description), baud=args.baud, watchdog_ms=args.watchdog_ms,
        tau=args.tau, encoderless=args.encoderless, encoder_counts=args.encoder_counts,
        faults=LinkFaults(drop=args.drop, duplicate=args.duplicate, bit_flips=args.bit_flips,
                          delay=args.delay),
        freeze_after=args.freeze_after, freeze_for=args.freeze_for, disconnect_after=args.disconnect_after,
        duration=args.duration, seed=args.seed, stats_interval=args.stats_interval)


def run(args) -> int:
    from rmini_drake.hardware.emulated_arm import EmulatedArm, EventLog
    from rmini_drake.robot_description import load_robot_description

    description = load_robot_description()
    config = config_from_args(args, description)
    events = EventLog()
    arm = EmulatedArm(config, description, events)
    events.line(arm.slave_path)
    return arm.run()
