"""The planning world: r_mini, a floor and obstacles, behind Drake's SceneGraphCollisionChecker.

Edges are *certified*, not just sampled: every configuration is checked with a clearance
margin m (padding on all robot pairs), and an edge is sampled so that no point of the arm
moves more than 2 m between samples (`displacement_bound`). Any configuration between two
samples is within m of one of them, so if every sample keeps clearance m the whole edge
is collision-free: thin obstacles cannot slip between samples, at any edge length.

Static obstacles are welded to the world. Moving obstacles are free bodies of the
checker's plant, so their pose is part of every configuration the checker sees
(docs/DESIGN.md §3b: poses set in the checker's contexts do not stick). A checker configuration
is therefore the arm's 6 joints plus 7 values (qw qx qy qz x y z) per moving obstacle;
`PlanningWorld.full_configuration` builds one. The obstacles' coordinates carry zero
weight in the distance metric, so edge step size counts arm motion only, and an edge
whose two ends hold different obstacle poses is a space-time check (the obstacle is
interpolated along with the arm).
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common import Parallelism
from pydrake.planning import LinearDistanceAndInterpolationProvider, RobotDiagramBuilder, SceneGraphCollisionChecker

from rmini_drake.arm_model import add_r_mini
from rmini_drake.errors import RminiUserError
from rmini_drake.paths import ROBOT_URDF
from rmini_drake.planning.displacement_bound import joint_displacement_bounds
from rmini_drake.robot_description import RobotDescription, load_robot_description
from rmini_drake.scene import ABSENT_POSITION, PlacedObstacle, register_scene

__all__ = ["ABSENT_POSITION", "CollisionSettings", "PlacedObstacle", "PlanningWorld"]  # the scene's, re-exported


DEFAULT_MARGIN_M = 0.025  # the clearance margin scenarios get unless they say otherwise (planner.margin_m)


@dataclass(frozen=True)
class CollisionSettings:
    # Clearance margin (m): every checked configuration keeps this distance from the
    # scene and between non-adjacent links; edges are sampled at most 2 * margin of
    # point motion apart, which certifies them collision-free.
    margin: float = DEFAULT_MARGIN_M
    parallelism: bool = True  # batched checks use all cores
    # One edge's samples on all cores too. Off by default: a planning query checks many
    # short edges, where the threads' start-up eats most of the gain (1.4x on 10-sample
    # edges, quiet 2-core machine), and when another process holds a core each parallel
    # edge waits for a descheduled thread: RRTConnect's median went from 26 ms (serial)
    # to 270 ms (parallel) in the same run on this shared machine.
    parallel_edges: bool = False

    def validate(self, where: str = "collision") -> CollisionSettings:
        if not (math.isfinite(self.margin) and self.margin > 0):
            raise RminiUserError(f"{where}.margin: must be a positive distance in metres, "
                                 f"got {self.margin!r}")
        return self


class PlanningWorld:
    """A SceneGraphCollisionChecker over r_mini and a scene."""

    def __init__(self, static_obstacles: list[PlacedObstacle] = (),
                 moving_obstacles: list[PlacedObstacle] = (),
                 settings: CollisionSettings = CollisionSettings(),
                 urdf_path: Path | str = ROBOT_URDF, description: RobotDescription | None = None):
        self.settings = settings.validate()
        self.displacement_bounds = joint_displacement_bounds(description or load_robot_description())
        self.samples_checked = 0  # configurations checked by edge_free / edges_free
        # Edges (checker configurations at both ends) whose screen passed -> its intervals.
        self._screened: dict[tuple[bytes, bytes], int] = {}
        self._free_configs: dict[bytes, bool] = {}  # config_free results per exact configuration
        self.static_obstacles = list(static_obstacles)
        self.moving_obstacles = list(moving_obstacles)
        builder = RobotDiagramBuilder(time_step=0.0)
        plant = builder.plant()
        self.arm = add_r_mini(plant, urdf_path)
        # Each obstacle a body of its own (static ones welded, moving ones free): see scene.registration.
        scene = register_scene(plant, self.static_obstacles, self.moving_obstacles, collision=True)
        self.obstacle_bodies = scene.obstacle_bodies
        self._moving_bodies = scene.moving_bodies
        plant.Finalize()
        self.diagram = builder.Build()
        self.plant = self.diagram.plant()
        self.num_positions = self.plant.num_positions()
        self.arm_indices = np.array([self.plant.get_joint(j).position_start()
                                     for j in self.plant.GetJointIndices(self.arm)
                                     if self.plant.get_joint(j).num_positions() == 1])
        self.obstacle_starts = [body.floating_positions_start() for body in self._moving_bodies]
        self._moving_extra = [0.0] * len(self._moving_bodies)  # set_moving_padding's growth per moving obstacle
        weights = np.zeros(self.num_positions)
        weights[self.arm_indices] = 1.0
        self.checker = SceneGraphCollisionChecker(
            model=self.diagram,
            robot_model_instances=[self.arm],
            distance_and_interpolation_provider=LinearDistanceAndInterpolationProvider(
                self.plant, weights),
            edge_step_size=0.05,  # replaced per edge by edge_free()
            env_collision_padding=settings.margin,
            self_collision_padding=settings.margin,
            implicit_context_parallelism=Parallelism.Max() if settings.parallelism else Parallelism(1),
        )

    def set_moving_padding(self, extra_m) -> None:
        """Grows each moving obstacle by `extra_m[k]` metres beyond the margin (signed
        distance: an exact Minkowski growth of its shape, not an approximation; down to
        -margin, the bare shape). Checks made under other paddings are forgotten when it changes."""
        extra = [float(e) for e in extra_m]
        floor = -self.settings.margin
        if len(extra) != len(self._moving_bodies) or not all(np.isfinite(e) and e >= floor for e in extra):
            raise ValueError(f"set_moving_padding: expected {len(self._moving_bodies)} finite distances >= "
                             f"{floor} (-margin), got {extra_m!r}")
        if extra == self._moving_extra:
            return
        self._moving_extra = extra
        robot_bodies = self.plant.GetBodyIndices(self.arm)
        for body, grow in zip(self._moving_bodies, extra):
            for robot_body in robot_bodies:
                self.checker.SetPaddingBetween(robot_body, body.index(), self.settings.margin + grow)
        self._free_configs.clear()
        self._screened.clear()

    @contextmanager
    def moving_padding(self, extra_m):
        """set_moving_padding(extra_m) for the body of a `with`, then back to none."""
        self.set_moving_padding(extra_m)
        try:
            yield self
        finally:
            self.set_moving_padding([0.0] * len(self._moving_bodies))

    def full_configuration(self, q_arm, obstacle_positions=None) -> np.ndarray:
        """The checker's q: arm joints plus each moving obstacle at the given position.

        obstacle_positions: one xyz (or None for 'absent') per moving obstacle; obstacles
        keep the identity orientation (cylinders stand upright).
        """
        q = np.zeros(self.num_positions)  # every entry is set below: arm joints, then each obstacle
        q[self.arm_indices] = q_arm
        for k, start in enumerate(self.obstacle_starts):
            position = None if obstacle_positions is None else obstacle_positions[k]
            q[start:start + 4] = (1.0, 0.0, 0.0, 0.0)
            q[start + 4:start + 7] = ABSENT_POSITION if position is None else position
        return q

    def config_free(self, q_arm, obstacle_positions=None) -> bool:
        """Drake's check of one configuration; results are kept per exact configuration
        (the scene of a world never changes), since a query asks about its start and goal
        several times (planner, OMPL's own start/goal checks, re-verification)."""
        q = self.full_configuration(q_arm, obstacle_positions)
        key = q.tobytes()
        free = self._free_configs.get(key)
        if free is None:
            if len(self._free_configs) > 20000:
                self._free_configs.clear()
            free = self._free_configs[key] = bool(self.checker.CheckConfigCollisionFree(q))
        return free

    def edge_samples(self, qa, qb, obstacles_a=None, obstacles_b=None) -> int:
        """Intervals needed to certify the straight edge qa -> qb (obstacles moving along too)."""
        motion = float(self.displacement_bounds @ np.abs(np.asarray(qb) - np.asarray(qa)))
        if obstacles_a is not None and obstacles_b is not None:
            for pa, pb in zip(obstacles_a, obstacles_b):
                if pa is not None and pb is not None:
                    motion += float(np.linalg.norm(np.asarray(pb) - np.asarray(pa)))
        return max(1, math.ceil(motion / (2.0 * self.settings.margin)))

    def edge_free(self, qa, qb, obstacles_a=None, obstacles_b=None) -> bool:
        """Certified check of the straight joint-space edge qa -> qb.

        obstacles_a/_b: moving-obstacle positions at the two ends (None: absent); the
        obstacles are interpolated along with the arm, giving a space-time check.
        """
        return self._sampled_edge_free(qa, qb, obstacles_a, obstacles_b, 1.0)

    def edge_screen(self, qa, qb, obstacles_a=None, obstacles_b=None, coarseness: float = 3.0) -> bool:
        """A cheaper, NOT certified check of qa -> qb: samples `coarseness` times sparser.

        Every sample still keeps the clearance margin, so a False is a real conflict (the
        edge holds a configuration closer than the margin) while a True is only likely:
        a thin obstacle may pass between samples. qa is taken as already checked (a
        planner's edges start at states it has validated) and is not checked again.
        Planners use screens to prune; a path built from screened edges must pass
        `edge_free` on every segment before it is returned.
        """
        if not (math.isfinite(coarseness) and coarseness >= 1.0):
            raise ValueError(f"coarseness must be >= 1, got {coarseness!r}")
        return self._sampled_edge_free(qa, qb, obstacles_a, obstacles_b, coarseness)

    def _probes_free(self, full_a, full_b, intervals: int) -> bool:
        """Checks a screened edge's midpoint, then its quarter points, before sweeping it.

        Drake's edge check walks from qa and stops at the first conflict; an edge the
        planner proposes usually reaches an obstacle far from its start, so probing in
        bisection order rejects most colliding edges after a sample or two.
        """
        fractions = (0.5, 0.25, 0.75) if intervals >= 8 else (0.5,) if intervals >= 4 else ()
        for s in fractions:
            self.samples_checked += 1
            if not self.checker.CheckConfigCollisionFree(full_a + (full_b - full_a) * s):
                return False
        return True

    def _sampled_edge_free(self, qa, qb, obstacles_a, obstacles_b, coarseness: float) -> bool:
        qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        intervals = self.edge_samples(qa, qb, obstacles_a, obstacles_b)
        screening = coarseness > 1.0
        if screening:
            intervals = max(1, math.ceil(intervals / coarseness))
        full_a = self.full_configuration(qa, obstacles_a)
        full_b = self.full_configuration(qb, obstacles_b if obstacles_b is not None else obstacles_a)
        arm_distance = float(np.linalg.norm(qb - qa))
        if arm_distance < 1e-9:
            # Only the obstacles move: Drake's arm-weighted metric sees a zero-length edge.
            self.samples_checked += intervals + 1
            samples = [full_a + (full_b - full_a) * s for s in np.linspace(0.0, 1.0, intervals + 1)]
            return bool(all(self.checker.CheckConfigsCollisionFree(
                samples, parallelize=Parallelism.Max() if self.settings.parallel_edges else Parallelism(1))))
        if screening:
            if not self._probes_free(full_a, full_b, intervals):
                return False
            self.samples_checked += intervals
            if intervals == 1:
                return bool(self.checker.CheckConfigCollisionFree(full_b))
            # Sweep from the first sample after qa: intervals - 1 equal intervals to qb.
            sweep_a = full_a + (full_b - full_a) / intervals
            self.checker.set_edge_step_size(arm_distance / intervals * (1.0 + 1e-9))
            free = bool(self._edge_check(sweep_a, full_b))
            if free:
                if len(self._screened) > 20000:
                    self._screened.clear()
                self._screened[(full_a.tobytes(), full_b.tobytes())] = intervals
            return free
        self.samples_checked += intervals + 1
        key_a, key_b = full_a.tobytes(), full_b.tobytes()
        for start, end, key in ((full_a, full_b, (key_a, key_b)), (full_b, full_a, (key_b, key_a))):
            screened = self._screened.get(key)
            if screened is not None and intervals > screened:
                return self._complete_screened_edge(start, end, intervals, screened)
        # Drake samples ceil(distance / step) equal intervals; make that exactly `intervals`
        # (a step a hair longer than distance / intervals: shorter would add one more).
        self.checker.set_edge_step_size(arm_distance / intervals * (1.0 + 1e-9))
        return self._edge_check(full_a, full_b)

    def _edge_check(self, full_a, full_b) -> bool:
        if self.settings.parallel_edges:
            return bool(self.checker.CheckEdgeCollisionFreeParallel(full_a, full_b))
        return bool(self.checker.CheckEdgeCollisionFree(full_a, full_b))

    def _complete_screened_edge(self, full_a, full_b, intervals: int, screened: int) -> bool:
        """Certifies an edge a -> b whose `screened` equal intervals already passed a screen.

        The certified sampling is refined to screened * ceil(intervals / screened) equal
        intervals (at least `intervals`, so no coarser than the certificate needs), whose
        every ceil(intervals / screened)-th sample after a is one the screen checked in
        this world with the same margin; only the others, and a, are checked now.
        """
        step = math.ceil(intervals / screened)
        total = screened * step
        fractions = [j / total for j in range(total) if j % step or j == 0]
        self.samples_checked += len(fractions) - (intervals + 1)  # the caller counted intervals + 1
        samples = [full_a + (full_b - full_a) * s for s in fractions]
        return bool(all(self.checker.CheckConfigsCollisionFree(
            samples, parallelize=Parallelism.Max() if self.settings.parallel_edges else Parallelism(1))))

    def colliding_pairs(self, q_arm, obstacle_positions=None) -> list[tuple[str, str]]:
        """Names of the geometry pairs in contact at q (for error messages and tests)."""
        plant, context = self.plant, self.checker.plant_context()
        self.checker.UpdatePositions(self.full_configuration(q_arm, obstacle_positions))
        query = plant.get_geometry_query_input_port().Eval(context)
        inspector = query.inspector()
        pairs = []
        for pair in query.ComputePointPairPenetration():
            names = sorted(inspector.GetName(g) for g in (pair.id_A, pair.id_B))
            pairs.append((names[0], names[1]))
        return sorted(set(pairs))

    def clearance(self, q_arm, obstacle_positions=None) -> float:
        """Smallest signed distance (m, margin not subtracted) between the arm and anything it may touch."""
        clearance = self.checker.CalcRobotClearance(
            self.full_configuration(q_arm, obstacle_positions), 10.0)
        distances = clearance.distances()  # Drake reports distance minus padding
        return float(np.min(distances)) + self.settings.margin if len(distances) else float("inf")
