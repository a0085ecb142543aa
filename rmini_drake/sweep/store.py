"""The sweep folder: `trials/<id>/` per trial; `summary.json` (written last) marks it done.

    DIR/trials/<id>/trial.json         what the trial is (overrides, seed, group) and who ran it
    DIR/trials/<id>/legs.json.gz, events.json.gz, timeseries.csv.gz   the run's own result files
    DIR/trials/<id>/summary.json       the run's summary: present = done (written atomically, last)
    DIR/trials/<id>/failed.json        the error of the last failed attempt (retried by a rerun)

Only the client process writes here, one file at a time through atomic renames, so a
kill at any moment leaves each trial either done or not.
"""

from __future__ import annotations

import fcntl
import json
from pathlib import Path

from rmini_drake.atomic_files import atomic_write, atomic_write_text, remove_stale_temporaries
from rmini_drake.errors import RminiUserError


class SweepStore:
    def __init__(self, root: Path):
        self.root = Path(root)
        self.trials = self.root / "trials"
        self._lock = None

    def lock(self) -> None:
        """One sweep command per folder at a time (the lock goes with the process, even on kill -9)."""
        if self.root.exists() and not self.root.is_dir():
            raise RminiUserError(f"--output: {self.root} exists and is not a folder")
        self.trials.mkdir(parents=True, exist_ok=True)
        handle = open(self.root / ".lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise RminiUserError(f"{self.root}: another sweep is writing to this folder") from None
        self._lock = handle

    def unlock(self) -> None:
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def folder(self, trial_id: str) -> Path:
        return self.trials / trial_id

    def is_done(self, trial_id: str) -> bool:
        return (self.folder(trial_id) / "summary.json").is_file()

    def record_done(self, trial, result: dict, session: str) -> None:
        folder = self.folder(trial.id)
        # A sweep killed while writing this trial left a temporary file; this run redoes it.
        remove_stale_temporaries(folder, [f"{name}.gz" for name in result["files"]]
                                 + ["trial.json", "summary.json", "failed.json"])
        for name, data in result["files"].items():
            atomic_write(folder / f"{name}.gz", lambda tmp, data=data: tmp.write_bytes(data))
        meta = dict(trial.describe(), status="done", session=session, worker=result["worker"],
                    trial_wall_s=result["wall_s"], trial_cpu_s=result.get("cpu_s"))
        atomic_write_text(folder / "trial.json", json.dumps(meta, indent=1, default=str) + "\n")
        atomic_write_text(folder / "summary.json", json.dumps(result["summary"], indent=2) + "\n")
        (folder / "failed.json").unlink(missing_ok=True)

    def record_failed(self, trial, error: str, session: str) -> None:
        folder = self.folder(trial.id)
        remove_stale_temporaries(folder, ["trial.json", "failed.json"])
        meta = dict(trial.describe(), status="failed", session=session, error=error)
        atomic_write_text(folder / "trial.json", json.dumps(meta, indent=1, default=str) + "\n")
        atomic_write_text(folder / "failed.json", json.dumps({"id": trial.id, "error": error}) + "\n")

    def load(self, trial_id: str) -> tuple[dict | None, dict | None, str | None]:
        """(trial.json, summary.json, error) of a trial; None where absent."""
        folder = self.folder(trial_id)
        meta = _read(folder / "trial.json")
        summary = _read(folder / "summary.json")
        failed = _read(folder / "failed.json")
        return meta, summary, (failed or {}).get("error") if summary is None else None


def _read(path: Path):
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None

