"""Running the real `rmini` command in a subprocess, as a user would."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def run_rmini(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "rmini_drake.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, cwd=REPO)


def assert_one_line_error(result, *fragments):
    """Exit code 2, one line on stderr containing every fragment, no traceback."""
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def sphere_scene(radius_m: float):
    """(scenario, problem): seed_dynamic_50 in predictive mode, its cylinder made a sphere of
    radius_m (an obstacle small enough to come at the arm from any side)."""
    from rmini_drake.scenario.loader import build_planning_problem, load_scenario
    scenario = load_scenario(REPO / "scenarios" / "seed_dynamic_50.yaml",
                             overrides={"planning.mode": "predictive", "moving_obstacles[0].shape": "sphere",
                                        "moving_obstacles[0].size": [radius_m]})
    return scenario, build_planning_problem(scenario, parallelism=False)
