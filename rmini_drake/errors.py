"""Errors a user can cause, and how the command line reports them.

Everything a user can get wrong (a scenario file, a pose, a planner name, a port) raises
`RminiUserError` with a message that names the problem; the CLI prints it on one line
and exits with code 2. Anything else is a bug and keeps its traceback.
"""


class RminiUserError(ValueError):
    """Bad input from the user: printed as one line, exit code 2."""

    exit_code = 2


def located(source: str, key: str, problem: str) -> RminiUserError:
    """An error that names where the bad value came from, e.g. 'file.yaml: planner.name: ...'."""
    where = ": ".join(part for part in (source, key) if part)
    return RminiUserError(f"{where}: {problem}" if where else problem)
