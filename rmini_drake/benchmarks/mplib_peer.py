"""The mplib peer, host side: hands the benchmark's queries to tools/mplib_peer_runner.py.

mplib 0.2.1 pins numpy < 2, which clashes with our environment, so it lives in its own
virtual environment (`make peer-env` creates `.venv-mplib`) and runs as a subprocess
that imports nothing of ours. It plans the same joint-space query (our IK solutions of
the scenario's poses) on the same URDF and boxes, with its own FCL collision checking.
The runner and its environment are a source checkout's (`tools/`, `.venv-mplib`), not
the installed package's: `rmini bench --peer mplib` runs from the repository root.
"""

from __future__ import annotations

import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from rmini_drake.errors import RminiUserError
from rmini_drake.poses import pose_to_paper_form
from rmini_drake.scenario.loader import PlanningProblem
from rmini_drake.scene.shapes import FLOOR_SIZE

PEER_PYTHON = Path(".venv-mplib") / "bin" / "python"
RUNNER = Path("tools") / "mplib_peer_runner.py"


def run_mplib_peer(problem: PlanningProblem, planner: str, queries: int, time_limit_s: float,
                   seed: int, python: Path = PEER_PYTHON) -> dict:
    """Runs the peer; returns its result.json (rows, median_s, p95_s, resolution facts...)."""
    if not Path(python).exists():
        raise RminiUserError(f"mplib peer environment not found ({python}): run `make peer-env` first "
                             "(from the repository root)")
    if not RUNNER.is_file():
        raise RminiUserError(f"{RUNNER} not found: the mplib peer runs from the repository root")
    boxes = []
    for obstacle in problem.scenario.static_obstacles:
        if obstacle.shape.kind != "box":
            raise RminiUserError(f"the mplib peer runner supports box obstacles only, "
                                 f"got a {obstacle.shape.kind} ({obstacle.name})")
        boxes.append({"name": obstacle.name, "size": list(obstacle.shape.size),
                      "pose": pose_to_paper_form(obstacle.pose).tolist()})
    query = {"urdf": str(problem.scenario.robot_model), "srdf": None, "move_group": "r_mini_tool",
             "planner": planner, "queries": queries, "time_limit_s": time_limit_s, "seed": seed,
             "start": np.asarray(problem.start_q).tolist(), "goal": np.asarray(problem.goal_q).tolist(),
             "boxes": boxes, "floor": {"size": list(FLOOR_SIZE), "pose": [0, 0, 0, 1, 0, 0, -FLOOR_SIZE[2] / 2]},
             "resolution": None, "simplify": True}
    with tempfile.TemporaryDirectory(prefix="rmini_mplib_") as tmp:
        query_path, result_path = Path(tmp) / "query.json", Path(tmp) / "result.json"
        query_path.write_text(json.dumps(query))
        completed = subprocess.run([str(python), str(RUNNER), "--input", str(query_path),
                                    "--output", str(result_path)], capture_output=True, text=True,
                                   timeout=queries * time_limit_s + 300)
        if not result_path.exists():
            raise RuntimeError(f"mplib peer failed (exit {completed.returncode}): {completed.stderr[-2000:]}")
        return json.loads(result_path.read_text())
