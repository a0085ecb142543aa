"""One run builds three MultibodyPlants: the planning world (shared by the collision monitor),
the arm-only kinematics for IK and trajectory timing, and the simulated station."""

import subprocess
import sys

from helpers import REPO

COUNT = """
import sys
from pydrake.multibody.plant import MultibodyPlant
finalised = []
original = MultibodyPlant.Finalize
def counting(self, *args, **kwargs):
    finalised.append(self)
    return original(self, *args, **kwargs)
MultibodyPlant.Finalize = counting
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.simulation.runner import build
build(load_scenario(sys.argv[1]), seed=0, meshcat=None, hardware=False, realtime_rate=0.0)
print(len(finalised))
"""


def test_a_run_builds_three_multibody_plants(tmp_path):
    scenario = tmp_path / "no_replay.yaml"
    text = (REPO / "scenarios" / "seed_dynamic_50.yaml").read_text()
    scenario.write_text(text + "\noutput:\n  replay: false\n")
    result = subprocess.run([sys.executable, "-c", COUNT, str(scenario)], capture_output=True, text=True, cwd=REPO)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "3"
