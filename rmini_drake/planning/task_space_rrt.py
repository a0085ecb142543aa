"""The paper's task-space RRT (§3.2, Algorithm 2): OMPL's RRT over tool poses, Newton IK to joints.

States are tool poses. When RRT proposes a motion from a tree pose to a new pose, the new
pose is mapped to joints by the Newton IK seeded from the parent's joints (the paper's
getInverseKinematics with c_current = the parent), and the motion is rejected if IK fails,
if any joint would move more than `max_joint_step` rad (a jump to another IK branch, which
the arm cannot follow through the pose in between), or if the arm collides along the
joint-space edge (the motion the arm will really execute). The joints of every accepted
pose are cached, so the output is the joint path of the pose path.

Sampling, steering and connecting (measured on the seed query, see the README):

* poses are sampled as OMPL's SE3StateSpace samples them: positions uniform in the
  workspace box, orientations uniform over SO(3); RRT steers along SE(3) geodesics
  (straight in position, slerp in orientation), `DEFAULT_RANGE` per step. Sampling
  orientations only near the query's (a box of rotation vectors around the start's and
  goal's, 1.6 or 3.1 rad per axis) was measured and dropped: no faster, and at 1.6 rad
  it failed queries (a leg over the wall turns the tool 2-3 rad).
* two trees (`trees="connect"`, OMPL's RRTConnect over the same space): one from the
  start pose with the start joints, one from the goal pose with the goal joints
  (MotionPlanner's collision-free IK solution nearest the start); they meet where a
  pose of one reaches a pose of the other with joints within `max_joint_step`. One tree
  (`trees="single"`, Algorithm 2 as written: RRT with goal bias) reaches the goal's
  position in a joint branch from which the goal pose is out of the joint limits (joint
  6 a turn away) and keeps extending from the same nodes, since nearness is measured
  between poses (the planner before: 18/20 solved in 10 s, 5.2 s median).
* restarts: a search that has not solved within `RESTART_FIRST_S` is dropped and begun
  afresh with twice the budget, until the time limit (the time to a solution is
  heavy-tailed: most searches solve in a fraction of a second, a trapped one rarely).

Edges are checked lazily, as the joint-space planners' are: the trees see screened edges
(`PlanningWorld.edge_screen`, samples SCREEN_COARSENESS times sparser; a screen rejects only
for a real conflict), the returned joint path is certified (`verify_path`), and a path that
fails is planned again, then with certified edges throughout.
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
# Default step in SE(3) (OMPL's metric: metres + radians). OMPL's default (20 % of the space
# extent, about 1.0 here) routinely jumps IK branches between parent and child.
DEFAULT_RANGE = 0.25
GOAL_BIAS = 0.05  # trees="single": OMPL's default
SCREEN_COARSENESS = 3.0
SCREENED_ATTEMPTS = 2
# Restarts: the first search gets this long, each next one twice as long (until the time
# limit). Measured (20 queries each, one run): 0.05 / 0.1 / 0.25 s: 195 / 182 / 353 ms median.
RESTART_FIRST_S = 0.1


class _PoseValidity(ob.StateValidityChecker):
    """Every pose in the workspace box (see isValid)."""

    def isValid(self, state) -> bool:
        # A pose's joints depend on the tree node it is reached from: the motion validator
        # decides (the start and goal joints are checked before planning).
        return True


class _PoseMotionValidator(ob.MotionValidator):
    def __init__(self, si, planner: TaskSpaceRrt):
        super().__init__(si)
        self._planner = weakref.proxy(planner)  # no cycle through OMPL's C++ references

    def checkMotion(self, s1, s2) -> bool:
        # One end is in a tree (its joints known): the other is solved from it. (RRT extends
        # s1 -> s2 from its tree; RRTConnect's goal tree checks new -> tree node.)
        p = self._planner
        k1, k2 = p.tree_joints(s1), p.tree_joints(s2)
        q1 = k1 if k1 is not None else p.solve(s1, p.start_q if k2 is None else k2)
        if q1 is None:
            return False
        q2 = k2 if k2 is not None else p.solve(s2, q1)
        if q2 is None or np.max(np.abs(q2 - q1)) > p.max_joint_step:
            return False
        if p.coarseness > 1.0:
            free = p.world.edge_screen(q1, q2, p.obstacle_positions, p.obstacle_positions, p.coarseness)
        else:
            free = p.world.edge_free(q1, q2, p.obstacle_positions, p.obstacle_positions)
        if free:
            if k1 is None:
                p.accept(s1, q1)
            if k2 is None:
                p.accept(s2, q2)
        return free


class _Poses:
    """OMPL's SE(3) space: positions in the workspace box, orientations uniform over SO(3)."""

    def __init__(self):
        self.space = ob.SE3StateSpace()
        bounds = ob.RealVectorBounds(3)
        for i in range(3):
            bounds.setLow(i, WORKSPACE_LOW[i])
            bounds.setHigh(i, WORKSPACE_HIGH[i])
        self.space.setBounds(bounds)

    def pose_of(self, state) -> RigidTransform:
        r = state.rotation()
        return RigidTransform(RotationMatrix(Quaternion(w=r.w, x=r.x, y=r.y, z=r.z)),
                              [state.getX(), state.getY(), state.getZ()])

    def key(self, state) -> tuple:
        r = state.rotation()
        return tuple(round(v, 12) for v in (state.getX(), state.getY(), state.getZ(), r.x, r.y, r.z, r.w))

    def set_state(self, state, pose: RigidTransform) -> None:
        p, q = pose.translation(), pose.rotation().ToQuaternion()
        state.setXYZ(float(p[0]), float(p[1]), float(p[2]))
        r = state.rotation()
        r.w, r.x, r.y, r.z = q.w(), q.x(), q.y(), q.z()


class TaskSpaceRrt:
    """OMPL RRT over tool poses with Newton IK per new pose; plans to a goal pose."""

    def __init__(self, world: PlanningWorld, ik: NewtonIk, settings: PlannerSettings, *,
                 max_joint_step: float = 1.0, trees: str = "connect", goal_bias: float = GOAL_BIAS,
                 screen_coarseness: float = SCREEN_COARSENESS, restart_first_s: float = RESTART_FIRST_S):
        """screen_coarseness 1: every edge the trees see certified, one attempt. trees="single",
        screen_coarseness 1 and restart_first_s inf: the planner as it was (`rmini bench --before`)."""
        if trees not in ("connect", "single"):
            raise ValueError(f"trees must be 'connect' or 'single', got {trees!r}")
        self.world = world
        self.ik = NewtonIk(ik.kinematics, max_iterations=EDGE_IK_MAX_ITERATIONS)
        self.settings = settings.validate()
        self.max_joint_step = max_joint_step
        self.goal_bias, self.screen_coarseness = goal_bias, screen_coarseness
        self.restart_first_s = restart_first_s
        self.trees = trees
        self.goal_q = None
        self._poses = _Poses()
        self.space = self._poses.space
        self._cache: dict[tuple, np.ndarray] = {}  # joints of the poses in the tree
        self.start_q = np.zeros(6)
        self.obstacle_positions = None
        self.coarseness = 1.0  # of the edge checks OMPL sees in the current attempt

    def solve(self, state, seed_q) -> np.ndarray | None:
        """Newton IK of a pose from seed_q (None if no free, in-limit solution). Not kept: only
        poses reached by an accepted motion keep their joints (`accept`), since what IK finds
        for a pose from one parent (another branch, or nothing) must not decide for the next
        parent that tries it."""
        result = self.ik.solve(self._poses.pose_of(state), seed_q, tolerance=EDGE_IK_TOLERANCE)
        return result.q if result.converged and self.world.config_free(result.q, self.obstacle_positions) else None

    def tree_joints(self, state) -> np.ndarray | None:
        """The joints a pose in a tree was reached with (None: not in a tree)."""
        return self._cache.get(self._poses.key(state))

    def accept(self, state, q) -> None:
        """The joints a pose was reached with (a motion to it was accepted)."""
        self._cache[self._poses.key(state)] = np.asarray(q, dtype=float).copy()

    def _plan_once(self, start_pose: RigidTransform, goal_pose: RigidTransform, deadline: float):
        """One RRT run over poses: the joint path (simplified if set), or None on timeout."""
        self._cache = {}
        si = ob.SpaceInformation(self.space)
        validity, motion = _PoseValidity(si), _PoseMotionValidator(si, self)
        si.setStateValidityChecker(validity)
        si.setMotionValidator(motion)
        si.setup()
        start_state, goal_state = self.space.allocState(), self.space.allocState()
        self._poses.set_state(start_state, start_pose)
        self._poses.set_state(goal_state, goal_pose)
        self._cache[self._poses.key(start_state)] = self.start_q.copy()
        if self.goal_q is not None:
            self._cache[self._poses.key(goal_state)] = self.goal_q.copy()
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start_state, goal_state)
        if self.trees == "connect":
            planner = og.RRTConnect(si)
        else:
            planner = og.RRT(si)
            planner.setGoalBias(self.goal_bias)
        planner.setRange(self.settings.range if self.settings.range > 0 else DEFAULT_RANGE)
        planner.setProblemDefinition(pdef)
        planner.setup()
        remaining = max(1e-4, deadline - time.perf_counter())
        planner.solve(ob.plannerOrTerminationCondition(ob.timedPlannerTerminationCondition(remaining),
                                                       ob.exactSolnPlannerTerminationCondition(pdef)))
        if not pdef.hasExactSolution():
            return None
        path = pdef.getSolutionPath()
        if self.settings.simplify:
            og.PathSimplifier(si).reduceVertices(path)
        joints = [self._cache.get(self._poses.key(s)) for s in path.getStates()]
        if any(q is None for q in joints):  # cannot happen for states the validator accepted
            return np.zeros((0, 6))
        return np.array(joints)

    def plan(self, start_q, goal_pose: RigidTransform, obstacle_positions=None, goal_q=None) -> PlanResult:
        """goal_q: the goal pose's joints (MotionPlanner passes the collision-free IK solution
        nearest the start); the goal tree of "connect" is rooted there. None: the single
        tree's last step solves the goal pose from its parent (a goal tree needs goal_q)."""
        began = time.perf_counter()
        checks_before = self.world.samples_checked
        self.start_q = np.asarray(start_q, dtype=float)
        self.goal_q = None if goal_q is None else np.asarray(goal_q, dtype=float)
        self.obstacle_positions = obstacle_positions
        if self.trees == "connect" and self.goal_q is None:
            raise ValueError("TaskSpaceRrt with trees='connect' needs goal_q (the goal pose's joints)")

        def result(solved, reason, path=None, **extra):
            return PlanResult(solved=solved, reason=reason, planner=TASK_SPACE_RRT,
                              path=path if path is not None else np.zeros((0, 6)),
                              planning_time_s=time.perf_counter() - began,
                              collision_checks=self.world.samples_checked - checks_before, **extra)

        if not self.world.config_free(self.start_q, obstacle_positions):
            return result(False, R.START_IN_COLLISION)
        start_pose = self.ik.kinematics.tool_pose(self.start_q)
        deadline = began + self.settings.time_limit_s
        # Screened attempts first (cheap edges, certified result), then certified ones. A tree
        # that has not reached the goal within its budget is dropped and grown afresh with
        # twice the budget (restarts): see RESTART_FIRST_S.
        screened_left = SCREENED_ATTEMPTS if self.screen_coarseness > 1.0 else 0
        budget = self.restart_first_s
        verification_time, attempt = 0.0, 0
        while True:
            attempt += 1
            self.coarseness = self.screen_coarseness if screened_left > 0 else 1.0
            joint_path = self._plan_once(start_pose, goal_pose, min(deadline, time.perf_counter() + budget))
            if joint_path is None:
                if time.perf_counter() >= deadline:
                    return result(False, R.TIMEOUT, attempts=attempt, verification_time_s=verification_time)
                budget *= 2.0
                continue
            verify_began = time.perf_counter()
            ok = len(joint_path) > 0 and verify_path(self.world, joint_path, obstacle_positions)[0]
            verification_time += time.perf_counter() - verify_began
            if ok:
                return result(True, R.SOLVED, joint_path, simplified=self.settings.simplify, attempts=attempt,
                              verification_time_s=verification_time)
            if self.coarseness == 1.0 or time.perf_counter() >= deadline:
                return result(False, R.VERIFICATION_FAILED, attempts=attempt, verification_time_s=verification_time)
            screened_left -= 1
