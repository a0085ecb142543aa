"""`rmini sweep SWEEP.yaml`: a grid of overrides x seeds on Dask; resumable; results.csv + report.md."""

from __future__ import annotations

from pathlib import Path


def add_parser(subparsers):
    parser = subparsers.add_parser("sweep", help="run a sweep (grid x seeds) on Dask, resumable, with a report")
    parser.add_argument("sweep", type=Path, help="sweep YAML, e.g. scenarios/table5_fidelity.yaml")
    parser.add_argument("--output", type=Path, default=None, help="results folder (default results/<name>)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes, one thread each (default: the machine's cores)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on a running Dask cluster instead, e.g. tcp://127.0.0.1:8786")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.commands.run import output_folder_for
    from rmini_drake.errors import RminiUserError
    from rmini_drake.sweep.engine import run_trials
    from rmini_drake.sweep.report import write_report
    from rmini_drake.sweep.spec import expand, load_sweep

    if args.workers is not None and args.workers <= 0:
        raise RminiUserError(f"--workers must be positive, got {args.workers}")
    if args.scheduler is not None and args.workers is not None:
        raise RminiUserError("--workers is for the local cluster; a --scheduler cluster has its own workers")
    spec = load_sweep(args.sweep)
    trials = expand(spec, str(args.sweep))
    output = args.output or output_folder_for(spec.name)
    result = run_trials(trials, output, workers=args.workers, scheduler=args.scheduler,
                        progress=not args.no_progress)
    if result.done or result.failed:
        note = (f"Last run: {result.done} trials done and {result.failed} failed in {result.wall_s:.0f} s on "
                f"{result.workers} workers; {result.skipped} were already finished.")
    else:
        note = f"All {result.total} trials were already finished: this report is made from their summaries."
    groups = write_report(spec.name, trials, output, note)
    print(note)
    for group in groups:
        collided = sum(1 for r in group.rows if r.get("collided"))
        print(f"  {group.label}: {len(group.rows)} done, {len(group.failed)} failed, {collided} collided")
    print(f"wrote {output}/report.md, results.csv, cdf_time_to_first_collision.png, legs_per_minute.png, "
          f"min_clearance.png and trials/")
    return 1 if result.failed else 0
