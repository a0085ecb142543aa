"""One planning interface over every planner: start joints + goal (joints or pose) -> PlanResult.

Planners are selected by name: the OMPL joint-space planners (`JOINT_SPACE_PLANNERS`)
and the paper's task-space RRT (`TaskSpaceRRT`). A pose goal, given in the paper's
`[qx, qy, qz, qw, x, y, z]` form or as a RigidTransform, is turned into joints with the
Newton IK, choosing the collision-free solution nearest the start (`goals`); the
task-space RRT plans to the pose itself. Resolved pose goals are cached per
(goal, start), since a benchmark asks the same query many times.
"""

from __future__ import annotations

import time

import numpy as np
from ompl import util as ompl_util
from pydrake.math import RigidTransform

from rmini_drake.errors import RminiUserError
from rmini_drake.newton_ik import NewtonIk
from rmini_drake.planning.goals import GoalResolver, is_pose_goal
from rmini_drake.planning.joint_space import JOINT_SPACE_PLANNERS, JointSpacePlanner, PlannerSettings
from rmini_drake.planning.results import PlanResult
from rmini_drake.planning.task_space_rrt import TASK_SPACE_RRT, TaskSpaceRrt
from rmini_drake.planning.world import PlanningWorld
from rmini_drake.poses import as_rigid_transform

PLANNER_NAMES = (*JOINT_SPACE_PLANNERS, TASK_SPACE_RRT)

_seeded_with: int | None = None


def seed_ompl(seed: int) -> None:
    """Seeds OMPL's global RNG; OMPL honours only the first seed of a process.

    Every planner and sampler draws its own seed from that global generator when it is
    created, so a process that seeds first and then plans the same queries in the same
    order gets the same results. A second, different seed in one process is an error
    rather than a silent non-determinism.
    """
    global _seeded_with
    if _seeded_with is None:
        ompl_util.setLogLevel(ompl_util.LOG_WARN)
        ompl_util.RNG.setSeed(max(1, int(seed)))  # OMPL treats 0 as "unseeded"
        _seeded_with = int(seed)
    elif _seeded_with != int(seed):
        raise RminiUserError(f"OMPL was already seeded with {_seeded_with} in this process; "
                             f"seed {seed} cannot take effect (run a separate process)")


def check_planner_name(name: str) -> str:
    if name not in PLANNER_NAMES:
        raise RminiUserError(f"unknown planner {name!r} (choose from {', '.join(PLANNER_NAMES)})")
    return name


class MotionPlanner:
    """A named planner bound to a planning world."""

    def __init__(self, world: PlanningWorld, settings: PlannerSettings, ik: NewtonIk | None = None, *,
                 task_space_options: dict | None = None):
        """task_space_options: keyword arguments of TaskSpaceRrt (its sampling; for comparisons)."""
        check_planner_name(settings.name)
        self.world = world
        self.settings = settings.validate()
        self.ik = ik or NewtonIk()
        self.goals = GoalResolver(self.ik, world)
        self._goal_cache: dict[tuple, tuple] = {}
        if settings.name == TASK_SPACE_RRT:
            self._task_space = TaskSpaceRrt(world, self.ik, settings, **(task_space_options or {}))
        else:
            self._joint_space = JointSpacePlanner(world, settings)

    def resolve_goal(self, goal, start_q, obstacle_positions=None):
        """GoalResolution for `goal` from `start_q`, cached for static scenes."""
        key = None
        if obstacle_positions is None:
            # The goal as given (pose values or joints): converting it to a transform
            # first cost about 0.3 ms per query on a loaded machine.
            values = goal.GetAsMatrix4() if isinstance(goal, RigidTransform) else goal
            key = (isinstance(goal, RigidTransform), tuple(np.round(np.asarray(values, dtype=float).ravel(), 12)),
                   tuple(np.round(start_q, 12)))
            if key in self._goal_cache:
                return self._goal_cache[key]
        began = time.perf_counter()
        resolution = self.goals.resolve(goal, np.asarray(start_q, dtype=float), obstacle_positions)
        value = (resolution, time.perf_counter() - began)
        if key is not None:
            self._goal_cache[key] = value
        return value

    def plan(self, start_q, goal, obstacle_positions=None) -> PlanResult:
        start_q = np.asarray(start_q, dtype=float)
        resolution, _ = self.resolve_goal(goal, start_q, obstacle_positions)
        if resolution.q is None:
            return PlanResult(solved=False, reason=resolution.reason, planner=self.settings.name)
        if self.settings.name == TASK_SPACE_RRT:  # its goal tree is rooted at the resolved joints
            pose = as_rigid_transform(goal, "goal") if is_pose_goal(goal) else \
                self.ik.kinematics.tool_pose(np.asarray(goal, dtype=float))
            return self._task_space.plan(start_q, pose, obstacle_positions, goal_q=resolution.q)
        return self._joint_space.plan(start_q, resolution.q, obstacle_positions)
