"""`rmini driver`: the process that bridges LCM (Drake's Panda messages) and the arm's serial link.

Its flags are generated from `DriverConfig` (one flag per field), so each default and
help text is written once, in rmini_drake/hardware/driver.py.
"""

from __future__ import annotations

import dataclasses


def add_parser(subparsers):
    from rmini_drake.hardware.driver import DriverConfig

    parser = subparsers.add_parser(
        "driver", help="bridge LCM commands/status and the arm's serial protocol (a separate process)",
        description="Subscribes to lcmt_panda_command on the command channel, sends framed COMMANDs to the "
                    "arm at --rate, publishes lcmt_panda_status for every STATUS the arm sends, and "
                    "diagnostics (lcmt_drake_signal) on the diag channel. See hardware/PROTOCOL.md.")
    groups = {"": parser, "safety": parser.add_argument_group("safety")}
    for knob in dataclasses.fields(DriverConfig):
        flag = "--" + knob.name.replace("_", "-")
        meta = knob.metadata
        target = groups[meta["group"]]
        if knob.default is dataclasses.MISSING:
            target.add_argument(flag, type=meta["type"], required=True, help=meta["help"])
        else:
            shown = "" if knob.default is None else f" (default {knob.default})"
            target.add_argument(flag, type=meta["type"], default=knob.default, help=meta["help"] + shown)
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.hardware.driver import DriverConfig, run_driver

    config = DriverConfig(**{knob.name: getattr(args, knob.name) for knob in dataclasses.fields(DriverConfig)})
    return run_driver(config, announce=lambda line: print(line, flush=True))
