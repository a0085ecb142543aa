"""Sweeps with real processes: a LocalCluster, a `dask scheduler` with two `dask worker`s
reached through --scheduler, and kill -9 of the sweep command or of a worker, then a rerun:
every trial is done exactly once. Every server binds to 127.0.0.1; every wait is bounded."""

import json
import os
import signal
import subprocess
import sys

import pytest

from .sweep_helpers import REPO, finished, rmini, stop, trial_records, wait_for, write_sweep

LIMIT = 300  # s, for a whole sweep of these tiny runs


def _run(*args, timeout=LIMIT):
    return subprocess.run(rmini(*args), capture_output=True, text=True, timeout=timeout, cwd=REPO)


def _assert_each_trial_done_once(out, expected: int):
    folders = sorted((out / "trials").iterdir())
    assert len(folders) == expected
    for folder in folders:
        assert (folder / "summary.json").is_file() and not (folder / "failed.json").exists()
        assert sorted(p.name for p in folder.iterdir()) == ["legs.json.gz", "summary.json", "timeseries.csv.gz",
                                                             "trial.json"]  # no half-written files
        summary = json.loads((folder / "summary.json").read_text())
        meta = json.loads((folder / "trial.json").read_text())
        assert summary["seed"] == meta["seed"] and summary["duration_requested_s"] == 2.0


def test_local_cluster_sweep_writes_trials_and_report_and_a_rerun_skips_them(tmp_path):
    out = tmp_path / "out"
    result = _run("sweep", write_sweep(tmp_path), "--output", out, "--workers", "2", "--no-progress")
    assert result.returncode == 0, result.stderr
    assert "dask: tcp://127.0.0.1:" in result.stdout and "dashboard http://127.0.0.1:" in result.stdout
    _assert_each_trial_done_once(out, 2)
    assert {m["worker"] for m in trial_records(out).values()}  # recorded who ran it
    lines = (out / "results.csv").read_text().splitlines()
    assert len(lines) == 3 and "time_to_first_collision_s" in lines[0] and "legs_per_minute" in lines[0]
    assert "appear_time_s=0.5" in (out / "report.md").read_text()
    before = {str(p): p.stat().st_mtime_ns for p in finished(out)}
    again = _run("sweep", write_sweep(tmp_path), "--output", out, "--no-progress")
    assert again.returncode == 0, again.stderr
    assert "2 of 2 trials already finished" in again.stdout and "dask:" not in again.stdout
    assert {str(p): p.stat().st_mtime_ns for p in finished(out)} == before


def test_a_failing_trial_is_recorded_and_the_sweep_goes_on(tmp_path):
    # A static obstacle on the initial pose only for speed 0.1: those trials fail at set-up.
    sweep = write_sweep(tmp_path, seeds=(1,), extra="  static_obstacles: [[], [{name: block, shape: sphere, "
                        "size: [0.1], pose: [0, 0, 0, 1, 0.43, 0.25, 0.42]}]]\n")
    out = tmp_path / "out"
    result = _run("sweep", sweep, "--output", out, "--workers", "2", "--no-progress")
    assert result.returncode == 1, result.stdout + result.stderr
    failed = list(out.glob("trials/*/failed.json"))
    assert len(failed) == 1 and len(finished(out)) == 1
    error = json.loads(failed[0].read_text())["error"]
    assert "TrialFailed" in error and "initial.pose" in error
    assert "Failed trials" in (out / "report.md").read_text()


def test_kill_9_of_the_sweep_command_then_rerun_does_every_trial_exactly_once(tmp_path):
    sweep = write_sweep(tmp_path, seeds=(1, 2, 3), appear=(0.5, 1.0))
    out = tmp_path / "out"
    first = subprocess.Popen(rmini("sweep", sweep, "--output", out, "--workers", "2", "--no-progress"), cwd=REPO,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        wait_for(lambda: len(finished(out)) >= 1, LIMIT, "a first finished trial")
        os.kill(first.pid, signal.SIGKILL)  # the sweep command only: its workers are left to notice
        first.wait(timeout=30)

        def group_gone():
            try:
                os.killpg(first.pid, 0)
            except ProcessLookupError:
                return True
            return False
        wait_for(group_gone, 60, "the killed sweep's worker processes to exit")
    finally:
        stop(first)
    before = trial_records(out)
    assert 1 <= len(before) < 6
    second = _run("sweep", sweep, "--output", out, "--workers", "2", "--no-progress")
    assert second.returncode == 0, second.stderr
    assert f"{len(before)} of 6 trials already finished" in second.stdout
    _assert_each_trial_done_once(out, 6)
    after = trial_records(out)
    assert {k: after[k] for k in before} == before  # finished trials were not run again
    sessions = {m["session"] for m in after.values()}
    assert len(sessions) == 2


@pytest.fixture
def cluster(tmp_path):
    """A `dask scheduler` and two `dask worker` processes (no nanny: a worker is one process) on 127.0.0.1."""
    scheduler_file = tmp_path / "scheduler.json"
    processes = []
    common = dict(cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        processes.append(subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                                           "--port", "0", "--dashboard-address", "127.0.0.1:0",
                                           "--scheduler-file", str(scheduler_file)], **common))
        wait_for(lambda: scheduler_file.is_file() and scheduler_file.stat().st_size > 0, 60, "the scheduler file")
        address = json.loads(scheduler_file.read_text())["address"]
        workers = [subprocess.Popen([sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
                                     "--no-nanny", "--host", "127.0.0.1", "--no-dashboard", "--memory-limit", "0",
                                     "--death-timeout", "60"], **common) for _ in range(2)]
        processes += workers
        yield address, workers
    finally:
        for process in reversed(processes):
            stop(process)


def test_sweep_on_a_running_cluster_survives_kill_9_of_a_worker(tmp_path, cluster):
    address, workers = cluster
    sweep = write_sweep(tmp_path, seeds=(1, 2, 3), appear=(0.5, 1.0))
    out = tmp_path / "out"
    command = subprocess.Popen(rmini("sweep", sweep, "--output", out, "--scheduler", address, "--no-progress"),
                               cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        wait_for(lambda: len(finished(out)) >= 1, LIMIT, "a first finished trial")
        victim = workers[0]
        os.kill(victim.pid, signal.SIGKILL)  # mid-sweep: it was running a trial (2 workers, 6 trials)
        killed_at = {k for k in trial_records(out)}
        stdout, stderr = command.communicate(timeout=LIMIT)
    finally:
        stop(command)
    assert command.returncode == 0, stdout + stderr
    assert f"dask: {address} with 2 workers" in stdout
    _assert_each_trial_done_once(out, 6)
    records = trial_records(out)
    ran_on = {m["worker"].rsplit(":", 1)[1] for m in records.values()}
    assert ran_on <= {str(victim.pid), str(workers[1].pid)}
    late = [m for k, m in records.items() if k not in killed_at]
    # After the kill only the survivor runs trials (one result of the victim may have been in flight).
    assert late and sum(1 for m in late if m["worker"].endswith(f":{victim.pid}")) <= 1
    assert len({m["session"] for m in records.values()}) == 1
