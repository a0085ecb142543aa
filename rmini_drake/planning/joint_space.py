"""Joint-space planning with OMPL's planners, validity from Drake's collision checker.

OMPL calls one Python function per edge (`DrakeMotionValidator.checkMotion`), which
checks the whole edge in C++ (the world's certified `edge_free`, one
`CheckEdgeCollisionFree` call); per-state callbacks would cost a Python round trip per
sample. Every planner stops at its first exact solution (anytime planners such as RRT*
are not given extra time to improve it), the path is simplified (reduce-vertices, then
partial shortcuts, optionally rope shortcuts; OMPL's full `simplify` costs about 20 ms
here), and the result is
re-verified before it is returned (`verification.verify_path`). A path that fails
re-verification is never returned: the query reports the failure.
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from rmini_drake.errors import RminiUserError
from rmini_drake.planning import results as R
from rmini_drake.planning.results import PlanResult
from rmini_drake.planning.verification import verify_path
from rmini_drake.planning.world import PlanningWorld

# OMPL's geometric planners that the Python bindings of OMPL 2.0.1 expose and that
# MoveIt offers by default (the EST family is not exposed by these bindings).
JOINT_SPACE_PLANNERS = ("RRT", "RRTConnect", "PRM", "PRMstar", "RRTstar", "KPIECE1", "BKPIECE1",
                        "LBKPIECE1", "BITstar", "FMT", "BFMT", "InformedRRTstar", "SORRTstar",
                        "AORRTC")


# How much sparser than certified the edges a planner sees are sampled, by planner.
# Measured on the seed query in one run (medians, loaded 2-core machine): RRT grows a
# large tree of which only a few edges end on the path, so it gains most from sparse
# screens (coarseness 3: 594 ms, 10: 222-247 ms, 20: 284 ms, 40: every screened path
# failed certification); RRTConnect and PRM gain nothing beyond 3 (RRTConnect 3 / 6 /
# 10: 18.8 / 18.3 / 20.4 ms, with 0 / 1 / 17 of 50 paths planned again).
DEFAULT_SCREEN_COARSENESS = {"RRT": 10.0}
FALLBACK_SCREEN_COARSENESS = 3.0


@dataclass(frozen=True)
class PlannerSettings:
    name: str = "RRTConnect"
    time_limit_s: float = 10.0
    simplify: bool = True  # reduce vertices + partial shortcuts (about 2 ms here)
    # Also OMPL's rope shortcutting: about half the path length for about 5 ms more.
    rope_shortcuts: bool = False
    range: float = 0.0  # rad; 0 keeps the planner's default (OMPL: 20 % of the space extent)
    # Lazy certification: the planner and the simplifier see edges screened with
    # samples this many times sparser than certified (`PlanningWorld.edge_screen`); only
    # the returned path is certified. A path that fails certification is planned again
    # (`screened_attempts` times in all), then once more with certified edges throughout.
    # 1 certifies every edge the planner looks at (the behaviour before lazy checking);
    # 0 takes the planner's default (`DEFAULT_SCREEN_COARSENESS`).
    screen_coarseness: float = 0.0
    screened_attempts: int = 2

    def validate(self, where: str = "planner") -> PlannerSettings:
        if not (math.isfinite(self.time_limit_s) and self.time_limit_s > 0):
            raise RminiUserError(f"{where}.time_limit_s: must be positive, got {self.time_limit_s!r}")
        if not (math.isfinite(self.range) and self.range >= 0):
            raise RminiUserError(f"{where}.range: must be >= 0, got {self.range!r}")
        if not (math.isfinite(self.screen_coarseness) and (self.screen_coarseness >= 1 or self.screen_coarseness == 0)):
            raise RminiUserError(f"{where}.screen_coarseness: must be >= 1 (or 0: the planner's default), "
                                 f"got {self.screen_coarseness!r}")
        if self.screened_attempts < 0:
            raise RminiUserError(f"{where}.screened_attempts: must be >= 0, got {self.screened_attempts!r}")
        return self


def _to_array(state, n: int) -> np.ndarray:
    return np.array([state[i] for i in range(n)])


class DrakeValidityChecker(ob.StateValidityChecker):
    """State validity = Drake collision check of the arm at that state (and the scene snapshot)."""

    def __init__(self, si, planner: JointSpacePlanner):
        super().__init__(si)
        self._planner = weakref.proxy(planner)  # no cycle through OMPL's C++ references

    def isValid(self, state) -> bool:
        p = self._planner
        p.world.samples_checked += 1
        return p.world.config_free(_to_array(state, 6), p.obstacle_positions)


class DrakeMotionValidator(ob.MotionValidator):
    """Edge validity = the world's edge check at the planner's current coarseness (one C++ call per edge).

    Coarseness 1 is the certified check; above 1 a screen that can only be trusted when
    it rejects (`PlanningWorld.edge_screen`).
    """

    def __init__(self, si, planner: JointSpacePlanner):
        super().__init__(si)
        self._planner = weakref.proxy(planner)  # no cycle through OMPL's C++ references

    def checkMotion(self, s1, s2) -> bool:
        p = self._planner
        obstacles = p.obstacle_positions
        if p.coarseness > 1.0:
            return p.world.edge_screen(_to_array(s1, 6), _to_array(s2, 6), obstacles, obstacles, p.coarseness)
        return p.world.edge_free(_to_array(s1, 6), _to_array(s2, 6), obstacles, obstacles)


class JointSpacePlanner:
    """Plans joint paths for r_mini in a PlanningWorld with a named OMPL planner."""

    def __init__(self, world: PlanningWorld, settings: PlannerSettings = PlannerSettings()):
        if settings.name not in JOINT_SPACE_PLANNERS:
            raise RminiUserError(f"unknown planner {settings.name!r}")
        self.world = world
        self.settings = settings.validate()
        self.obstacle_positions = None
        self.coarseness = 1.0  # of the edge checks OMPL sees in the current attempt
        plant = world.plant
        self.lower = plant.GetPositionLowerLimits()[world.arm_indices]
        self.upper = plant.GetPositionUpperLimits()[world.arm_indices]
        self.space = ob.RealVectorStateSpace(6)
        bounds = ob.RealVectorBounds(6)
        for i in range(6):
            bounds.setLow(i, float(self.lower[i]))
            bounds.setHigh(i, float(self.upper[i]))
        self.space.setBounds(bounds)
        self.si = ob.SpaceInformation(self.space)
        # Keep references: OMPL holds these through the bindings, Python must keep them alive.
        self._validity = DrakeValidityChecker(self.si, self)
        self._motion = DrakeMotionValidator(self.si, self)
        self.si.setStateValidityChecker(self._validity)
        self.si.setMotionValidator(self._motion)
        self.si.setup()

    def state(self, q):
        """An OMPL state of this planner's joint space holding the joints q."""
        state = self.space.allocState()
        for i in range(6):
            state[i] = float(q[i])
        return state

    def _plan_once(self, start, goal, deadline: float):
        pdef = ob.ProblemDefinition(self.si)
        pdef.setStartAndGoalStates(self.state(start), self.state(goal))
        # Any path satisfies an infinite cost threshold, so optimising planners (RRT*,
        # PRM*, BIT*, ...) also stop at their first solution instead of the time limit.
        objective = ob.PathLengthOptimizationObjective(self.si)
        objective.setCostThreshold(ob.Cost(math.inf))
        pdef.setOptimizationObjective(objective)
        planner = getattr(og, self.settings.name)(self.si)
        if self.settings.range > 0 and hasattr(planner, "setRange"):
            planner.setRange(self.settings.range)
        planner.setProblemDefinition(pdef)
        planner.setup()
        remaining = max(1e-4, deadline - time.perf_counter())
        ptc = ob.plannerOrTerminationCondition(ob.timedPlannerTerminationCondition(remaining),
                                               ob.exactSolnPlannerTerminationCondition(pdef))
        planner.solve(ptc)
        if not pdef.hasExactSolution():
            return None, None
        path = pdef.getSolutionPath()
        raw = np.array([_to_array(s, 6) for s in path.getStates()])
        simplified = None
        if self.settings.simplify:
            simplifier = og.PathSimplifier(self.si)
            simplifier.reduceVertices(path)
            if self.settings.rope_shortcuts:
                simplifier.ropeShortcutPath(path)
            simplifier.partialShortcutPath(path)
            simplified = np.array([_to_array(s, 6) for s in path.getStates()])
        return raw, simplified

    def plan(self, start_q, goal_q, obstacle_positions=None) -> PlanResult:
        """Plans start -> goal (both joint states) against the scene (obstacles at the given snapshot)."""
        began = time.perf_counter()
        checks_before = self.world.samples_checked
        self.obstacle_positions = obstacle_positions
        start = np.asarray(start_q, dtype=float)
        goal = np.asarray(goal_q, dtype=float)

        def result(solved, reason, path=None, **extra):
            return PlanResult(solved=solved, reason=reason, planner=self.settings.name,
                              path=path if path is not None else np.zeros((0, 6)),
                              planning_time_s=time.perf_counter() - began,
                              collision_checks=self.world.samples_checked - checks_before, **extra)

        if np.any(start < self.lower - 1e-9) or np.any(start > self.upper + 1e-9):
            return result(False, R.START_OUTSIDE_LIMITS)
        if not self.world.config_free(start, obstacle_positions):
            return result(False, R.START_IN_COLLISION)
        if not self.world.config_free(goal, obstacle_positions):
            return result(False, R.GOAL_IN_COLLISION)
        # Screened attempts first (cheap edges, certified result), then a certified one.
        coarseness = self.settings.screen_coarseness or DEFAULT_SCREEN_COARSENESS.get(
            self.settings.name, FALLBACK_SCREEN_COARSENESS)
        schedule = [coarseness] * self.settings.screened_attempts if coarseness > 1.0 else []
        schedule.append(1.0)
        verification_time = 0.0
        for attempt, coarseness in enumerate(schedule, start=1):
            self.coarseness = coarseness
            raw, simplified = self._plan_once(start, goal, began + self.settings.time_limit_s)
            if raw is None:
                return result(False, R.TIMEOUT, attempts=attempt, verification_time_s=verification_time)
            verify_began = time.perf_counter()
            for candidate, was_simplified in ((simplified, True), (raw, False)):
                if candidate is not None and verify_path(self.world, candidate, obstacle_positions)[0]:
                    return result(True, R.SOLVED, candidate, simplified=was_simplified, attempts=attempt,
                                  verification_time_s=verification_time + time.perf_counter() - verify_began)
            verification_time += time.perf_counter() - verify_began
            if time.perf_counter() >= began + self.settings.time_limit_s:
                break
        return result(False, R.VERIFICATION_FAILED, attempts=attempt, verification_time_s=verification_time)
