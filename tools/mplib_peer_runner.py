"""mplib peer runner: plans the benchmark queries with mplib (OMPL + FCL) and writes timings.

Runs INSIDE the mplib virtual environment (`.venv-mplib`, mplib 0.2.1, numpy < 2) and
imports nothing from rmini_drake or pydrake: only mplib, numpy and the standard library.

    .venv-mplib/bin/python rmini_drake/benchmarks/mplib_peer_runner.py \
        --input query.json --output result.json

query.json keys: urdf, srdf (null or path), move_group, planner, queries, time_limit_s,
seed, start, goal, boxes [{name, size, pose}], floor {size, pose}, resolution (null or
number), simplify; optional: rrt_range (default 0.1, what `Planner.plan_qpos` passes),
srdf_mode ("adjacent", the default, or "mplib_generate"), include_paths (false; true
adds each row's waypoints as "path", e.g. to re-check them in Drake). Poses are
[qx, qy, qz, qw, x, y, z].

What mplib 0.2.1 does and does not let a caller set (read from its source):

- Planner: `OMPLPlanner.plan` hard-codes `og::RRTConnect`. No other planner exists in
  0.2.x (0.1.x offered "RRTConnect" and "RRTstar", never plain "RRT"). Any other name
  writes a result with an "error" and exits 2.
- Resolution: mplib never calls `setStateValidityCheckingResolution`, so OMPL's default
  longest-valid-segment fraction 0.01 applies. The state space is a CompoundStateSpace of
  one 1-D RealVectorStateSpace per joint, and `CompoundStateSpace::validSegmentCount` takes
  the MAX over joints of ceil(|dq_i| / (0.01 * range_i)): an edge is checked at points
  where no joint moves more than 1 % of its own range (r_mini: 0.044 to 0.063 rad per
  joint, up to about 0.14 rad in the Euclidean joint norm). A requested number cannot be
  applied; it is recorded and flagged.
- Range: the compound space's distance is the L1 sum of |dq_i| (all weights 1), so
  rrt_range is an L1 joint-space step in rad.
- Seed: `mplib.set_global_seed` seeds std::srand, OMPL's RNG and FCL's RNG; called once.
- An invalid (colliding) start is silently replaced by a random nearby valid state and
  the path is prefixed with the original start; the runner refuses such a query instead
  (exit 3). Revolute goals are also tried shifted by +-2 pi when that stays in the limits.

The runner plans with `planner.planner.plan` (the OMPL call `plan_qpos` makes), timed
alone with time.perf_counter; `plan_qpos`'s TOPP-RA time parameterisation afterwards is
left out, as it is not planning. Each returned path (piecewise linear between OMPL's
waypoints) is re-checked with mplib's own collision check at <= 0.01 rad steps in the
Euclidean joint norm; paths with a colliding sample count as clipped.
"""

from __future__ import annotations

import argparse
import glob
import json
import math
import platform
import re
import shutil
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import mplib
import numpy as np
from mplib import Pose
from mplib.collision_detection import fcl

SUPPORTED_PLANNERS = ("RRTConnect",)
DEFAULT_RRT_RANGE = 0.1  # Planner.plan_qpos's default
OMPL_DEFAULT_SEGMENT_FRACTION = 0.01
DENSE_CHECK_STEP_RAD = 0.01
EXIT_UNSUPPORTED = 2
EXIT_INVALID_QUERY = 3


def _ompl_version() -> str | None:
    libs = Path(mplib.__file__).resolve().parent.parent / "mplib.libs"
    for lib in glob.glob(str(libs / "libompl-*.so.*")):
        match = re.search(r"\.so\.([0-9.]+)$", lib)
        if match:
            return match.group(1)
    return None


def _copy_urdf(urdf: Path, into: Path) -> Path:
    """Copy the URDF into `into`, pointing relative mesh file names back at the original."""
    text = urdf.read_text()

    def absolutise(match):
        name = match.group(2)
        if name.startswith(("/", "package://", "file://")):
            return match.group(0)
        return f'{match.group(1)}{(urdf.parent / name).resolve()}{match.group(3)}'

    text = re.sub(r'(filename=")([^"]+)(")', absolutise, text)
    copy = into / urdf.name
    copy.write_text(text)
    return copy


def _adjacent_srdf(urdf: Path, into: Path) -> Path:
    """An SRDF that disables only parent/child link pairs: what MultibodyPlant filters."""
    root = ET.parse(urdf).getroot()
    robot = ET.Element("robot", {"name": root.get("name", "robot")})
    for joint in root.findall("joint"):
        parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
        ET.SubElement(robot, "disable_collisions",
                      {"link1": parent, "link2": child, "reason": "Adjacent"})
    path = into / (urdf.stem + "_adjacent.srdf")
    ET.ElementTree(robot).write(path, xml_declaration=True, encoding="utf-8")
    return path


def _box_object(name: str, size, pose) -> fcl.FCLObject:
    qx, qy, qz, qw, x, y, z = (float(v) for v in pose)
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    shape = fcl.CollisionObject(fcl.Box(*(float(s) for s in size)), Pose())
    # mplib's Pose quaternion is (w, x, y, z).
    return fcl.FCLObject(name, Pose(p=[x, y, z], q=[qw / norm, qx / norm, qy / norm, qz / norm]),
                         [shape], [Pose()])


def _world_fixed_links(planner: mplib.Planner, rng: np.random.Generator) -> list[str]:
    """Links whose pose no joint moves (the root and links welded to it)."""
    model = planner.pinocchio_model
    names = model.get_link_names()
    lo, hi = planner.joint_limits[:, 0], planner.joint_limits[:, 1]
    poses = []
    for _ in range(3):
        model.compute_forward_kinematics(rng.uniform(lo, hi))
        poses.append([model.get_link_pose(i).to_transformation_matrix() for i in range(len(names))])
    return [name for i, name in enumerate(names)
            if all(np.allclose(poses[0][i], p[i], atol=1e-9) for p in poses[1:])]


class MplibWorld:
    def __init__(self, query: dict, workdir: Path):
        urdf = _copy_urdf(Path(query["urdf"]), workdir)
        srdf_mode = query.get("srdf_mode", "adjacent")
        if query.get("srdf"):
            srdf = workdir / Path(query["srdf"]).name
            shutil.copyfile(query["srdf"], srdf)
            self.srdf_used = f"given: {query['srdf']}"
        elif srdf_mode == "adjacent":
            srdf = _adjacent_srdf(urdf, workdir)
            self.srdf_used = "generated: parent/child link pairs disabled (MultibodyPlant's default filter)"
        elif srdf_mode == "mplib_generate":
            from mplib.urdf_utils import generate_srdf  # writes <urdf>_mplib.srdf into workdir
            srdf = generate_srdf(urdf)
            self.srdf_used = "mplib generate_srdf (adjacent + collides at q=0 + sampled always/never)"
        else:
            raise ValueError(f"unknown srdf_mode {srdf_mode!r}")
        self.disabled_pairs = sorted(
            (e.get("link1"), e.get("link2"))
            for e in ET.parse(srdf).getroot().findall("disable_collisions"))
        self.planner = mplib.Planner(urdf=str(urdf), srdf=str(srdf), move_group=query["move_group"])
        self.world = self.planner.planning_world
        self.object_names = []
        objects = list(query.get("boxes") or [])
        if query.get("floor"):
            objects.append({"name": "floor", **query["floor"]})
        for obj in objects:
            self.world.add_object(_box_object(obj["name"], obj["size"], obj["pose"]))
            self.object_names.append(obj["name"])
        # Geometry welded to the world never moves relative to the scene: Drake filters
        # those pairs, so allow them here too (the base cylinder sits on the floor).
        self.fixed_links = _world_fixed_links(self.planner, np.random.default_rng(0))
        acm = self.world.get_allowed_collision_matrix()
        for link in self.fixed_links:
            if self.object_names:
                acm.set_entry(link, self.object_names, True)
        self.joint_limits = self.planner.joint_limits[self.planner.move_group_joint_indices]

    def collisions(self, q) -> list[dict]:
        found = (self.planner.check_for_self_collision(np.asarray(q, float))
                 + self.planner.check_for_env_collision(np.asarray(q, float)))
        return [{"a": c.link_name1, "b": c.link_name2 if c.object_name2 == c.object_name1
                 else c.object_name2, "type": c.collision_type} for c in found]

    def colliding(self, q) -> bool:
        self.world.set_qpos_all(np.asarray(q, float))
        return bool(self.world.is_state_colliding())

    def dense_colliding_samples(self, path: np.ndarray, step: float = DENSE_CHECK_STEP_RAD) -> int:
        count = 0
        for a, b in zip(path[:-1], path[1:]):
            n = max(1, math.ceil(np.linalg.norm(b - a) / step))
            for k in range(n + 1):
                if self.colliding(a + (b - a) * (k / n)):
                    count += 1
        return count


def _resolution_facts(joint_limits: np.ndarray) -> dict:
    ranges = joint_limits[:, 1] - joint_limits[:, 0]
    per_joint = OMPL_DEFAULT_SEGMENT_FRACTION * ranges
    return {
        "resolution_used": OMPL_DEFAULT_SEGMENT_FRACTION,
        "resolution_per_joint_rad": [round(float(v), 6) for v in per_joint],
        "resolution_max_euclidean_step_rad": round(float(np.linalg.norm(per_joint)), 6),
        "resolution_note": (
            "OMPL's default longest-valid-segment FRACTION (0.01), which mplib 0.2.1 neither "
            "sets nor exposes. The space is a CompoundStateSpace of one 1-D real space per "
            "joint and CompoundStateSpace::validSegmentCount takes the max over joints of "
            "ceil(|dq_i| / (0.01 * range_i)): an edge is validated at points where no joint "
            "moves more than 1% of its own range (resolution_per_joint_rad, in rad); the "
            "Euclidean joint-space spacing is at most resolution_max_euclidean_step_rad."),
    }


def _summary(rows: list[dict]) -> dict:
    times = np.array([r["planning_time_s"] for r in rows], float)
    solved = np.array([r["solved"] for r in rows], bool)
    return {
        "median_s": float(np.median(times)) if len(times) else None,
        "p95_s": float(np.percentile(times, 95)) if len(times) else None,
        "success_rate": float(solved.mean()) if len(rows) else None,
        "median_solved_s": float(np.median(times[solved])) if solved.any() else None,
        "p95_solved_s": float(np.percentile(times[solved], 95)) if solved.any() else None,
        "time_stats_note": ("median_s/p95_s over all queries, a failed query counting its "
                            "whole elapsed time; *_solved_s over solved queries only"),
    }


def run(query: dict) -> tuple[dict, int]:
    planner_name = query.get("planner", "RRTConnect")
    result = {
        "mplib_version": mplib.__version__,
        "numpy_version": np.__version__,
        "python_version": platform.python_version(),
        "ompl_version": _ompl_version(),
        "planner": planner_name,
        "queries": int(query["queries"]),
        "time_limit_s": float(query["time_limit_s"]),
        "seed": int(query.get("seed", 0)),
        "simplify": bool(query.get("simplify", True)),
        "rrt_range": float(query.get("rrt_range", DEFAULT_RRT_RANGE)),
        "rrt_range_note": ("RRTConnect's maximum step (OMPL setRange), an L1 joint-space "
                           "distance in rad (sum of |dq_i|: the compound space's metric); "
                           "0 leaves OMPL's default (mplib sets the range only when positive)"),
        "timed_call": "planner.planner.plan (OMPLPlanner.plan: solve + simplify), no TOPP",
        "dense_check_step_rad": DENSE_CHECK_STEP_RAD,
        "rows": [],
    }
    if planner_name not in SUPPORTED_PLANNERS:
        result.update(error=(f"planner {planner_name!r} is not available in mplib "
                             f"{mplib.__version__}: OMPLPlanner.plan hard-codes RRTConnect "
                             "(0.1.x offered RRTConnect and RRTstar; no version offers RRT)"),
                      median_s=None, p95_s=None, success_rate=None,
                      paths_colliding_when_densely_checked=None)
        return result, EXIT_UNSUPPORTED

    with tempfile.TemporaryDirectory(prefix="mplib_peer_") as tmp:
        world = MplibWorld(query, Path(tmp))
        result.update(_resolution_facts(world.joint_limits))
        requested = query.get("resolution")
        result["resolution_requested"] = requested
        result["resolution_applied"] = requested is None
        if requested is not None:
            result["resolution_warning"] = ("mplib 0.2.1 exposes no validity-checking "
                                            "resolution; the requested value was NOT applied")
        result["srdf_used"] = world.srdf_used
        result["disabled_link_pairs"] = world.disabled_pairs
        result["world_fixed_links_allowed_against_scene"] = world.fixed_links
        result["scene_objects"] = world.world.get_object_names()

        start = np.array(query["start"], float)
        goal = np.array(query["goal"], float)
        lo, hi = world.joint_limits[:, 0], world.joint_limits[:, 1]
        mid = 0.5 * (start + goal)
        sanity = {
            "start_collisions": world.collisions(start),
            "goal_collisions": world.collisions(goal),
            "start_within_limits": bool(np.all((start >= lo) & (start <= hi))),
            "goal_within_limits": bool(np.all((goal >= lo) & (goal <= hi))),
            "straight_line_midpoint_collisions": world.collisions(mid),
            "straight_line_colliding_samples": world.dense_colliding_samples(np.stack([start, goal])),
        }
        result["sanity"] = sanity
        problems = [k for k in ("start_collisions", "goal_collisions") if sanity[k]]
        problems += [k for k in ("start_within_limits", "goal_within_limits") if not sanity[k]]
        if problems:
            result.update(error=f"invalid query for mplib: {problems}", median_s=None,
                          p95_s=None, success_rate=None,
                          paths_colliding_when_densely_checked=None)
            return result, EXIT_INVALID_QUERY

        mplib.set_global_seed(result["seed"])
        ompl = world.planner.planner
        clipped = 0
        for i in range(result["queries"]):
            world.planner.robot.set_qpos(world.planner.pad_move_group_qpos(start), True)
            t0 = time.perf_counter()
            status, path = ompl.plan(start, [goal], time=result["time_limit_s"],
                                     range=result["rrt_range"], simplify=result["simplify"])
            elapsed = time.perf_counter() - t0
            solved = status == "Exact solution"
            row = {"query": i, "solved": solved, "planning_time_s": elapsed, "status": status,
                   "path_length_rad": None, "waypoints": 0, "dense_colliding_samples": None}
            if solved:
                path = np.asarray(path, float)
                row["path_length_rad"] = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
                row["waypoints"] = int(len(path))
                row["ends_match"] = bool(np.allclose(path[0], start, atol=1e-9)
                                         and np.allclose(path[-1], goal, atol=1e-9))
                row["dense_colliding_samples"] = world.dense_colliding_samples(path)
                clipped += row["dense_colliding_samples"] > 0
                if query.get("include_paths"):
                    row["path"] = path.tolist()
            result["rows"].append(row)
        result.update(_summary(result["rows"]))
        result["path_length_note"] = "sum of Euclidean joint-space segment lengths, rad"
        result["paths_colliding_when_densely_checked"] = int(clipped)
    return result, 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--input", required=True, type=Path)
    parser.add_argument("--output", required=True, type=Path)
    args = parser.parse_args(argv)
    query = json.loads(args.input.read_text())
    result, code = run(query)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(result, indent=2) + "\n")
    if "error" in result:
        print(f"mplib_peer_runner: {result['error']}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
