"""Wiring a scenario into the full diagram (docs/DESIGN.md §1; README "Simulation").

  MovingObstacle(s) --pose--> station (SceneGraph illustration)
        | state
        v
  planning mode's systems (paper: CycleSpacePlanner -> CommandFollower) --r_mini.position--> station
        ^ position_measured <------------------------------------------------------------ station
  CollisionMonitor <-- position_measured, obstacle states (the truth: it is the referee)

The station (rmini_drake/station) is the only part that differs between simulation and
hardware; both export the same port names. The planning mode (rmini_drake/modes) decides
which planner systems go in and what obstacle knowledge they are wired to.

Predictive mode with `perception.source: lcm` (hardware only): the obstacle measurements
come from an external tracker on the station's LCM instead of the diagram's sensor,

  LcmSubscriberSystem(perception.channel) --> LcmObstacleMeasurements --measurements--> mode
                                                                      --tracker_ok--> planner's perception_ok

while the simulated obstacles still pose the illustration and are the monitor's truth.
"""

from __future__ import annotations

from dataclasses import dataclass

from drake import lcmt_drake_signal
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmSubscriberSystem
from pydrake.systems.primitives import LogVectorOutput

from rmini_drake.errors import RminiUserError
from rmini_drake.modes import PlanningHandles, planning_mode
from rmini_drake.predictive.lcm_tracker import LcmObstacleMeasurements
from rmini_drake.scenario.loader import LoadedScenario, PlanningProblem
from rmini_drake.station import StationHandles
from rmini_drake.systems.collision_monitor import CollisionMonitor, ObstacleDistances
from rmini_drake.systems.moving_obstacle import MovingObstacle


@dataclass
class SimulationDiagram:
    diagram: object
    station: object  # the station system inside `diagram`
    station_handles: StationHandles
    planning: PlanningHandles
    monitor: CollisionMonitor
    loggers: dict
    obstacle_names: list[str]
    monitor_names: list[str]
    meshcat: object | None = None  # the station's visualizer draws into it (replay.html)

    @property
    def planner(self):
        return self.planning.planner

    @property
    def visualizer(self):
        return self.station_handles.visualizer


def add_lcm_tracker(builder, scenario: LoadedScenario, station: StationHandles,
                    names: list[str]) -> LcmObstacleMeasurements:
    """A subscriber on `perception.channel` of the station's LCM feeding an LcmObstacleMeasurements."""
    perception = scenario.spec.perception
    if station.lcm is None:
        raise RminiUserError(f"{scenario.source}: perception.source: lcm needs --hardware (the tracker is heard "
                             "on the hardware station's LCM); use source: synthetic in simulation")
    subscriber = builder.AddSystem(LcmSubscriberSystem.Make(perception.channel, lcmt_drake_signal, station.lcm))
    subscriber.set_name("tracker_subscriber")
    tracker = builder.AddSystem(LcmObstacleMeasurements(names, timeout_s=perception.timeout_s))
    builder.Connect(subscriber.get_output_port(), tracker.GetInputPort("tracker_message"))
    return tracker


def build_simulation(scenario: LoadedScenario, problem: PlanningProblem, *, station: StationHandles,
                     first_target: int = 1, start_path=None) -> SimulationDiagram:
    """The full diagram around a built station (`rmini_drake.station.make_station`).

    first_target: the cycle target of the first leg (1: the arm starts at the initial
    pose; 0: it starts elsewhere, e.g. wherever the physical arm is, and goes there first).
    start_path: joint waypoints the arm follows before its first leg (out of the clearance
    margin, planning/start_state.py), or None.
    """
    spec = scenario.spec
    moving = list(scenario.moving_obstacles)
    names = [m.name for m in moving]
    builder = DiagramBuilder()
    station_system = builder.AddSystem(station.diagram)
    obstacles = {}
    for obstacle in moving:
        frame = station.obstacle_frames[obstacle.name]
        system = builder.AddSystem(MovingObstacle(obstacle.name, obstacle.motion, frame))
        builder.Connect(system.GetOutputPort("geometry_pose"), station_system.GetInputPort(f"{obstacle.name}.pose"))
        obstacles[obstacle.name] = system

    measured = station_system.GetOutputPort("r_mini.position_measured")
    perception = {}
    if spec.planning.mode == "predictive" and spec.perception.source == "lcm":
        tracker = add_lcm_tracker(builder, scenario, station, names)
        perception = dict(measurements_port=tracker.GetOutputPort("measurements"),
                          perception_ok_port=tracker.GetOutputPort("tracker_ok"))
    planning = planning_mode(spec.planning.mode).add_to_builder(
        builder, scenario=scenario, problem=problem, station=station_system, obstacles=obstacles,
        command_input=station_system.GetInputPort("r_mini.position"), position_measured=measured,
        initial_position=station.initial_position, first_target=first_target, start_path=start_path,
        meshcat=station.meshcat, **perception)

    # The monitor measures on the planning world's model (its own context): no extra plant.
    distances = ObstacleDistances(problem.world)
    monitor = builder.AddSystem(CollisionMonitor(distances, names, spec.simulation.monitor_period_s))
    builder.Connect(measured, monitor.GetInputPort("position_measured"))
    for name, system in obstacles.items():
        builder.Connect(system.GetOutputPort("state"), monitor.GetInputPort(f"{name}.state"))

    period = spec.simulation.log_period_s
    loggers = {"command": LogVectorOutput(planning.command, builder, period),
               "measured": LogVectorOutput(measured, builder, period),
               "clearance": LogVectorOutput(monitor.GetOutputPort("clearance"), builder, period),
               "cycle": LogVectorOutput(planning.cycle_status, builder, period)}
    for name, system in obstacles.items():
        loggers[f"obstacle:{name}"] = LogVectorOutput(system.GetOutputPort("state"), builder, period)
    diagram = builder.Build()
    diagram.set_name("rmini_simulation")
    return SimulationDiagram(diagram, station_system, station, planning, monitor, loggers, names, distances.names)
