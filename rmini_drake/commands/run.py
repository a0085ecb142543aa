"""`rmini run SCENARIO`: simulate a scenario and write its results."""

from __future__ import annotations

import dataclasses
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
    parser.add_argument("--output", type=Path, default=None, help="output folder (default results/<name>)")
    parser.add_argument("--meshcat", action="store_true",
                        help="serve the live scene in meshcat and run at real time (prints the URL)")
    parser.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    parser.add_argument("--hardware", action="store_true",
                        help="run on the physical arm through `rmini driver` (the scenario's hardware: block)")
    parser.add_argument("--lcm-url", default=None, help="with --hardware: override hardware.lcm_url")
    parser.add_argument("--obstacle-phase", type=float, default=None,
                        help="phase (rad) of every harmonic moving obstacle (overrides harmonic.phase_rad)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def apply_overrides(scenario, duration=None, seed=None, speed=None, replay=None, obstacle_phase=None):
    spec = scenario.spec
    if obstacle_phase is not None:
        if not math.isfinite(obstacle_phase):
            raise RminiUserError(f"--obstacle-phase must be finite, got {obstacle_phase}")
        scenario = with_obstacle_phase(scenario, obstacle_phase)
        spec = scenario.spec
    if duration is not None:
        if not (math.isfinite(duration) and duration > 0):
            raise RminiUserError(f"--duration must be a positive number of seconds, got {duration}")
        spec = dataclasses.replace(spec, duration_s=duration)
    if seed is not None:
        spec = dataclasses.replace(spec, planner=dataclasses.replace(spec.planner, seed=seed))
    if speed is not None:
        if not 0 < speed <= 1:
            raise RminiUserError(f"--speed must be in (0, 1], got {speed}")
        spec = dataclasses.replace(spec, speed_scaling=speed)
    if replay is not None:
        spec = dataclasses.replace(spec, output=dataclasses.replace(spec.output, replay=replay))
    return dataclasses.replace(scenario, spec=spec)


def with_obstacle_phase(scenario, phase: float):
    """The scenario with every harmonic moving obstacle at the given phase."""
    from rmini_drake.scene.obstacle_motion import HarmonicMotion

    moving = []
    for obstacle in scenario.moving_obstacles:
        motion = obstacle.motion
        if isinstance(motion, HarmonicMotion):
            motion = HarmonicMotion(motion.center, motion.axis, motion.amplitude, motion.omega / (2 * math.pi), phase,
                                    motion.appear_time)
        moving.append(dataclasses.replace(obstacle, motion=motion))
    specs = [dataclasses.replace(o, harmonic=dataclasses.replace(o.harmonic, phase_rad=phase)) if o.harmonic else o
             for o in scenario.spec.moving_obstacles]
    return dataclasses.replace(scenario, moving_obstacles=tuple(moving),
                               spec=dataclasses.replace(scenario.spec, moving_obstacles=specs))


def output_folder(scenario, override: Path | None) -> Path:
    if override is not None:
        return override
    if scenario.spec.output.directory:
        return Path(scenario.spec.output.directory)
    return Path("results") / scenario.spec.name


def run(args) -> int:
    from rmini_drake.simulation.runner import simulate

    scenario = apply_overrides(load_scenario(args.scenario), args.duration, args.seed, args.speed,
                               False if args.no_replay else None, args.obstacle_phase)
    if args.lcm_url is not None:
        if scenario.spec.hardware is None:
            raise RminiUserError(f"{args.scenario}: --lcm-url needs a 'hardware:' block in the scenario")
        from rmini_drake.hardware.lcm_bridge import validate_lcm_url
        validate_lcm_url(args.lcm_url)
        hardware = dataclasses.replace(scenario.spec.hardware, lcm_url=args.lcm_url)
        scenario = dataclasses.replace(scenario, spec=dataclasses.replace(scenario.spec, hardware=hardware))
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
