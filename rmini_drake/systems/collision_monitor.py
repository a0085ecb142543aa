"""CollisionMonitor: signed distance between the simulated arm and every obstacle, at a fixed rate.

The simulated plant does not own the obstacles (a scripted proximity geometry would make
it throw), so the distances are measured on a model that does: the run's PlanningWorld
(the arm, the static obstacles and the moving ones as free bodies, registered by
rmini_drake.scene.register_scene), on a context of the monitor's own (the collision
filters below are set in that context only, the checker's contexts are untouched). Each update sets that
model to the arm's measured joints and the obstacles' true poses and asks SceneGraph for
the signed distance of every (arm geometry, obstacle geometry) pair.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.containers import namedview
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Role
from pydrake.systems.framework import BasicVector, LeafSystem

from rmini_drake.planning.world import PlanningWorld
from rmini_drake.systems.moving_obstacle import unpack_state

NO_CONTACT = -1.0
MonitorRecord = namedview("MonitorRecord", ["first_contact_time_s", "min_clearance_m", "contact_obstacle"])


class ObstacleDistances:
    """Signed distances arm <-> each obstacle on a PlanningWorld's own context.

    Only arm-obstacle pairs are candidates (arm-arm, floor and obstacle-obstacle pairs are
    filtered out in this context), and SceneGraph computes them in one call with a cut-off:
    distances below `cutoff_m` are exact; an obstacle farther than that from every link
    reports the cut-off itself (a lower bound), which keeps each 10 ms update cheap.
    """

    def __init__(self, world: PlanningWorld, cutoff_m: float = 0.5):
        self.world = world
        self.cutoff_m = cutoff_m
        self._root = world.diagram.CreateDefaultContext()
        plant = world.plant
        self._plant_context = plant.GetMyMutableContextFromRoot(self._root)
        self._plant, self._query_port = plant, plant.get_geometry_query_input_port()
        inspector = self._query_port.Eval(self._plant_context).inspector()

        def geometries(body):
            frame = plant.GetBodyFrameIdOrThrow(body.index())
            return list(inspector.GetGeometries(frame, Role.kProximity))

        arm = [g for index in plant.GetBodyIndices(world.arm) for g in geometries(plant.get_body(index))]
        self.names = list(world.obstacle_bodies)
        self._owner = {g: k for k, name in enumerate(self.names) for g in geometries(world.obstacle_bodies[name])}
        named = set(arm) | set(self._owner)
        everything_else = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g not in named]
        scene_graph = world.diagram.scene_graph()
        filters = scene_graph.collision_filter_manager(scene_graph.GetMyMutableContextFromRoot(self._root))
        filters.Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(arm)))
        filters.Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(list(self._owner) + everything_else)))
        filters.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(arm), GeometrySet(everything_else)))

    def distances(self, q_arm, obstacle_positions) -> np.ndarray:
        """Signed distance (m) from the arm to each obstacle in `self.names` order, capped at the cut-off."""
        self._plant.SetPositions(self._plant_context, self.world.full_configuration(q_arm, obstacle_positions))
        pairs = self._query_port.Eval(self._plant_context).ComputeSignedDistancePairwiseClosestPoints(self.cutoff_m)
        # Every pair left by the filters is (arm, obstacle). Reading a pair's ids builds Python
        # objects (a fifth of a query's cost on a slow machine): with one obstacle the nearest
        # pair is all that is needed.
        if len(self.names) == 1:
            return np.array([min((pair.distance for pair in pairs), default=self.cutoff_m)])
        result = np.full(len(self.names), self.cutoff_m)
        for pair in pairs:
            k = self._owner.get(pair.id_A, self._owner.get(pair.id_B))
            if k is not None and pair.distance < result[k]:
                result[k] = pair.distance
        return result

    def by_name(self, q_arm, obstacle_positions) -> dict[str, float]:
        """`distances` keyed by obstacle name."""
        return dict(zip(self.names, self.distances(q_arm, obstacle_positions).tolist()))


class CollisionMonitor(LeafSystem):
    """Watches arm-obstacle clearance; records first contact and the minimum clearance.

    .. pydrake_system::

        name: collision_monitor
        input_ports:
        - position_measured
        - <name>.state
        output_ports:
        - clearance

    position_measured: the simulated arm's joints (6).
    <name>.state: one per moving obstacle, [x, y, z, vx, vy, vz, present] (7).
    clearance: [min over obstacles, then one per obstacle] (m), as of the last update;
        an absent moving obstacle reports +inf.
    Discrete state, updated every `period_s`, two groups: the record (`MonitorRecord`:
    first_contact_time_s, -1 until contact; min_clearance_m; contact_obstacle, the index of
    the obstacle touched first, -1) and the latest clearance per obstacle.
    """

    def __init__(self, distances: ObstacleDistances, moving_names: list[str], period_s: float):
        super().__init__()
        self.set_name("collision_monitor")
        self.distances = distances
        self._n = len(distances.names)
        self._moving_index = {name: distances.names.index(name) for name in moving_names}
        self._measured = self.DeclareVectorInputPort("position_measured", 6)
        self._obstacle_ports = [self.DeclareVectorInputPort(f"{name}.state", 7) for name in moving_names]
        self._record = self.DeclareDiscreteState(BasicVector([NO_CONTACT, np.inf, -1.0]))  # MonitorRecord fields
        self._clearances = self.DeclareDiscreteState(BasicVector(np.full(self._n, np.inf)))
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("clearance", 1 + self._n, self._calc_clearance,
                                     prerequisites_of_calc={self.xd_ticket()})

    def _get_record(self, context):
        return MonitorRecord(context.get_discrete_state(self._record).get_value().copy())

    def _update(self, context, discrete_state):
        record = self._get_record(context)
        positions, present = [], np.ones(self._n, dtype=bool)
        for name, port in zip(self._moving_index, self._obstacle_ports):
            is_present, position, _ = unpack_state(port.Eval(context))
            positions.append(position if is_present else None)
            present[self._moving_index[name]] = is_present
        clearances = self.distances.distances(self._measured.Eval(context), positions or None)
        clearances[~present] = np.inf
        nearest = float(np.min(clearances)) if self._n else np.inf
        record.min_clearance_m = min(record.min_clearance_m, nearest)
        if record.first_contact_time_s < 0 and nearest < 0:
            record.first_contact_time_s = context.get_time()
            record.contact_obstacle = float(np.argmin(clearances))
        discrete_state.get_mutable_vector(self._record).SetFromVector(record[:])
        discrete_state.get_mutable_vector(self._clearances).SetFromVector(clearances)

    def _calc_clearance(self, context, output):
        values = context.get_discrete_state(self._clearances).get_value()
        output.SetFromVector(np.concatenate([[np.min(values) if self._n else np.inf], values]))

    def first_contact(self, context) -> tuple[float | None, str | None]:
        record = self._get_record(context)
        if record.first_contact_time_s < 0:
            return None, None
        return float(record.first_contact_time_s), self.distances.names[int(record.contact_obstacle)]

    def min_clearance(self, context) -> float:
        return float(self._get_record(context).min_clearance_m)
