"""LCM URL checks and the Panda message codecs, including what Drake's own systems send."""

import math

import numpy as np
import pytest
from drake import lcmt_panda_command

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware import lcm_bridge
from rmini_drake.lcm_conventions import DIAG_FIELDS, DriverFault, RobotMode, is_healthy, robot_mode


@pytest.mark.parametrize("url, problem", [
    ("memq://", "only inside one process"),
    ("tcpq://localhost:7700", "unknown LCM provider"),
    ("udpm://192.168.1.4:7667", "not a multicast address"),
    ("udpm://239.255.76.67", "needs a port"),
    ("udpm://239.255.76.67:7667?tll=0", "unknown option 'tll'"),
    ("udpm://999.1.1.1:7667", "999.1.1.1"),
])
def test_bad_lcm_urls_are_one_line_errors_that_name_the_problem(url, problem):
    with pytest.raises(RminiUserError, match=problem):
        lcm_bridge.validate_lcm_url(url)


def test_the_default_url_is_accepted():
    assert lcm_bridge.validate_lcm_url("udpm://239.255.76.67:7667?ttl=0")


def test_a_position_command_decodes_with_its_utime():
    command = lcm_bridge.decode_command(lcm_bridge.encode_command([0.1] * 6, utime=42))
    assert command == ([0.1] * 6, None, 42)
    first, second = (lcm_bridge.decode_command(lcm_bridge.encode_command([0.1] * 6)).utime for _ in range(2))
    assert 0 < first < second  # by default each encoded command is a new one


def _command(n=6, mode=1, value=0.0):
    message = lcmt_panda_command()
    message.num_joint_position = n
    message.joint_position = [value] * n
    message.control_mode_expected = mode
    return message.encode()


@pytest.mark.parametrize("data, reason", [
    (_command(n=7), "joint_count"),
    (_command(n=0), "joint_count"),
    (_command(mode=4), "control_mode"),
    (_command(value=math.nan), "non_finite"),
    (b"not an lcm message", "malformed"),
])
def test_unusable_commands_name_their_rejection_counter(data, reason):
    command = lcm_bridge.decode_command(data)
    assert (command.positions, command.problem) == (None, reason)


def test_status_and_diag_round_trip():
    data = lcm_bridge.encode_status(utime=5, position=[1.0] * 6, velocity=[0.5] * 6,
                                    position_desired=[2.0] * 6, robot_mode=2, robot_utime=77,
                                    success_rate=0.9)
    status = lcm_bridge.decode_status(data)
    assert (status.num_joints, list(status.joint_position), status.robot_mode, status.robot_utime) == \
        (6, [1.0] * 6, 2, 77)
    diag = lcm_bridge.decode_diag(lcm_bridge.encode_diag({"fault_bits": 8, "frames_ok": 3}, 1))
    assert list(diag) == list(DIAG_FIELDS) and diag["fault_bits"] == 8 and diag["frames_ok"] == 3


def test_robot_mode_conventions():
    assert robot_mode(0, tracking=True) is RobotMode.kMove
    assert robot_mode(DriverFault.COMMAND_STALE, tracking=False) is RobotMode.kIdle
    assert robot_mode(DriverFault.JUMP | DriverFault.COMMAND_STALE, tracking=False) is RobotMode.kReflex
    assert robot_mode(DriverFault.LINK_LOST | DriverFault.JUMP, tracking=False) is RobotMode.kOther
    assert robot_mode(DriverFault.RESET_PENDING, tracking=False) is RobotMode.kAutomaticErrorRecovery
    assert [is_healthy(m) for m in RobotMode] == [False, True, True, False, False, False, False]


def test_drakes_panda_command_sender_output_is_accepted():
    """What the diagram side will publish: PandaCommandSender + LcmPublisherSystem (C++ serializer)."""
    from pydrake.lcm import DrakeLcm
    from pydrake.manipulation import PandaCommandSender, PandaControlMode
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.lcm import LcmPublisherSystem

    lcm = DrakeLcm("memq://")
    received = []
    lcm.Subscribe("RMINI_COMMAND", received.append)
    builder = DiagramBuilder()
    sender = builder.AddSystem(PandaCommandSender(num_joints=6, control_mode=PandaControlMode.kPosition))
    publisher = builder.AddSystem(LcmPublisherSystem.Make(
        channel="RMINI_COMMAND", lcm_type=lcmt_panda_command, lcm=lcm, publish_period=0.01,
        use_cpp_serializer=True))
    builder.Connect(sender.get_output_port(), publisher.get_input_port())
    builder.ExportInput(sender.get_input_port(), "position")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    q = np.array([0.0, 1.5, 3.1, 0.1, 3.0, -0.2])
    diagram.get_input_port(0).FixValue(context, q)
    diagram.ForcedPublish(context)
    lcm.HandleSubscriptions(10)
    command = lcm_bridge.decode_command(received[-1])
    assert command.problem is None
    np.testing.assert_allclose(command.positions, q)


def test_drakes_panda_status_receiver_reads_the_driver_status():
    """What the diagram side will subscribe with: LcmSubscriberSystem (C++) + PandaStatusReceiver."""
    from drake import lcmt_panda_status
    from pydrake.lcm import DrakeLcm
    from pydrake.manipulation import PandaStatusReceiver
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.lcm import LcmInterfaceSystem, LcmSubscriberSystem

    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    subscriber = builder.AddSystem(LcmSubscriberSystem.Make(
        channel="RMINI_STATUS", lcm_type=lcmt_panda_status, lcm=lcm, use_cpp_serializer=True))
    receiver = builder.AddSystem(PandaStatusReceiver(num_joints=6))
    builder.Connect(subscriber.get_output_port(), receiver.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    q, v = [0.1, 1.5, 3.1, 0.0, 3.0, -0.2], [0.0, 0.2, 0.0, 0.0, 0.0, 0.0]
    lcm.Publish("RMINI_STATUS", lcm_bridge.encode_status(
        utime=1, position=q, velocity=v, position_desired=q, robot_mode=2, robot_utime=1, success_rate=1.0))
    simulator.AdvanceTo(0.01)
    context = receiver.GetMyContextFromRoot(simulator.get_context())
    np.testing.assert_allclose(receiver.GetOutputPort("position_measured").Eval(context), q)
    np.testing.assert_allclose(receiver.GetOutputPort("velocity_measured").Eval(context), v)
