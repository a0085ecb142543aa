"""Running trials on Dask distributed: a LocalCluster by default, any cluster by address.

Each trial is one Dask task (`rmini_drake.sweep.task.run_trial`) on a worker process
with one thread (Drake and OMPL hold the GIL; the task itself runs the simulation in a
child process). Finished trials (their `summary.json` exists) are skipped, so running a
sweep again resumes it. Results come back to this process, which records each one as it
arrives (rmini_drake/sweep/store.py); a trial that fails is recorded with its error and
the sweep goes on. If a worker dies, Dask runs its task again elsewhere; if this process
dies, a rerun does what is missing. Every server binds to 127.0.0.1 unless the cluster is
given by address.
"""

from __future__ import annotations

import os
import sys
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from rmini_drake.errors import RminiUserError
from rmini_drake.sweep.store import SweepStore
from rmini_drake.sweep.trials import Trial


@dataclass
class SweepRun:
    total: int
    skipped: int  # finished before this run
    done: int  # finished in this run
    failed: int
    wall_s: float
    workers: int
    dashboard: str | None
    trials_s: float = 0.0  # from the first submission to the last result (no cluster start-up)
    cpu_s: float = 0.0  # CPU time of this run's trials' processes


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _client(workers: int | None, scheduler: str | None):
    import dask
    from distributed import Client, LocalCluster

    # Trials are minutes long and heavy on the CPU: no work stealing mid-run, and a worker
    # that does not answer for a while is still busy, not dead.
    dask.config.set({"distributed.scheduler.work-stealing": False,
                     "distributed.comm.timeouts.connect": "30s",
                     "distributed.scheduler.allowed-failures": 2})
    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError, ValueError) as error:
            reason = str(error).splitlines()[0] if str(error) else type(error).__name__
            raise RminiUserError(f"--scheduler {scheduler}: cannot reach a Dask scheduler ({reason})") from None
        return client, None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0", scheduler_port=0, memory_limit=0,
                           silence_logs=40)
    return Client(cluster), cluster


def run_trials(trials: list[Trial], output: Path, *, workers: int | None = None, scheduler: str | None = None,
               progress: bool = True, say: Callable[[str], None] = print,
               timeout_s: float | None = None) -> SweepRun:
    """Runs every unfinished trial into `output`; returns what happened."""
    from distributed import as_completed

    from rmini_drake.sweep.task import run_trial

    store = SweepStore(output)
    store.lock()
    began = time.perf_counter()
    session = uuid.uuid4().hex[:12]
    try:
        pending = [t for t in trials if not store.is_done(t.id)]
        skipped = len(trials) - len(pending)
        if skipped:
            say(f"{skipped} of {len(trials)} trials already finished in {output}: skipping them")
        if not pending:
            return SweepRun(len(trials), skipped, 0, 0, time.perf_counter() - began, 0, None)
        if workers is not None and workers <= 0:
            raise RminiUserError(f"--workers must be positive, got {workers}")
        n = min(workers or default_workers(), len(pending))
        client, cluster = _client(n, scheduler)
        try:
            if scheduler:
                try:
                    client.wait_for_workers(1, timeout=60)
                except TimeoutError:
                    raise RminiUserError(f"--scheduler {scheduler}: no worker joined within 60 s") from None
                n = len(client.scheduler_info().get("workers", {}))
            dashboard = client.dashboard_link
            say(f"dask: {client.scheduler.address} with {n} worker{'s' if n != 1 else ''}"
                + (f"; dashboard {dashboard}" if dashboard else ""))
            submitted = time.perf_counter()
            futures = {client.submit(run_trial, t, timeout_s, key=f"trial-{t.id}", pure=False): t for t in pending}
            done = failed = 0
            cpu = 0.0
            bar = tqdm(total=len(trials), initial=skipped, desc="trials", unit="trial", disable=not progress,
                       file=sys.stderr)
            for future in as_completed(futures):
                trial = futures.pop(future)
                try:
                    result = future.result()
                except Exception as error:  # a failed trial is recorded and the sweep goes on
                    failed += 1
                    message = f"{type(error).__name__}: {error}".splitlines()[0]
                    store.record_failed(trial, message, session)
                    say(f"trial {trial.id} failed: {message}")
                else:
                    done += 1
                    cpu += result.get("cpu_s") or 0.0
                    store.record_done(trial, result, session)
                future.release()
                bar.update(1)
            bar.close()
            return SweepRun(len(trials), skipped, done, failed, time.perf_counter() - began, n, dashboard,
                            trials_s=time.perf_counter() - submitted, cpu_s=cpu)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    finally:
        store.unlock()
