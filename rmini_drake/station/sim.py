"""The simulated arm station: r_mini in a MultibodyPlant with position-controlled joints.

`make_sim_station` returns a Diagram with the exported ports every station has (the
hardware station exports the same names, so the rest of the diagram cannot tell them
apart):

  input  r_mini.position             commanded joint positions (6)
  output r_mini.position_measured    joint positions (6)
  output r_mini.velocity_estimated   joint velocities (6)
  output r_mini.fault                0 when healthy; the simulation never faults
  output query_object                SceneGraph query object (for meshcat)
  input  <obstacle>.pose             FramePoseVector per moving obstacle (illustration)

Inside: a discrete MultibodyPlant (SAP) whose joint actuators are PD-controlled
(implicit in the solver, stable at the 4 ms step); the desired velocity comes from a
discrete derivative of the commanded position, as in Drake's manipulation station.
Obstacles are illustration geometry only (`rmini_drake.scene.register_scene`): the plant
would refuse proximity geometry it does not own, and contact is measured by the
CollisionMonitor instead. The arm starts at `initial_position`: the plant's default
positions, so every default context starts there.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Demultiplexer, StateInterpolatorWithDiscreteDerivative

from rmini_drake.arm_model import add_r_mini
from rmini_drake.lcm_conventions import STATION_FAULT_NONE
from rmini_drake.scene import PlacedObstacle, register_scene
from rmini_drake.station.handles import StationHandles, add_meshcat

# PD gains: full effort at 10 mrad of error; damping kp / 20 (about critical for these inertias).
POSITION_ERROR_AT_FULL_EFFORT = 0.01


def make_sim_station(*, static_obstacles: list[PlacedObstacle], moving_obstacles: list[PlacedObstacle],
                     time_step: float, urdf_path, initial_position, meshcat=None,
                     replay_fps: float = 20.0) -> StationHandles:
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
    scene = register_scene(plant, static_obstacles, moving_obstacles, collision=False, scene_graph=scene_graph)
    plant.Finalize()
    q_initial = np.asarray(initial_position, dtype=float)
    plant.SetDefaultPositions(arm, q_initial)

    # The commanded position passes straight through; the desired velocity is its discrete
    # derivative, zero until two commands have been sampled (no start-up kick).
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
    fault = builder.AddSystem(ConstantVectorSource(np.array([STATION_FAULT_NONE])))
    fault.set_name("no_fault")
    builder.ExportOutput(fault.get_output_port(), "r_mini.fault")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    for name, (source, _frame) in scene.moving_sources.items():
        builder.ExportInput(scene_graph.get_source_pose_port(source), f"{name}.pose")
    visualizer = add_meshcat(builder, scene_graph, meshcat, replay_fps)
    diagram = builder.Build()
    diagram.set_name("sim_station")
    return StationHandles(diagram=diagram, plant=plant, scene_graph=scene_graph, arm=arm,
                          obstacle_frames=scene.moving_frames, initial_position=q_initial,
                          visualizer=visualizer)
