"""What bounds legs/min among the paper's cylinder: can the direct crossing be timed between its
swings at all, and how quick is the quickest route the predictive mode finds round its sweep?

    .venv/bin/python tools/crossing_bound.py [SCENARIO] [--speeds 0.5,0.1] [--frequencies 0.6,0.06]
        [--attempts 16] [--output DIR]

1. The direct crossing. The obstacle-free leg between the cycle poses is the straight joint
   line (1.64 rad in seed_dynamic_50). Timed by Toppra at the speed scaling, it is started at
   each of 150 phases of the cylinder's period and its true clearance from the cylinder (the
   monitor's Drake query, every 10-50 ms: the cylinder moves at most 2.6 cm between samples)
   is taken at its closest. The best phase says whether any timing of that leg passes between
   two swings, and by how much.
2. Round the whole sweep. The estimator's region of the cylinder after 20 s of noise-free
   measurements (the mode's ghosts: farthest points of the cells it visited) and the route
   the predictive planner itself makes round it (its region candidate: 3 cm from every
   ghost, stepping out first where a ghost touches a cycle pose), planned `--attempts` times.
   Each route is timed by Toppra and, per sample (50 ms at 0.5 speed), checked against every position of the
   stroke: how long it spends where the cylinder comes at some phase (that part must be timed;
   the rest never meets it); the quickest is then started at every phase, as in 1.

Upper bounds on legs/min follow: 60 s over (leg duration + the dwell of the obstacle-free run
between legs, measured here as `--dwell-s`, 0.15 s by default). Planning latency and waiting
for a window only lower them. It prints a table and writes crossing_bound.json to --output.
It is an analysis, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from rmini_drake.benchmarks.replay_cli import build_predictive_run
from rmini_drake.modes.paper import cycle_targets
from rmini_drake.planning.leg_trajectory import JointCommandTrajectory, time_leg
from rmini_drake.predictive.estimator import EstimatorSpec, Track, TrackEstimator
from rmini_drake.predictive.prediction import ScenePrediction
from rmini_drake.systems.collision_monitor import ObstacleDistances

PHASES = 150  # start phases tried per period
# Clearance samples: no closer than 10 ms, and no farther apart than the obstacle takes to move
# 2.6 cm, or the arm at this speed scaling 5 ms of full-speed motion (capped at 50 ms).
MIN_CLEARANCE_STEP_S = 0.01
OBSTACLE_STEP_M = 0.026
ROUTE_STEP_AT_FULL_SPEED_S = 0.025  # a route's samples against the stroke: 50 ms at 0.5 speed, 250 ms at 0.1
MARGINS_M = (0.0, 0.005, 0.03)  # true contact, the react margin, the accept margin


def _timed(problem, waypoints, speed: float):
    description = problem.ik.kinematics.description
    timing = time_leg(np.asarray(waypoints), 0.0, plant=problem.ik.kinematics.plant,
                      velocity_limit=description.velocity_limits * speed,
                      acceleration_limit=description.acceleration_limits * speed, world=problem.world)
    return JointCommandTrajectory(timing.trajectory), timing.duration_s


def _clearance_step(motion, speed: float) -> float:
    return max(MIN_CLEARANCE_STEP_S, min(0.05, 0.005 / speed, OBSTACLE_STEP_M / motion.max_speed()))


def best_phase(command, duration: float, motion, distances: ObstacleDistances, period_s: float,
               speed: float) -> dict:
    """The command started at PHASES phases of the obstacle's period: its true clearance at the
    closest, at the best phase, and the share of phases keeping each of MARGINS_M."""
    taus = np.arange(0.0, duration + 1e-9, _clearance_step(motion, speed))
    qs = [command.value(t) for t in taus]
    t_in = motion.appear_time + 10 * period_s  # well after it appeared: only the phase matters
    closest = np.array([min(distances.distances(q, [motion.sample(t_in + phase + tau).position])[0]
                            for q, tau in zip(qs, taus))
                        for phase in np.arange(PHASES) * (period_s / PHASES)])
    return {"best_phase_clearance_m": float(closest.max()),
            "share_of_phases_keeping": {f"{m:.3f}": float(np.mean(closest >= m)) for m in MARGINS_M}}


def direct_crossing(problem, motion, distances: ObstacleDistances, speed: float, period_s: float) -> list[dict]:
    """Per direction: the straight leg's duration and its clearance at the best start phase."""
    rows = []
    for a, b, label in ((problem.start_q, problem.goal_q, "start -> goal"),
                        (problem.goal_q, problem.start_q, "goal -> start")):
        command, duration = _timed(problem, [a, b], speed)
        rows.append({"direction": label, "duration_s": duration,
                     **best_phase(command, duration, motion, distances, period_s, speed)})
    return rows


def _sweep(motion, period_s: float) -> np.ndarray:
    """Positions over one period, no more than OBSTACLE_STEP_M apart."""
    t_in = motion.appear_time + 10 * period_s
    step = OBSTACLE_STEP_M / motion.max_speed()
    return np.array([motion.sample(t_in + t).position for t in np.arange(0.0, period_s, step)])


def _swept_prediction(motion, period_s: float) -> ScenePrediction:
    """The estimator's prediction of the obstacle after it has swept, noise-free, for max(20 s,
    two periods): its region is the ghosts the mode routes round."""
    estimator, track = TrackEstimator(EstimatorSpec()), Track()
    t0 = motion.appear_time + 10 * period_s
    for t in np.arange(t0, t0 + max(20.0, 2 * period_s), 1.0 / 30.0):
        track = estimator.ingest(track, t, motion.sample(t).position)
    return ScenePrediction((estimator.predict(0, track),))


def sweep_routes(built, motion, distances: ObstacleDistances, speed: float, period_s: float,
                 attempts: int) -> dict:
    """The predictive mode's own routes round the whole sweep (the built run's planner's region
    candidate, replanned `attempts` times): durations, time spent inside the sweep, the
    quickest's phases."""
    planner, problem = built.sim.planner, built.problem
    prediction = _swept_prediction(motion, period_s)
    stroke = _sweep(motion, period_s)
    target = cycle_targets(problem.scenario)[1]
    routes, commands = [], []
    for _ in range(attempts):
        planner._region_cache.clear()  # a fresh plan each time (the mode caches one per sweep)
        candidate = planner._region_candidate(problem.start_q, target, prediction)
        if candidate is None:
            continue
        command, duration = JointCommandTrajectory(candidate.segments), candidate.duration_s
        step = min(0.25, ROUTE_STEP_AT_FULL_SPEED_S / speed)
        times = np.arange(0.0, duration + 1e-9, step)
        inside = np.array([min(distances.distances(command.value(t), [c])[0] for c in stroke) < 0.0 for t in times])
        routes.append({"duration_s": duration, "path_rad": candidate.path_length_rad,
                       "inside_sweep_s": float(np.count_nonzero(inside) * step),
                       "inside_sweep_after_s": float(times[inside][0]) if inside.any() else None,
                       "inside_sweep_until_s": float(times[inside][-1]) if inside.any() else None})
        commands.append(command)
    if routes:  # the quickest, started at every phase
        quickest = int(np.argmin([r["duration_s"] for r in routes]))
        routes[quickest].update(best_phase(commands[quickest], routes[quickest]["duration_s"], motion, distances,
                                           period_s, speed))
    return {"ghosts": len(prediction.obstacles[0].region), "attempts": attempts, "solved": len(routes),
            "routes": sorted(routes, key=lambda r: r["duration_s"])}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", nargs="?", default="scenarios/seed_dynamic_50.yaml")
    parser.add_argument("--speeds", default="0.5,0.1")
    parser.add_argument("--frequencies", default="0.6,0.06")
    parser.add_argument("--attempts", type=int, default=16)
    parser.add_argument("--dwell-s", type=float, default=0.15)
    parser.add_argument("--output", type=Path, default=Path("results/crossing_bound"))
    args = parser.parse_args(argv)
    report = {"scenario": args.scenario, "dwell_s": args.dwell_s, "rows": []}
    for speed in (float(s) for s in args.speeds.split(",")):
        for frequency in (float(f) for f in args.frequencies.split(",")):
            overrides = {"speed_scaling": speed, "moving_obstacles[0].harmonic.frequency_hz": frequency}
            built, _ = build_predictive_run(args.scenario, overrides, duration=None, seed=0)
            problem = built.problem  # the predictive run's own: its planner routes round the sweep
            motion = problem.scenario.moving_obstacles[0].motion
            distances = ObstacleDistances(problem.world)
            period = 1.0 / frequency
            row = {"speed": speed, "frequency_hz": frequency,
                   "direct": direct_crossing(problem, motion, distances, speed, period),
                   "sweep": sweep_routes(built, motion, distances, speed, period, args.attempts)}
            free_leg = row["direct"][0]["duration_s"]
            row["obstacle_free_legs_per_min_bound"] = 60.0 / (free_leg + args.dwell_s)
            routes = row["sweep"]["routes"]
            if routes:
                row["sweep_route_legs_per_min_bound"] = 60.0 / (routes[0]["duration_s"] + args.dwell_s)
            report["rows"].append(row)
            _print_row(row)
    args.output.mkdir(parents=True, exist_ok=True)
    (args.output / "crossing_bound.json").write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.output / 'crossing_bound.json'}")
    return 0


def _shares(d: dict) -> str:
    return ", ".join(f">= {100 * float(m):.1f} cm: {100 * s:.0f} %" for m, s in d["share_of_phases_keeping"].items())


def _print_row(row: dict) -> None:
    print(f"speed {row['speed']}, cylinder {row['frequency_hz']} Hz "
          f"(obstacle-free bound {row['obstacle_free_legs_per_min_bound']:.1f} legs/min)")
    for d in row["direct"]:
        print(f"  direct {d['direction']}: {d['duration_s']:.2f} s; best phase keeps "
              f"{100 * d['best_phase_clearance_m']:.1f} cm; phases keeping {_shares(d)}")
    sweep = row["sweep"]
    print(f"  round the sweep ({sweep['ghosts']} ghosts): {sweep['solved']}/{sweep['attempts']} solved")
    for r in sweep["routes"][:3]:
        where = "never inside the sweep" if r["inside_sweep_after_s"] is None else (
            f"{r['inside_sweep_s']:.2f} s inside it, between {r['inside_sweep_after_s']:.2f} and "
            f"{r['inside_sweep_until_s']:.2f} s")
        print(f"    {r['duration_s']:.2f} s, {r['path_rad']:.2f} rad, {where}")
        if "best_phase_clearance_m" in r:
            print(f"      started at the best phase it keeps {100 * r['best_phase_clearance_m']:.1f} cm; "
                  f"phases keeping {_shares(r)}")
    if "sweep_route_legs_per_min_bound" in row:
        ratio = row["sweep_route_legs_per_min_bound"] / row["obstacle_free_legs_per_min_bound"]
        print(f"  quickest route's bound: {row['sweep_route_legs_per_min_bound']:.1f} legs/min "
              f"({100 * ratio:.0f} % of the obstacle-free bound)")


if __name__ == "__main__":
    raise SystemExit(main())
