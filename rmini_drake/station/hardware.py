"""The hardware station: the same exported ports as the simulated station, backed by the real arm.

  input  r_mini.position             commanded joint positions (6) -> lcmt_panda_command
  output r_mini.position_measured    from lcmt_panda_status (measured, or the arm's estimate)
  output r_mini.velocity_estimated   from lcmt_panda_status
  output r_mini.fault                0 healthy; 1 driver/arm fault (robot_mode); 2 status stale
  output query_object                SceneGraph showing the *measured* arm (for meshcat)
  input  <obstacle>.pose             FramePoseVector per moving obstacle (illustration)

Inside, following Drake's iiwa/Panda drivers: an LcmInterfaceSystem, an
LcmSubscriberSystem for the driver's status and an LcmPublisherSystem for commands
(the driver process, `rmini driver`, bridges them to the arm's serial link). The
subscriber keeps its last message forever, so `StatusWatchdog` tracks when the arm's
clock (robot_utime) last advanced: status older than the threshold is a fault, the
commands stop (the driver then holds the arm after its command expiry) and the run ends.
Drake's receivers output zeros before the first message; this station is built only
after the first status has arrived (`wait_for_first_status`) and starts from it: its
initial position is the arm's measured one (`StationHandles.initial_position`).
"""

from __future__ import annotations

import time

import numpy as np
from drake import lcmt_panda_command, lcmt_panda_status
from pydrake.geometry import SceneGraph
from pydrake.lcm import DrakeLcm
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from rmini_drake.arm_model import add_r_mini
from rmini_drake.errors import RminiUserError
from rmini_drake.hardware import lcm_bridge
from rmini_drake.lcm_conventions import COMMAND_PERIOD_S, HEALTHY_MODES, validate_lcm_url
from rmini_drake.scenario.schema import HardwareSpec
from rmini_drake.scene import register_scene
from rmini_drake.station.handles import StationHandles, add_meshcat
from rmini_drake.systems.command_encoder import CommandEncoder
from rmini_drake.systems.status_watchdog import StatusWatchdog


def wait_for_first_status(spec: HardwareSpec, lcm: DrakeLcm | None = None) -> lcmt_panda_status:
    """Blocks until the driver's first healthy status (a clear error on timeout or bad joints).

    lcm=None (a real run) uses an LCM instance of its own, opened with the driver's probe:
    a Python subscription on the diagram's instance would be pumped inside AdvanceTo,
    which crashes drake 1.58 (docs/DESIGN.md §3b). A given `lcm` (an in-process memq://
    test) is used as it is.
    """
    lcm = lcm if lcm is not None else lcm_bridge.open_lcm(spec.lcm_url)  # checks that LCM delivers (route)
    received = []
    lcm.Subscribe(spec.status_channel, lambda data: received.append(lcmt_panda_status.decode(data)))
    deadline = time.monotonic() + spec.startup_timeout_s
    # The first status, then one that says the driver is healthy (idle or moving): the
    # driver may still be bringing the link up or settling a reset.
    while time.monotonic() < deadline and not (received and received[-1].robot_mode in HEALTHY_MODES):
        lcm.HandleSubscriptions(20)
    if not received:
        raise RminiUserError(f"no status on {spec.status_channel} at {spec.lcm_url} within "
                             f"{spec.startup_timeout_s:g} s: is `rmini driver` running and the arm connected?")
    status = received[-1]
    if status.num_joints != 6:
        raise RminiUserError(f"{spec.status_channel}: the arm reports {status.num_joints} joints, r_mini has 6")
    if status.robot_mode not in HEALTHY_MODES:
        raise RminiUserError(f"{spec.status_channel}: the driver reports robot_mode {status.robot_mode} (not idle "
                             "or moving) for the whole start-up wait: clear the fault (rmini driver's reset) first")
    return status


def make_hardware_station(*, spec: HardwareSpec, static_obstacles, moving_obstacles, urdf_path,
                          lcm: DrakeLcm | None = None, meshcat=None, replay_fps: float = 20.0) -> StationHandles:
    """Waits for the driver's first status, then builds the station around it.

    lcm: the diagram's LCM; None opens spec.lcm_url after the driver's URL check, without
    the driver's probe (a probe's Python subscription on this instance would be pumped
    inside AdvanceTo, which crashes drake 1.58).
    """
    first_status = wait_for_first_status(spec, lcm)
    if lcm is None:
        lcm = DrakeLcm(validate_lcm_url(spec.lcm_url))
    builder = DiagramBuilder()
    interface = builder.AddSystem(LcmInterfaceSystem(lcm))
    interface.set_name("lcm")
    subscriber = builder.AddSystem(LcmSubscriberSystem.Make(spec.status_channel, lcmt_panda_status, lcm))
    subscriber.set_name("status_subscriber")
    watchdog = builder.AddSystem(StatusWatchdog(first_status, spec.status_timeout_s))
    builder.Connect(subscriber.get_output_port(), watchdog.GetInputPort("status"))
    q_initial = np.asarray(first_status.joint_position, dtype=float)
    encoder = builder.AddSystem(CommandEncoder(q_initial))
    builder.Connect(watchdog.GetOutputPort("fault"), encoder.GetInputPort("fault"))
    publisher = builder.AddSystem(LcmPublisherSystem.Make(spec.command_channel, lcmt_panda_command, lcm,
                                                          publish_period=COMMAND_PERIOD_S))
    publisher.set_name("command_publisher")
    builder.Connect(encoder.GetOutputPort("command"), publisher.get_input_port())

    # Meshcat shows the measured arm: a plant used for its geometry only, posed from status.
    scene_graph = builder.AddSystem(SceneGraph())
    scene_graph.set_name("scene_graph")
    plant = MultibodyPlant(time_step=0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    arm = add_r_mini(plant, urdf_path, collision_geometry=False)
    scene = register_scene(plant, static_obstacles, moving_obstacles, collision=False, scene_graph=scene_graph)
    plant.Finalize()
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    builder.Connect(watchdog.GetOutputPort("position"), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))

    builder.ExportInput(encoder.GetInputPort("position"), "r_mini.position")
    builder.ExportOutput(watchdog.GetOutputPort("position"), "r_mini.position_measured")
    builder.ExportOutput(watchdog.GetOutputPort("velocity"), "r_mini.velocity_estimated")
    builder.ExportOutput(watchdog.GetOutputPort("fault"), "r_mini.fault")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    for name, (source, _frame) in scene.moving_sources.items():
        builder.ExportInput(scene_graph.get_source_pose_port(source), f"{name}.pose")
    visualizer = add_meshcat(builder, scene_graph, meshcat, replay_fps)
    diagram = builder.Build()
    diagram.set_name("hardware_station")
    return StationHandles(diagram=diagram, plant=plant, scene_graph=scene_graph, arm=arm,
                          obstacle_frames=scene.moving_frames, initial_position=q_initial, hardware=True,
                          visualizer=visualizer, lcm=lcm)
