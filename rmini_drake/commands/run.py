"""`rmini run SCENARIO`: simulate a scenario and write its results."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from rmini_drake.errors import RminiUserError
from rmini_drake.scenario.loader import load_scenario


def add_parser(subparsers):
    parser = subparsers.add_parser("run", help="simulate a scenario (results, plots, replay.html)")
    parser.add_argument("scenario", type=Path)
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (overrides duration_s)")
    parser.add_argument("--seed", type=int, default=None, help="planner seed (overrides planner.seed)")
    parser.add_argument("--speed", type=float, default=None, help="speed scaling in (0, 1] (overrides speed_scaling)")
    parser.add_argument("--mode", default=None, help="planning mode: paper or predictive (overrides planning.mode)")
    parser.add_argument("--output", type=Path, default=None, help="output folder (default results/<name>)")
    parser.add_argument("--meshcat", action="store_true",
                        help="serve the live scene in meshcat and run at real time (prints the URL)")
    parser.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    parser.add_argument("--hardware", action="store_true",
                        help="run on the physical arm through `rmini driver` (the scenario's hardware: block)")
    parser.add_argument("--lcm-url", default=None, help="with --hardware: override hardware.lcm_url")
    parser.add_argument("--obstacle-phase", type=float, default=None,
                        help="phase (rad) of every harmonic moving obstacle (overrides harmonic.phase_rad)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario value (dotted key, list indices, YAML value), e.g. "
                             "--set moving_obstacles[0].harmonic.frequency_hz=0.06; repeatable")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def shortcut_overrides(*, duration=None, seed=None, speed=None, replay=None, mode=None) -> dict:
    """The shortcut flags as overlay entries ({dotted key: value}), each checked with its flag's name."""
    overrides: dict = {}
    if duration is not None:
        if not (math.isfinite(duration) and duration > 0):
            raise RminiUserError(f"--duration must be a positive number of seconds, got {duration}")
        overrides["duration_s"] = float(duration)
    if seed is not None:
        overrides["planner.seed"] = int(seed)
    if speed is not None:
        if not 0 < speed <= 1:
            raise RminiUserError(f"--speed must be in (0, 1], got {speed}")
        overrides["speed_scaling"] = float(speed)
    if replay is not None:
        overrides["output.replay"] = bool(replay)
    if mode is not None:
        overrides["planning.mode"] = str(mode)  # the loader checks the name against the mode registry
    return overrides


def run_overrides(args) -> dict:
    """Every override of an `rmini run` command line: the shortcut flags, then `--set` (which wins)."""
    from rmini_drake.scenario.overlay import load_with_overrides, obstacle_phase_overrides, parse_assignments
    from rmini_drake.scenario.schema import Scenario

    sets = parse_assignments(args.set or [])
    overrides = shortcut_overrides(duration=args.duration, seed=args.seed, speed=args.speed,
                                   replay=False if args.no_replay else None, mode=args.mode)
    if args.obstacle_phase is not None or args.lcm_url is not None:
        spec = load_with_overrides(args.scenario, Scenario, sets)
        if args.obstacle_phase is not None:
            if not math.isfinite(args.obstacle_phase):
                raise RminiUserError(f"--obstacle-phase must be finite, got {args.obstacle_phase}")
            overrides.update(obstacle_phase_overrides(spec, args.obstacle_phase))
        if args.lcm_url is not None:
            if spec.hardware is None:
                raise RminiUserError(f"{args.scenario}: --lcm-url needs a 'hardware:' block in the scenario")
            from rmini_drake.lcm_conventions import validate_lcm_url
            validate_lcm_url(args.lcm_url)
            overrides["hardware.lcm_url"] = args.lcm_url
    overrides.update(sets)
    return overrides


def output_folder_for(name: str) -> Path:
    return Path("results") / name


def output_folder(scenario, override: Path | None) -> Path:
    if override is not None:
        return override
    if scenario.spec.output.directory:
        return Path(scenario.spec.output.directory)
    return Path("results") / scenario.spec.name


def run(args) -> int:
    from rmini_drake.simulation.runner import simulate

    scenario = load_scenario(args.scenario, overrides=run_overrides(args))
    meshcat = None
    if args.meshcat:
        from pydrake.geometry import Meshcat
        meshcat = Meshcat()
        print(f"meshcat: {meshcat.web_url()}")
    output = output_folder(scenario, args.output)
    summary = simulate(scenario, scenario.spec.planner.seed, output, meshcat=meshcat,
                       progress=not args.no_progress, realtime_rate=1.0 if args.meshcat else 0.0,
                       hardware=args.hardware)
    print(summary.paragraph())
    print(f"results: {output}/summary.json, timeseries.csv, joints.png"
          + (f", replay.html (open {output}/replay.html in a browser)" if scenario.spec.output.replay else ""))
    if summary.station_fault:
        print(f"rmini: hardware fault: {summary.station_fault}", file=sys.stderr)
        return 3
    return 0
