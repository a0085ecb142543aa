"""Writes the second held-out battery: scenarios/h2_*.yaml and scenarios/predictive_heldout2.yaml.

Eight motions written on 2026-12-20 before predictive mode was run on them once (README:
what they found). The random draws are seeded (2026): running this again writes the same files.

    python tools/heldout2_motions.py scenarios
"""

import os
import sys

import numpy as np
from battery_files import POSES, PREDICTIVE, dump, write_experiment

START_TOOL = np.array([0.43, 0.25, 0.42])
GOAL_TOOL = np.array([0.46, -0.29, 0.43])
TRACK_S = 70.0  # waypoint tracks run at least this long (the runs are 60 s)


def _point(p) -> list:
    return [round(float(x), 3) for x in p]


def _track(legs: list) -> dict:
    """legs: (point, seconds to reach it from the previous one); the first point is where it starts."""
    times = np.cumsum([float(seconds) for _, seconds in legs])
    return {"points": [_point(p) for p, _ in legs], "times_s": [round(float(t - times[0]), 3) for t in times],
            "loop": False}


def _duration(legs: list) -> float:
    return sum(seconds for _, seconds in legs)


def lunge_at_start(rng) -> list:
    rest, reach = (1.35, 0.25, 0.42), (0.66, 0.25, 0.42)
    legs = [(rest, 0.0)]
    while _duration(legs) < TRACK_S:
        legs += [(rest, rng.uniform(0.8, 4.0)), (reach, 0.53), (reach, rng.uniform(0.3, 2.0)),
                 (rest, rng.uniform(0.6, 1.5))]
    return [{"name": "ball", "shape": "sphere", "size": [0.06], "appear_time_s": 1.0, "waypoints": _track(legs)}]


def parked_in_path(rng) -> list:
    above, down = (0.62, 0.0, 1.4), (0.62, 0.0, 0.47)
    legs = [(above, 0.0)]
    while _duration(legs) < TRACK_S:
        legs += [(above, rng.uniform(3.0, 8.0)), (down, 1.9), (down, rng.uniform(5.0, 9.0)), (above, 1.9)]
    return [{"name": "box", "shape": "box", "size": [0.12, 0.12, 0.12], "appear_time_s": 1.0,
             "waypoints": _track(legs)}]


def fast_dash(rng) -> list:
    legs, side = [((0.6, -1.2, 0.5), 0.0)], -1
    while _duration(legs) < TRACK_S:
        legs.append(((0.6, 1.2 * side, 0.5), rng.uniform(1.5, 5.0)))  # waits where it is
        side = -side
        legs.append(((0.6, 1.2 * side, 0.5), 1.6))  # 2.4 m in 1.6 s
    return [{"name": "post", "shape": "cylinder", "size": [0.05, 1.0], "appear_time_s": 1.0,
             "waypoints": _track(legs)}]


def tilted_swing(rng) -> list:
    return [{"name": "ball", "shape": "sphere", "size": [0.07], "appear_time_s": 3.0,
             "harmonic": {"center": [0.62, 0.0, 0.6], "axis": [0.5, 0.6, 0.62], "amplitude_m": 0.5,
                          "frequency_hz": 0.25}}]


def three_spheres(rng) -> list:
    def ball(name, appear, center, axis, amplitude, frequency):
        return {"name": name, "shape": "sphere", "size": [0.05], "appear_time_s": appear,
                "harmonic": {"center": center, "axis": axis, "amplitude_m": amplitude, "frequency_hz": frequency}}
    return [ball("a", 2.0, [0.95, 0.12, 0.45], [1, 0, 0], 0.45, 0.2),
            ball("b", 4.0, [0.78, 0.0, 0.5], [0, 1, 0], 0.6, 0.3),
            ball("c", 6.0, [0.55, -0.05, 0.85], [0, 0, 1], 0.35, 0.17)]


def random_fast(rng) -> list:
    p = np.array([1.1, 0.0, 0.5])
    legs = [(p, 0.0)]
    while _duration(legs) < TRACK_S + 2.0:
        q = np.array([rng.uniform(0.62, 1.1), rng.uniform(-0.5, 0.5), rng.uniform(0.3, 0.7)])
        legs.append((q, np.linalg.norm(q - p) / rng.uniform(0.5, 1.5)))
        p = q
        if rng.random() < 0.4:
            legs.append((q, rng.uniform(0.3, 1.5)))  # a pause
    return [{"name": "ball", "shape": "sphere", "size": [0.07], "appear_time_s": 2.0, "waypoints": _track(legs)}]


def goal_squatter(rng) -> list:
    far = np.array([0.9, -0.6, 0.43])
    drift_s = np.linalg.norm(far - GOAL_TOOL) / 0.15
    legs = [(far, 0.0)]
    while _duration(legs) < TRACK_S:
        legs += [(far, rng.uniform(2.0, 6.0)), (GOAL_TOOL, drift_s), (GOAL_TOOL, rng.uniform(3.0, 6.0)),
                 (far, drift_s)]
    return [{"name": "box", "shape": "box", "size": [0.1, 0.1, 0.1], "appear_time_s": 1.0, "waypoints": _track(legs)}]


def blurred_sideways(rng) -> list:
    return [{"name": "cylinder", "shape": "cylinder", "size": [0.08, 1.0], "appear_time_s": 3.0,
             "harmonic": {"center": [0.78, 0.0, 0.5], "axis": [0, 1, 0], "amplitude_m": 0.6, "frequency_hz": 0.25}}]


# name: (what moves how, the obstacles (drawn in this order from one generator), overrides)
MOTIONS = {
    "h2_lunge_at_start": ("A sphere (6 cm) lunging along -x at 1.3 m/s toward the start pose's tool, stopping 23 cm "
                          "short, at irregular times.", lunge_at_start, {}),
    "h2_parked_in_path": ("A box (12 cm) coming down into the middle of the crossing path and staying there 5-9 s, "
                          "then away 3-8 s.", parked_in_path, {}),
    "h2_fast_dash": ("A thin post (5 cm) dashing across the path along y at 1.5 m/s, both ways, at irregular "
                     "intervals.", fast_dash, {}),
    "h2_tilted_swing": ("A sphere (7 cm) swinging at 0.25 Hz on a tilted 3-D line through the path; its low end "
                        "passes the goal pose.", tilted_swing, {}),
    "h2_three_spheres": ("Three spheres (5 cm) on three axes at 0.2, 0.3 and 0.17 Hz, appearing at 2, 4 and 6 s.",
                         three_spheres, {}),
    "h2_random_fast": ("A sphere (7 cm) between random points in front of the arm at 0.5-1.5 m/s, pausing at some; "
                       "never repeats.", random_fast, {}),
    "h2_goal_squatter": ("A box (10 cm) drifting at 0.15 m/s onto the goal pose's tool position, sitting there "
                         "3-6 s, drifting off.", goal_squatter, {}),
    "h2_blurred_sideways": ("A cylinder swinging sideways at 0.25 Hz seen by a poor sensor: 15 Hz, 1.5 cm noise, "
                            "100 ms late, 30 % lost.", blurred_sideways,
                            {"perception": {"rate_hz": 15.0, "noise_std_m": 0.015, "latency_s": 0.1,
                                            "dropout": 0.3}}),
}
# The generator's draws, in the order the files were first written (each motion's track depends on it).
DRAW_ORDER = ["h2_lunge_at_start", "h2_parked_in_path", "h2_fast_dash", "h2_tilted_swing", "h2_three_spheres",
              "h2_random_fast", "h2_goal_squatter", "h2_blurred_sideways"]


def main(out: str):
    rng = np.random.default_rng(2026)
    for name in DRAW_ORDER:
        description, obstacles, overrides = MOTIONS[name]
        scenario = {"name": name, **POSES, "moving_obstacles": obstacles(rng), **PREDICTIVE, **overrides}
        dump(os.path.join(out, name + ".yaml"),
              f"# {description}\n# Written for predictive mode after its development (tools/heldout2_motions.py).\n",
              scenario)
    header = ("# Predictive mode on eight more motions written after it was developed (each file says what\n"
              "# moves how; tools/heldout2_motions.py writes them), against an obstacle-free baseline (README).\n"
              "#   rmini experiment scenarios/predictive_heldout2.yaml --iterations 2 --duration 60\n")
    write_experiment(out, "predictive_heldout2", DRAW_ORDER, "h2_tilted_swing.yaml", header)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenarios")
