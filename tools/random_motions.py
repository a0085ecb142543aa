"""Writes a held-out battery drawn at random: scenarios/r3_*.yaml and predictive_random3.yaml
(seed 2027), r4_* (seed 2028), r5_* (seed 2029), r6_* (seed 2030), r8_* (seed 2032), each with its
predictive_randomN.yaml, or r7_* (seed 2031) and r9_* (seed 2033), kind "mixed": two obstacles at once, see mixed().

The first two batteries were motions a person chose; this one is drawn from a stated
distribution, so nobody picked where the obstacles go. Written on 2026-12-20 before
predictive mode was run on any of them. Seeded (2027): running this again writes the same files.

* harmonic (half of them): a sphere, box or upright cylinder swinging on a random 3-D axis
  through a random point of the crossing region (x 0.45-0.8 m, |y| <= 0.3 m, z 0.3-0.8 m),
  amplitude 0.2-0.6 m, peak speed 0.2-1.5 m/s, random phase, appearing at 1-6 s;
* waypoints (the other half): random points in front of the arm (x 0.35-1.2 m, |y| <= 0.6 m,
  z 0.2-0.9 m) at 0.2-1.5 m/s per stretch, pausing 0.3-3 s at 30 % of them; never repeats.

A draw is kept only if a zero-contact answer exists for an arm that parks: the arm parked at
the start or at the goal pose keeps at least MIN_PARKED_CLEARANCE_M of true clearance from it
for the whole run (the file header says which pose and how much), and it does not appear
inside the arm parked at the start. It may still appear next to (or on) an arm that is
crossing between the poses when it appears, which no prediction can answer: each header gives
its clearance at its appearance from the arm at the start, at the goal and along the straight
joint-space crossing between them, so such a contact can be told from a prediction's.

    .venv/bin/python tools/random_motions.py scenarios             # r3, seed 2027
    .venv/bin/python tools/random_motions.py scenarios 2028 r4     # r4 (drawn 2026-12-23)
    .venv/bin/python tools/random_motions.py scenarios 2029 r5     # r5 (drawn 2026-12-24, after the code was frozen)
    .venv/bin/python tools/random_motions.py scenarios 2030 r6     # r6 (drawn 2026-12-24, on a frozen build)
    .venv/bin/python tools/random_motions.py scenarios 2031 r7 mixed   # r7: two obstacles, a worse sensor (mixed())
    .venv/bin/python tools/random_motions.py scenarios 2032 r8     # r8 (drawn 2026-12-25, on a frozen build)
    .venv/bin/python tools/random_motions.py scenarios 2033 r9 mixed   # r9: as r7 (drawn 2026-12-25, on a frozen build)
"""

import os
import sys
import tempfile

import numpy as np
import yaml
from battery_files import POSES, PREDICTIVE, dump, write_experiment

from rmini_drake.errors import RminiUserError
from rmini_drake.scenario.loader import build_planning_problem, load_scenario
from rmini_drake.systems.collision_monitor import ObstacleDistances

COUNT = 10
RUN_S = 60.0
TRACK_S = 70.0
MIN_PARKED_CLEARANCE_M = 0.03


def _r(x) -> float:
    return round(float(x), 3)


def _shape(rng) -> tuple[str, list]:
    kind = rng.choice(["sphere", "box", "cylinder"])
    if kind == "sphere":
        return "sphere", [_r(rng.uniform(0.04, 0.1))]
    if kind == "box":
        return "box", [_r(rng.uniform(0.06, 0.16)) for _ in range(3)]
    return "cylinder", [_r(rng.uniform(0.03, 0.08)), _r(rng.uniform(0.2, 1.0))]


def _unit(rng) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def harmonic(rng) -> tuple[str, dict]:
    shape, size = _shape(rng)
    through = np.array([rng.uniform(0.45, 0.8), rng.uniform(-0.3, 0.3), rng.uniform(0.3, 0.8)])
    axis, amplitude = _unit(rng), rng.uniform(0.2, 0.6)
    centre = through + rng.uniform(-0.5, 0.5) * amplitude * axis
    speed = rng.uniform(0.2, 1.5)
    frequency = speed / (2 * np.pi * amplitude)
    obstacle = {"name": "obstacle", "shape": shape, "size": size, "appear_time_s": _r(rng.uniform(1.0, 6.0)),
                "harmonic": {"center": [_r(c) for c in centre], "axis": [_r(a) for a in axis],
                             "amplitude_m": _r(amplitude), "frequency_hz": _r(frequency),
                             "phase_rad": _r(rng.uniform(0, 2 * np.pi))}}
    what = (f"a {shape} {size} swinging {amplitude:.2f} m on axis {np.round(axis, 2).tolist()} at "
            f"{frequency:.2f} Hz (peak {speed:.2f} m/s)")
    return what, obstacle


def waypoints(rng) -> tuple[str, dict]:
    shape, size = _shape(rng)

    def point():
        return np.array([rng.uniform(0.35, 1.2), rng.uniform(-0.6, 0.6), rng.uniform(0.2, 0.9)])

    p = point()
    points, times, t = [p], [0.0], 0.0
    low, high = sorted(rng.uniform(0.2, 1.5, size=2))
    while t < TRACK_S:
        q = point()
        t += np.linalg.norm(q - p) / rng.uniform(low, high)
        points.append(q), times.append(t)
        if rng.random() < 0.3:
            t += rng.uniform(0.3, 3.0)
            points.append(q), times.append(t)
        p = q
    obstacle = {"name": "obstacle", "shape": shape, "size": size, "appear_time_s": _r(rng.uniform(1.0, 6.0)),
                "waypoints": {"points": [[_r(c) for c in p] for p in points], "times_s": [_r(t) for t in times],
                              "loop": False}}
    return f"a {shape} {size} between random points at {low:.2f}-{high:.2f} m/s, pausing at some", obstacle


def parked_clearances(scenario: dict) -> tuple[float, float, float] | None:
    """True clearance of the arm parked at the start and at the goal over the run, and at their
    appearances from the arm anywhere on the straight crossing, the least over every obstacle
    (None: one appears inside the arm at the start, which the loader refuses)."""
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        yaml.safe_dump(scenario, f)
    try:
        loaded = load_scenario(f.name)
        problem = build_planning_problem(loaded, parallelism=False)
    except RminiUserError:  # the loader refuses it (it appears inside the arm at the start)
        return None
    finally:
        os.unlink(f.name)
    distances = ObstacleDistances(problem.world, 0.5)
    crossing = [problem.start_q + f * (problem.goal_q - problem.start_q) for f in np.linspace(0.0, 1.0, 11)]
    at_entry = np.inf
    for i, obstacle in enumerate(loaded.moving_obstacles):  # each where it first appears, the others absent
        placed = [None] * len(loaded.moving_obstacles)
        placed[i] = obstacle.motion.sample(obstacle.appear_time_s).position
        at_entry = min(at_entry, min(float(distances.distances(q, placed)[i]) for q in crossing))
    parked = [np.inf, np.inf]
    for t in np.arange(0.0, RUN_S, 0.02):
        samples = [o.motion.sample(t) for o in loaded.moving_obstacles]
        present = np.array([s.present for s in samples])
        if present.any():  # one query measures every obstacle present (each arm-obstacle pair on its own)
            placed = [s.position if s.present else None for s in samples]
            for k, q in enumerate((problem.start_q, problem.goal_q)):
                parked[k] = min(parked[k], float(np.min(distances.distances(q, placed)[present])))
    return parked[0], parked[1], at_entry


def mixed(rng) -> tuple[str, list, dict]:
    """Two obstacles at once (one harmonic, one on waypoints) and a sensor drawn worse than the
    demo's: 15-30 Hz, 0-15 mm noise, 0-100 ms late, 0-30 % of measurements lost."""
    what_a, a = harmonic(rng)
    what_b, b = waypoints(rng)
    a["name"], b["name"] = "swinging", "roaming"
    perception = {"rate_hz": _r(rng.uniform(15.0, 30.0)), "noise_std_m": _r(rng.uniform(0.0, 0.015)),
                  "latency_s": _r(rng.uniform(0.0, 0.1)), "dropout": _r(rng.uniform(0.0, 0.3))}
    sensor = (f"{perception['rate_hz']} Hz, {perception['noise_std_m'] * 1000:.0f} mm, "
              f"{perception['latency_s'] * 1000:.0f} ms late, {perception['dropout'] * 100:.0f} % lost")
    return f"{what_a}; and {what_b}; measured at {sensor}", [a, b], perception


def main(out: str, seed: int = 2027, battery: str = "r3", kind: str = "single"):
    """Draws COUNT motions with `seed` into OUT/{battery}_*.yaml and OUT/predictive_random{N}.yaml.
    kind "single": one obstacle, harmonic and waypoints in turn; "mixed": both at once (mixed())."""
    rng = np.random.default_rng(seed)
    names, drawn, rejected = [], 0, 0
    while len(names) < COUNT:
        if kind == "mixed":
            label = "mixed"
            what, obstacles, perception = mixed(rng)
            settings = {**PREDICTIVE, "perception": perception}
        else:
            label = "harmonic" if len(names) % 2 == 0 else "waypoints"
            what, obstacle = (harmonic if label == "harmonic" else waypoints)(rng)
            obstacles, settings = [obstacle], PREDICTIVE
        drawn += 1
        name = f"{battery}_{len(names) + 1:02d}_{label}"
        scenario = {"name": name, **POSES, "moving_obstacles": obstacles, **settings}
        clear = parked_clearances(scenario)
        if clear is None or max(clear[:2]) < MIN_PARKED_CLEARANCE_M:
            rejected += 1
            continue
        header = (f"# Drawn at random (tools/random_motions.py, seed {seed}): {what}.\n"
                  f"# Parked true clearance over {RUN_S:.0f} s: start {clear[0]:.3f} m, goal {clear[1]:.3f} m; "
                  f"at its appearance, from the arm crossing: {clear[2]:.3f} m.\n")
        dump(os.path.join(out, name + ".yaml"), header, scenario)
        names.append(name)
        print(f"{name}: {what}; parked clearance start {clear[0]:.3f} m, goal {clear[1]:.3f} m, "
              f"at its appearance from the crossing arm {clear[2]:.3f} m")
    print(f"{drawn} drawn, {rejected} rejected (no pose parked clear, or it appears inside the arm)")
    experiment = f"predictive_random{battery.lstrip('r')}"
    header = ("# Predictive mode on ten motions drawn at random after it was developed (each file says what\n"
              f"# moves how; tools/random_motions.py draws them with seed {seed}), against an obstacle-free\n"
              "# baseline (README).\n"
              f"#   rmini experiment scenarios/{experiment}.yaml --iterations 2 --duration 60\n")
    write_experiment(out, experiment, names, names[0] + ".yaml", header, obstacle_count=len(obstacles))


if __name__ == "__main__":
    # tools/random_motions.py [OUT [SEED BATTERY [KIND]]]: r3 is seed 2027, r4 seed 2028 (drawn 2026-12-23).
    args = sys.argv[1:]
    main(args[0] if args else "scenarios", *([int(args[1]), *args[2:4]] if len(args) >= 3 else []))
