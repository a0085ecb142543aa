"""Wiring a scenario into the full simulation diagram (DESIGN §1).

  MovingObstacle(s) --pose--> station (SceneGraph illustration)
        | state
        v
  CycleSpacePlanner --command_trajectory--> CommandFollower --r_mini.position--> station
        ^ position_measured <-------------------------------------------------- station
  CollisionMonitor <-- position_measured, obstacle states
  MeshcatVisualizer <-- station query_object (recorded for replay.html)

The station is the only part that differs between simulation and hardware; both export
the same port names (see sim_station).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.planning.motion_planner import MotionPlanner
from rmini_drake.planning.world import CollisionSettings, PlanningWorld
from rmini_drake.scenario.loader import LoadedScenario, PlanningProblem
from rmini_drake.simulation.collision_monitor import CollisionMonitor, ObstacleDistances
from rmini_drake.simulation.cycle_planner import CommandFollower, CycleSpacePlanner, LegPlanner
from rmini_drake.simulation.moving_obstacle import MovingObstacle
from rmini_drake.simulation.sim_station import make_sim_station

MONITOR_MARGIN_M = 1e-3  # unused by exact distance queries; a PlanningWorld needs a positive margin


@dataclass
class SimulationDiagram:
    diagram: object
    station: object
    station_handles: object
    planner: CycleSpacePlanner
    monitor: CollisionMonitor
    loggers: dict
    visualizer: object | None
    meshcat: object | None
    obstacle_names: list[str]
    monitor_names: list[str]


def cycle_targets(scenario: LoadedScenario) -> list:
    """initial, intermediates, goal, intermediates reversed: the cycle's legs end at these."""
    def goal_of(target):
        return list(target.pose) if target.pose else np.array(target.joints)
    spec = scenario.spec
    middle = [goal_of(t) for t in spec.intermediate]
    return [goal_of(spec.initial), *middle, goal_of(spec.goal), *reversed(middle)]


def build_simulation(scenario: LoadedScenario, problem: PlanningProblem, meshcat: Meshcat | None = None,
                     station_factory=None, first_target: int = 1) -> SimulationDiagram:
    """The full diagram; `station_factory(scenario)` swaps in another station (hardware).

    first_target: the cycle target of the first leg (1: the arm starts at the initial
    pose; 0: it starts elsewhere, e.g. wherever the physical arm is, and goes there first).
    """
    spec = scenario.spec
    moving = list(scenario.moving_obstacles)
    names = [m.name for m in moving]
    builder = DiagramBuilder()
    if station_factory is None:
        handles = make_sim_station(list(scenario.static_obstacles), [m.placed for m in moving],
                                   spec.simulation.time_step_s, scenario.robot_model)
    else:
        handles = station_factory(scenario)
    station = builder.AddSystem(handles.diagram)
    obstacle_systems = []
    for obstacle in moving:
        frame = handles.obstacle_frames[obstacle.name]
        system = builder.AddSystem(MovingObstacle(obstacle.name, obstacle.motion, frame))
        builder.Connect(system.GetOutputPort("geometry_pose"), station.GetInputPort(f"{obstacle.name}.pose"))
        obstacle_systems.append(system)

    kinematics = ArmKinematics.create(scenario.robot_model)
    description = kinematics.description
    motion_planner = MotionPlanner(problem.world, scenario.planner_settings(), problem.ik)
    leg_planner = LegPlanner(motion_planner, kinematics.plant, description.velocity_limits * spec.speed_scaling,
                             description.acceleration_limits * spec.speed_scaling)
    planning = spec.planning
    planner = builder.AddSystem(CycleSpacePlanner(
        leg_planner, cycle_targets(scenario), problem.start_q, names, planning.latency, planning.fixed_latency_s,
        planning.retry_delay_s, spec.simulation.planner_period_s, first_target=first_target))
    follower = builder.AddSystem(CommandFollower())
    builder.Connect(planner.GetOutputPort("command_trajectory"), follower.get_input_port())
    builder.Connect(follower.get_output_port(), station.GetInputPort("r_mini.position"))
    measured = station.GetOutputPort("r_mini.position_measured")
    builder.Connect(measured, planner.GetInputPort("position_measured"))

    monitor_world = PlanningWorld(list(scenario.static_obstacles), [m.placed for m in moving],
                                  settings=CollisionSettings(margin=MONITOR_MARGIN_M, parallelism=False),
                                  urdf_path=scenario.robot_model)
    distances = ObstacleDistances(monitor_world)
    monitor = builder.AddSystem(CollisionMonitor(distances, names, spec.simulation.monitor_period_s))
    builder.Connect(measured, monitor.GetInputPort("position_measured"))
    for name, system in zip(names, obstacle_systems):
        builder.Connect(system.GetOutputPort("state"), planner.GetInputPort(f"{name}.state"))
        builder.Connect(system.GetOutputPort("state"), monitor.GetInputPort(f"{name}.state"))

    period = spec.simulation.log_period_s
    loggers = {"command": LogVectorOutput(follower.get_output_port(), builder, period),
               "measured": LogVectorOutput(measured, builder, period),
               "clearance": LogVectorOutput(monitor.GetOutputPort("clearance"), builder, period),
               "cycle": LogVectorOutput(planner.GetOutputPort("cycle_status"), builder, period)}
    for name, system in zip(names, obstacle_systems):
        loggers[f"obstacle:{name}"] = LogVectorOutput(system.GetOutputPort("state"), builder, period)

    visualizer = None
    if meshcat is not None:
        params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1.0 / spec.output.replay_fps)
        visualizer = MeshcatVisualizer.AddToBuilder(builder, station.GetOutputPort("query_object"), meshcat, params)
    diagram = builder.Build()
    diagram.set_name("rmini_simulation")
    return SimulationDiagram(diagram, station, handles, planner, monitor, loggers, visualizer, meshcat, names,
                             distances.names)
