"""The simulated arm station: r_mini in a MultibodyPlant with position-controlled joints.

`make_sim_station` returns a Diagram with the exported ports every station has (the
hardware station exports the same names, so the rest of the diagram cannot tell them
apart):

  input  r_mini.position             commanded joint positions (6)
  output r_mini.position_measured    joint positions (6)
  output r_mini.velocity_estimated   joint velocities (6)
  output r_mini.fault                0 when healthy (1); the simulation never faults
  output query_object                SceneGraph query object (for meshcat)
  input  <obstacle>.pose             FramePoseVector per moving obstacle (illustration)

Inside: a discrete MultibodyPlant (SAP) whose joint actuators are PD-controlled
(implicit in the solver, stable at the 4 ms step); the desired velocity comes from a
discrete derivative of the commanded position, as in Drake's manipulation station.
Obstacles are illustration geometry only: the plant would refuse proximity geometry it
does not own, and contact is measured by the CollisionMonitor instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import GeometryFrame, GeometryInstance, IllustrationProperties, MakePhongIllustrationProperties
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer, StateInterpolatorWithDiscreteDerivative

from rmini_drake.arm_model import add_r_mini
from rmini_drake.planning.world import FLOOR_COLOR, OBSTACLE_COLOR, PlacedObstacle
from rmini_drake.shapes import FLOOR_SIZE, ShapeSpec

# PD gains: full effort at 10 mrad of error; damping kp / 20 (about critical for these inertias).
POSITION_ERROR_AT_FULL_EFFORT = 0.01


@dataclass
class StationHandles:
    diagram: object
    plant: object
    scene_graph: object
    arm: object
    obstacle_frames: dict  # moving obstacle name -> FrameId


def _illustration(color) -> IllustrationProperties:
    return MakePhongIllustrationProperties(np.asarray(color, dtype=float))


def add_scene_illustration(plant, scene_graph, static_obstacles, moving_obstacles) -> dict:
    """Floor and static obstacles on the plant's world body; moving ones as their own source."""
    world = plant.world_body()
    plant.RegisterVisualGeometry(world, RigidTransform([0, 0, -FLOOR_SIZE[2] / 2]),
                                 ShapeSpec("box", FLOOR_SIZE).to_drake(), "floor", FLOOR_COLOR)
    for obstacle in static_obstacles:
        plant.RegisterVisualGeometry(world, obstacle.pose, obstacle.shape.to_drake(), obstacle.name, OBSTACLE_COLOR)
    frames = {}
    for obstacle in moving_obstacles:
        source = scene_graph.RegisterSource(f"moving_obstacle_{obstacle.name}")
        frame = scene_graph.RegisterFrame(source, GeometryFrame(obstacle.name))
        geometry = scene_graph.RegisterGeometry(
            source, frame, GeometryInstance(RigidTransform(), obstacle.shape.to_drake(), obstacle.name))
        scene_graph.AssignRole(source, geometry, _illustration(OBSTACLE_COLOR))
        frames[obstacle.name] = (source, frame)
    return frames


def make_sim_station(static_obstacles: list[PlacedObstacle], moving_obstacles: list[PlacedObstacle],
                     time_step: float, urdf_path) -> StationHandles:
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, discrete_contact_approximation="sap"), builder)
    plant.set_name("plant")
    # Visual model only: no contact in the simulated station (the CollisionMonitor measures
    # it); collision geometry would make the plant query SceneGraph on every step.
    arm = add_r_mini(plant, urdf_path, collision_geometry=False)
    # GetJointActuatorIndices(instance) is empty before Finalize: go by index.
    for index in range(plant.num_actuators()):
        actuator = plant.get_joint_actuator(JointActuatorIndex(index))
        kp = actuator.effort_limit() / POSITION_ERROR_AT_FULL_EFFORT
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kp / 20.0))
    frames = add_scene_illustration(plant, scene_graph, static_obstacles, moving_obstacles)
    plant.Finalize()

    interpolator = builder.AddSystem(
        StateInterpolatorWithDiscreteDerivative(6, time_step, suppress_initial_transient=True))
    interpolator.set_name("desired_state_from_position")
    builder.Connect(interpolator.get_output_port(), plant.get_desired_state_input_port(arm))
    builder.ExportInput(interpolator.get_input_port(), "r_mini.position")
    demux = builder.AddSystem(Demultiplexer([6, 6]))
    demux.set_name("measured_state")
    builder.Connect(plant.get_state_output_port(arm), demux.get_input_port())
    builder.ExportOutput(demux.get_output_port(0), "r_mini.position_measured")
    builder.ExportOutput(demux.get_output_port(1), "r_mini.velocity_estimated")
    fault = builder.AddSystem(ConstantVectorSource(np.zeros(1)))
    fault.set_name("no_fault")
    builder.ExportOutput(fault.get_output_port(), "r_mini.fault")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    for name, (source, _frame) in frames.items():
        builder.ExportInput(scene_graph.get_source_pose_port(source), f"{name}.pose")
    diagram = builder.Build()
    diagram.set_name("sim_station")
    return StationHandles(diagram, plant, scene_graph, arm, {name: frame for name, (_, frame) in frames.items()})
