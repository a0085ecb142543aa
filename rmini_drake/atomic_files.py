"""Writing result files so that a reader never sees a half-written one.

Each file is written to a temporary sibling and moved into place with os.replace (atomic
on POSIX); a command writes its "complete" marker file (e.g. summary.md) last.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def _temporary_affixes(name: str) -> tuple[str, str]:
    """What an atomic_write of the file `name` calls its temporary sibling: prefix, suffix."""
    return f".{name}.", Path(name).suffix


def atomic_write(path: Path, write: Callable[[Path], None]) -> Path:
    """Calls write(tmp_path), then moves tmp_path to path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    prefix, suffix = _temporary_affixes(path.name)
    fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def remove_stale_temporaries(folder: Path, names) -> None:
    """Removes what an atomic_write of each of `names` in folder left behind when its process
    was killed (kill -9) between creating its temporary sibling and moving it into place.
    Only for a folder no other process is writing those files in at the same time."""
    folder = Path(folder)
    for name in names:
        prefix, suffix = _temporary_affixes(name)
        for stale in folder.glob(f"{prefix}*{suffix}"):
            stale.unlink(missing_ok=True)


def atomic_write_text(path: Path, text: str) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(text))
