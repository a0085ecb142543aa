"""`rmini command-peer`: stream a test motion to `rmini driver`, or reset its latched faults."""

from __future__ import annotations


def add_parser(subparsers):
    from rmini_drake.hardware import command_peer

    parser = subparsers.add_parser("command-peer", help="stream joint commands to the driver over LCM, "
                                   "or --reset its latched faults",
                                   description=command_peer.__doc__.splitlines()[0])
    command_peer.add_arguments(parser)
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.hardware.command_peer import main

    return main(args)
