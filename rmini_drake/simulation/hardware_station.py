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
after the first status has arrived (`wait_for_first_status`) and starts from it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from drake import lcmt_panda_command, lcmt_panda_status
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.lcm import DrakeLcm
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from rmini_drake.arm_model import add_r_mini
from rmini_drake.hardware import lcm_bridge
from rmini_drake.errors import RminiUserError
from rmini_drake.simulation.sim_station import StationHandles, add_scene_illustration

HEALTHY_MODES = (lcmt_panda_status.kIdle, lcmt_panda_status.kMove)
FAULT_NONE, FAULT_ROBOT_MODE, FAULT_STALE = 0.0, 1.0, 2.0
COMMAND_PERIOD_S = 0.01  # 100 Hz, the driver's loop rate


@dataclass(frozen=True)
class HardwareSettings:
    lcm_url: str
    command_channel: str = "RMINI_COMMAND"
    status_channel: str = "RMINI_STATUS"
    status_timeout_s: float = 0.1  # status older than this is a fault
    startup_timeout_s: float = 5.0  # how long to wait for the first status


def open_lcm(url: str) -> DrakeLcm:
    """The diagram's LCM: the driver's URL check, but no probe (a probe's Python subscription
    on this instance would be pumped inside AdvanceTo, which crashes drake 1.58)."""
    return DrakeLcm(lcm_bridge.validate_lcm_url(url))


def wait_for_first_status(settings: HardwareSettings) -> lcmt_panda_status:
    """Blocks until the driver's first status (raises a clear error on timeout or bad joints).

    Uses an LCM instance of its own: a Python subscription on the diagram's instance would
    be pumped inside AdvanceTo, which crashes drake 1.58 (DESIGN §3b).
    """
    lcm = lcm_bridge.open_lcm(settings.lcm_url)  # checks that LCM here delivers at all (route)
    received = []
    lcm.Subscribe(settings.status_channel, lambda data: received.append(lcmt_panda_status.decode(data)))
    deadline = time.monotonic() + settings.startup_timeout_s
    # The first status, then one that says the driver is healthy (idle or moving): the
    # driver may still be bringing the link up or settling a reset.
    while time.monotonic() < deadline and not (received and received[-1].robot_mode in HEALTHY_MODES):
        lcm.HandleSubscriptions(20)
    if not received:
        raise RminiUserError(f"no status on {settings.status_channel} at {settings.lcm_url} within "
                             f"{settings.startup_timeout_s:g} s: is `rmini driver` running and the arm connected?")
    status = received[-1]
    if status.num_joints != 6:
        raise RminiUserError(f"{settings.status_channel}: the arm reports {status.num_joints} joints, r_mini has 6")
    if status.robot_mode not in HEALTHY_MODES:
        raise RminiUserError(f"{settings.status_channel}: the driver reports robot_mode {status.robot_mode} (not idle "
                             "or moving) for the whole start-up wait: clear the fault (rmini driver's reset) first")
    return status


class StatusWatchdog(LeafSystem):
    """Decodes lcmt_panda_status and watches its age.

    Input port:  status (abstract lcmt_panda_status, from an LcmSubscriberSystem)
    Output ports: position (6), velocity (6), fault (1): 0 healthy, 1 robot_mode not
      idle/move (driver or arm fault), 2 no new status for `timeout_s`.
    Discrete state: [last robot_utime, age (s), wall clock of the last update, q (6), v (6)],
      updated every `period_s`; it starts from the first status, never from zeros.

    The age is wall time during which the diagram was listening and heard nothing: each
    update adds the wall time since the previous one, but at most `MAX_COUNTED_GAP_S`, so
    a stall of the diagram itself (a long plan, during which no LCM is pumped and the arm
    holds its last command) is not mistaken for a silent arm; sim time cannot be used,
    as the simulator catches up after a stall far faster than status arrives.
    """

    MAX_COUNTED_GAP_S = 0.02

    def __init__(self, first_status: lcmt_panda_status, timeout_s: float, period_s: float = 0.005):
        super().__init__()
        self.set_name("status_watchdog")
        self._timeout = timeout_s
        self._status = self.DeclareAbstractInputPort("status", AbstractValue.Make(lcmt_panda_status()))
        initial = np.concatenate([[float(first_status.robot_utime), 0.0, time.monotonic()],
                                  first_status.joint_position, first_status.joint_velocity])
        self._state = self.DeclareDiscreteState(BasicVector(initial))
        self._mode = self.DeclareDiscreteState(BasicVector([float(first_status.robot_mode)]))
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("position", 6, lambda c, o: o.SetFromVector(self._x(c)[3:9]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("velocity", 6, lambda c, o: o.SetFromVector(self._x(c)[9:15]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("fault", 1, self._calc_fault, prerequisites_of_calc={self.xd_ticket()})

    def _x(self, context):
        return context.get_discrete_state(self._state).get_value()

    def _update(self, context, discrete_state):
        message = self._status.Eval(context)
        x = self._x(context).copy()
        now = time.monotonic()
        x[1] += min(now - x[2], self.MAX_COUNTED_GAP_S)
        x[2] = now
        if message.num_joints == 6 and float(message.robot_utime) != x[0]:
            x[0], x[1] = float(message.robot_utime), 0.0
            x[3:9], x[9:15] = message.joint_position, message.joint_velocity
            discrete_state.get_mutable_vector(self._mode).SetFromVector([float(message.robot_mode)])
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)

    def _calc_fault(self, context, output):
        age = self._x(context)[1]
        mode = int(context.get_discrete_state(self._mode).get_value()[0])
        if age > self._timeout:
            output.SetFromVector([FAULT_STALE])
        elif mode not in HEALTHY_MODES:
            output.SetFromVector([FAULT_ROBOT_MODE])
        else:
            output.SetFromVector([FAULT_NONE])

    def status_age(self, context) -> float:
        return float(self._x(context)[1])


class CommandEncoder(LeafSystem):
    """Position command -> lcmt_panda_command (position mode), silent while the station is faulted.

    Input ports: position (6), fault (1)
    Output port: command (abstract lcmt_panda_command), published by an LcmPublisherSystem.
    While faulted it repeats the last healthy command's timestamp, so the driver sees no new
    command and holds the arm when that command expires.
    """

    def __init__(self, q_initial):
        super().__init__()
        self.set_name("command_encoder")
        self._position = self.DeclareVectorInputPort("position", 6)
        self._fault = self.DeclareVectorInputPort("fault", 1)
        self._last = self.DeclareDiscreteState(BasicVector(np.concatenate([[0.0], q_initial])))
        self.DeclarePeriodicDiscreteUpdateEvent(COMMAND_PERIOD_S, 0.0, self._update)
        self.DeclareAbstractOutputPort("command", lambda: AbstractValue.Make(lcmt_panda_command()), self._calc,
                                       prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        if self._fault.Eval(context)[0] == FAULT_NONE:
            discrete_state.get_mutable_vector(self._last).SetFromVector(
                np.concatenate([[context.get_time()], self._position.Eval(context)]))

    def _calc(self, context, output):
        last = context.get_discrete_state(self._last).get_value()
        message = lcmt_panda_command()
        message.utime = int(last[0] * 1e6)
        message.num_joint_position = 6
        message.joint_position = list(last[1:])
        message.num_joint_velocity = 0
        message.joint_velocity = []
        message.num_joint_torque = 0
        message.joint_torque = []
        message.control_mode_expected = lcmt_panda_status.CONTROL_MODE_POSITION
        output.set_value(message)


def make_hardware_station(settings: HardwareSettings, lcm: DrakeLcm, first_status, static_obstacles,
                          moving_obstacles, urdf_path) -> StationHandles:
    builder = DiagramBuilder()
    interface = builder.AddSystem(LcmInterfaceSystem(lcm))
    interface.set_name("lcm")
    subscriber = builder.AddSystem(LcmSubscriberSystem.Make(settings.status_channel, lcmt_panda_status, lcm))
    subscriber.set_name("status_subscriber")
    watchdog = builder.AddSystem(StatusWatchdog(first_status, settings.status_timeout_s))
    builder.Connect(subscriber.get_output_port(), watchdog.GetInputPort("status"))
    encoder = builder.AddSystem(CommandEncoder(np.asarray(first_status.joint_position)))
    builder.Connect(watchdog.GetOutputPort("fault"), encoder.GetInputPort("fault"))
    publisher = builder.AddSystem(LcmPublisherSystem.Make(settings.command_channel, lcmt_panda_command, lcm,
                                                          publish_period=COMMAND_PERIOD_S))
    publisher.set_name("command_publisher")
    builder.Connect(encoder.GetOutputPort("command"), publisher.get_input_port())

    # Meshcat shows the measured arm: a plant used for its geometry only, posed from status.
    scene_graph = builder.AddSystem(SceneGraph())
    scene_graph.set_name("scene_graph")
    plant = MultibodyPlant(time_step=0.0)
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    arm = add_r_mini(plant, urdf_path, collision_geometry=False)
    frames = add_scene_illustration(plant, scene_graph, static_obstacles, moving_obstacles)
    plant.Finalize()
    to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(plant))
    builder.Connect(watchdog.GetOutputPort("position"), to_pose.get_input_port())
    builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(plant.get_source_id()))

    builder.ExportInput(encoder.GetInputPort("position"), "r_mini.position")
    builder.ExportOutput(watchdog.GetOutputPort("position"), "r_mini.position_measured")
    builder.ExportOutput(watchdog.GetOutputPort("velocity"), "r_mini.velocity_estimated")
    builder.ExportOutput(watchdog.GetOutputPort("fault"), "r_mini.fault")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    for name, (source, _frame) in frames.items():
        builder.ExportInput(scene_graph.get_source_pose_port(source), f"{name}.pose")
    diagram = builder.Build()
    diagram.set_name("hardware_station")
    return StationHandles(diagram, plant, scene_graph, arm, {name: frame for name, (_, frame) in frames.items()})
