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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rmini_drake.errors import RminiUserError
from rmini_drake.poses import pose_to_paper_form
from rmini_drake.scenario.loader import PlanningProblem
from rmini_drake.scene.shapes import FLOOR_SIZE

PEER_PYTHON = Path(".venv-mplib") / "bin" / "python"
RUNNER = Path("tools") / "mplib_peer_runner.py"


@dataclass(frozen=True)
class PeerSetting:
    """One way of calling mplib: RRTConnect's range (0: OMPL's default) and simplification."""

    label: str
    rrt_range: float
    simplify: bool


# What a user of mplib could pick: `Planner.plan_qpos`'s range 0.1 (what its docs and
# examples use) or OMPL's default range (mplib calls setRange only for a positive range:
# 20 % of the space's extent), each with and without mplib's path simplification. The
# comparison is against the fastest of them, measured in the same run.
PEER_SETTINGS = (
    PeerSetting("range 0.1; simplify (plan_qpos)", 0.1, True),
    PeerSetting("range 0.1; no simplify", 0.1, False),
    PeerSetting("OMPL default range; simplify", 0.0, True),
    PeerSetting("OMPL default range; no simplify", 0.0, False),
)


def _merge_blocks(blocks: list[dict]) -> dict:
    """One result from the same setting's runs on consecutive blocks of queries."""
    merged = {**blocks[0], "rows": []}
    for block in blocks:
        if block.get("error"):
            return {**block, "rows": merged["rows"]}
        for row in block["rows"]:
            merged["rows"].append({**row, "query": len(merged["rows"])})
    times = np.array([r["planning_time_s"] for r in merged["rows"]], dtype=float)
    merged["median_s"] = float(np.median(times)) if len(times) else None
    merged["p95_s"] = float(np.percentile(times, 95)) if len(times) else None
    merged["queries"] = len(merged["rows"])
    merged["paths_colliding_when_densely_checked"] = sum(
        b.get("paths_colliding_when_densely_checked") or 0 for b in blocks)
    merged["seeds"] = [b.get("seed") for b in blocks]
    return merged


def run_mplib_peer_settings(problem: PlanningProblem, planner: str, queries: int, time_limit_s: float,
                            seed: int, settings: tuple[PeerSetting, ...] = PEER_SETTINGS,
                            python: Path = PEER_PYTHON, plan_ours: Callable[[], object] | None = None,
                            block: int = 10) -> dict:
    """Runs the peer at each setting; returns the fastest run's result (by median) with
    every run under "settings" (each with its "label") and the fastest's label under "fastest".

    The machine is shared, so its load changes within a run. With `plan_ours` (one of our
    queries, returning its PlanResult), ours and every peer setting take turns in blocks
    of `block` queries (the peer seeded seed + block index), and our interleaved timings
    are returned under "ours_interleaved": the ratios then compare like with like.
    """
    runs: dict[str, list[dict]] = {s.label: [] for s in settings}
    ours: list[dict] = []
    for index, first in enumerate(range(0, queries, block)):
        count = min(block, queries - first)
        if plan_ours is not None:
            for _ in range(count):
                result = plan_ours()
                ours.append({"query": len(ours), "solved": result.solved,
                             "planning_time_s": result.planning_time_s})
        for setting in settings:
            run = run_mplib_peer(problem, planner, count, time_limit_s, seed + index, python=python,
                                 rrt_range=setting.rrt_range, simplify=setting.simplify)
            runs[setting.label].append(run)
    merged = [{**_merge_blocks(runs[s.label]), "label": s.label} for s in settings]
    usable = [r for r in merged if not r.get("error") and r.get("median_s") is not None]
    extra = {"settings": merged, "block_queries": block}
    if ours:
        times = np.array([r["planning_time_s"] for r in ours])
        extra["ours_interleaved"] = {"rows": ours, "median_s": float(np.median(times)),
                                     "p95_s": float(np.percentile(times, 95)),
                                     "solved": int(sum(r["solved"] for r in ours))}
    if not usable:
        return {**merged[0], **extra, "fastest": None}
    fastest = min(usable, key=lambda r: r["median_s"])
    return {**fastest, **extra, "fastest": fastest["label"]}


def run_mplib_peer(problem: PlanningProblem, planner: str, queries: int, time_limit_s: float,
                   seed: int, python: Path = PEER_PYTHON, rrt_range: float | None = None,
                   simplify: bool = True) -> dict:
    """Runs the peer; returns its result.json (rows, median_s, p95_s, resolution facts...).

    rrt_range: None keeps the runner's default (0.1, as `plan_qpos`); 0 is OMPL's default.
    """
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
             "resolution": None, "simplify": bool(simplify)}
    if rrt_range is not None:
        query["rrt_range"] = float(rrt_range)
    with tempfile.TemporaryDirectory(prefix="rmini_mplib_") as tmp:
        query_path, result_path = Path(tmp) / "query.json", Path(tmp) / "result.json"
        query_path.write_text(json.dumps(query))
        completed = subprocess.run([str(python), str(RUNNER), "--input", str(query_path),
                                    "--output", str(result_path)], capture_output=True, text=True,
                                   timeout=queries * time_limit_s + 300)
        if not result_path.exists():
            raise RuntimeError(f"mplib peer failed (exit {completed.returncode}): {completed.stderr[-2000:]}")
        return json.loads(result_path.read_text())
