"""The paper's task-space RRT (§3.2, Algorithm 2): OMPL's RRT over poses, Newton IK to joints.

States are tool poses (q, t) in OMPL's SE(3) space. When RRT proposes a motion from a
tree pose to a new pose, the new pose is mapped to joints by the Newton IK seeded from
the parent's joints (the paper's getInverseKinematics with c_current = the parent), and
the motion is rejected if IK fails, if any joint would move more than
`max_joint_step` rad (a jump to another IK branch, which the arm cannot follow through
the pose in between), or if the arm collides along the joint-space edge (the motion the
arm will really execute, checked with the world's certified edge check). The joints of
every accepted pose are cached, so the output is the joint path of the pose path.
"""

from __future__ import annotations

import time
import weakref

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from rmini_drake.newton_ik import NewtonIk
from rmini_drake.planning import results as R
from rmini_drake.planning.joint_space import PlannerSettings
from rmini_drake.planning.results import PlanResult
from rmini_drake.planning.verification import verify_path
from rmini_drake.planning.world import PlanningWorld

TASK_SPACE_RRT = "TaskSpaceRRT"
# Workspace box for sampled tool positions (m): r_mini reaches about 0.8 m from joint 2.
WORKSPACE_LOW = (-0.9, -0.9, 0.0)
WORKSPACE_HIGH = (0.9, 0.9, 1.2)
EDGE_IK_TOLERANCE = 1e-4
# A new pose is one RRT step from its parent, so Newton converges in a few iterations
# when it converges at all; capping it makes unreachable samples cheap to reject.
EDGE_IK_MAX_ITERATIONS = 15
# Default step in SE(3) (OMPL's metric: metres + radians). OMPL's default (20 % of the
# space extent, about 1.0 here) routinely jumps IK branches between parent and child.
DEFAULT_RANGE = 0.25


def _pose_of(state) -> RigidTransform:
    rotation = state.rotation()
    quaternion = Quaternion(w=rotation.w, x=rotation.x, y=rotation.y, z=rotation.z)
    return RigidTransform(RotationMatrix(quaternion), [state.getX(), state.getY(), state.getZ()])


def _key(state) -> tuple:
    rotation = state.rotation()
    return tuple(round(v, 12) for v in (state.getX(), state.getY(), state.getZ(),
                                        rotation.x, rotation.y, rotation.z, rotation.w))


class _PoseValidity(ob.StateValidityChecker):
    """A pose is valid if it has cached joints, or IK from the start joints finds free ones."""

    def __init__(self, si, planner: TaskSpaceRrt):
        super().__init__(si)
        self._planner = weakref.proxy(planner)  # no cycle through OMPL's C++ references

    def isValid(self, state) -> bool:
        return self._planner.joints_for(state, self._planner.start_q) is not None


class _PoseMotionValidator(ob.MotionValidator):
    def __init__(self, si, planner: TaskSpaceRrt):
        super().__init__(si)
        self._planner = weakref.proxy(planner)  # no cycle through OMPL's C++ references

    def checkMotion(self, s1, s2) -> bool:
        p = self._planner
        q1 = p.joints_for(s1, p.start_q)
        if q1 is None:
            return False
        q2 = p.joints_for(s2, q1)
        if q2 is None or np.max(np.abs(q2 - q1)) > p.max_joint_step:
            return False
        return p.world.edge_free(q1, q2, p.obstacle_positions, p.obstacle_positions)


class TaskSpaceRrt:
    """OMPL RRT in SE(3) with Newton IK per new pose; plans to a goal pose."""

    def __init__(self, world: PlanningWorld, ik: NewtonIk, settings: PlannerSettings,
                 max_joint_step: float = 1.0):
        self.world = world
        self.ik = NewtonIk(ik.kinematics, max_iterations=EDGE_IK_MAX_ITERATIONS)
        self.settings = settings.validate()
        self.max_joint_step = max_joint_step
        self.space = ob.SE3StateSpace()
        bounds = ob.RealVectorBounds(3)
        for i in range(3):
            bounds.setLow(i, WORKSPACE_LOW[i])
            bounds.setHigh(i, WORKSPACE_HIGH[i])
        self.space.setBounds(bounds)
        self.si = ob.SpaceInformation(self.space)
        self._validity = _PoseValidity(self.si, self)
        self._motion = _PoseMotionValidator(self.si, self)
        self.si.setStateValidityChecker(self._validity)
        self.si.setMotionValidator(self._motion)
        self.si.setup()
        self._cache: dict[tuple, np.ndarray | None] = {}
        self.start_q = np.zeros(6)
        self.obstacle_positions = None

    def joints_for(self, state, seed_q) -> np.ndarray | None:
        """Cached joints of a pose, else Newton IK from seed_q (None if no free, in-limit solution)."""
        key = _key(state)
        if key in self._cache:
            return self._cache[key]
        result = self.ik.solve(_pose_of(state), seed_q, tolerance=EDGE_IK_TOLERANCE)
        q = result.q if result.converged and self.world.config_free(result.q, self.obstacle_positions) else None
        self._cache[key] = q
        return q

    def _state(self, pose: RigidTransform):
        state = self.space.allocState()
        p = pose.translation()
        q = pose.rotation().ToQuaternion()
        state.setXYZ(float(p[0]), float(p[1]), float(p[2]))
        rotation = state.rotation()
        rotation.w, rotation.x, rotation.y, rotation.z = q.w(), q.x(), q.y(), q.z()
        return state

    def plan(self, start_q, goal_pose: RigidTransform, obstacle_positions=None) -> PlanResult:
        began = time.perf_counter()
        checks_before = self.world.samples_checked
        self.start_q = np.asarray(start_q, dtype=float)
        self.obstacle_positions = obstacle_positions
        self._cache = {}

        def result(solved, reason, path=None, **extra):
            return PlanResult(solved=solved, reason=reason, planner=TASK_SPACE_RRT,
                              path=path if path is not None else np.zeros((0, 6)),
                              planning_time_s=time.perf_counter() - began,
                              collision_checks=self.world.samples_checked - checks_before, **extra)

        if not self.world.config_free(self.start_q, obstacle_positions):
            return result(False, R.START_IN_COLLISION)
        start_state = self._state(self.ik.kinematics.tool_pose(self.start_q))
        self._cache[_key(start_state)] = self.start_q.copy()
        goal_state = self._state(goal_pose)
        pdef = ob.ProblemDefinition(self.si)
        pdef.setStartAndGoalStates(start_state, goal_state)
        planner = og.RRT(self.si)
        planner.setRange(self.settings.range if self.settings.range > 0 else DEFAULT_RANGE)
        planner.setProblemDefinition(pdef)
        planner.setup()
        remaining = max(1e-4, began + self.settings.time_limit_s - time.perf_counter())
        planner.solve(ob.plannerOrTerminationCondition(ob.timedPlannerTerminationCondition(remaining),
                                                       ob.exactSolnPlannerTerminationCondition(pdef)))
        if not pdef.hasExactSolution():
            return result(False, R.TIMEOUT)
        path = pdef.getSolutionPath()
        if self.settings.simplify:
            og.PathSimplifier(self.si).reduceVertices(path)
        joints = [self._cache.get(_key(s)) for s in path.getStates()]
        if any(q is None for q in joints):  # cannot happen for states the validator accepted
            return result(False, R.VERIFICATION_FAILED)
        joint_path = np.array(joints)
        verify_began = time.perf_counter()
        ok, _ = verify_path(self.world, joint_path, obstacle_positions)
        if not ok:
            return result(False, R.VERIFICATION_FAILED, verification_time_s=time.perf_counter() - verify_began)
        return result(True, R.SOLVED, joint_path, simplified=self.settings.simplify,
                      verification_time_s=time.perf_counter() - verify_began)
