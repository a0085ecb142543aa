"""What the held-out battery writers share: the cycle poses, predictive run settings, and the files they write."""

import os

import yaml

POSES = {"initial": {"pose": [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]},
         "goal": {"pose": [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]}}
PREDICTIVE = {"planning": {"mode": "predictive", "latency": "measured"},
              "perception": {"rate_hz": 30.0, "noise_std_m": 0.005, "latency_s": 0.03},
              "speed_scaling": 0.5, "duration_s": 60.0}


def dump(path: str, header: str, data: dict):
    with open(path, "w") as f:
        f.write(header)
        yaml.safe_dump(data, f, sort_keys=False, default_flow_style=None, width=120)


def write_experiment(out: str, name: str, scenarios: list[str], baseline_scenario: str, header: str, *,
                     obstacle_count: int = 1):
    """The experiment file: one row per scenario (labelled by its name less the 3-letter prefix)
    against an obstacle-free row (baseline_scenario with its obstacle_count obstacles never appearing), 2 seeds."""
    rows = [{"label": s[3:], "scenario": s + ".yaml", "baseline": "obstacle-free"} for s in scenarios]
    rows.append({"label": "obstacle-free", "scenario": baseline_scenario,
                 "set": [f"moving_obstacles[{i}].appear_time_s=1000000" for i in range(obstacle_count)]})
    dump(os.path.join(out, name + ".yaml"), header,
         {"name": name, "iterations": 2, "first_seed": 1, "workers": 2, "random_obstacle_phase": False, "rows": rows})
