"""One module per `rmini` subcommand: each has `add_parser(subparsers)` and `run(args)`."""
