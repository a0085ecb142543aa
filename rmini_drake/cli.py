"""The `rmini` command line."""

from __future__ import annotations

import argparse
import logging
import os
import sys

from rmini_drake.commands import (
    bench,
    bench_ik,
    bench_sim,
    bench_sweep,
    command_peer,
    compare,
    diagram,
    driver,
    emulate_arm,
    experiment,
    model,
    obstacle_tracker,
    run,
    sweep,
)
from rmini_drake.errors import RminiUserError

COMMANDS = [model, run, compare, experiment, sweep, bench, bench_ik, bench_sim, bench_sweep, diagram, driver,
            emulate_arm, command_peer, obstacle_tracker]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rmini",
        description="r_mini: a 6-DOF arm planning around moving obstacles, as a Drake diagram.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    # Drake's INFO lines (context allocation) are noise to a user; keep warnings.
    logging.getLogger("drake").setLevel(logging.WARNING)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except RminiUserError as error:
        print(f"rmini: error: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("rmini: interrupted", file=sys.stderr)
        return 130


def entry_point() -> None:
    """Console-script entry: exits without interpreter teardown.

    Drake diagrams keep planners (and so OMPL objects) alive until the interpreter tears
    down, where OMPL's nanobind bindings report them as "leaked" on stderr, burying the
    command's own last lines. The command has finished and flushed its files by then.
    """
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry_point()
