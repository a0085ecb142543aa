"""The driver's control step, in process, against the emulated board stepped by hand.

The rig tests (`test_driver_rig.py`) run the same parts as separate processes, where the order
of events inside one step is left to the scheduler; here it is set exactly.
"""

import io
import time

from pydrake.lcm import DrakeLcm

from rmini_drake.hardware import lcm_bridge
from rmini_drake.hardware.arm_link import ArmLink
from rmini_drake.hardware.driver import Driver, DriverConfig
from rmini_drake.hardware.emulated_arm import EmulatedArm, EmulatorConfig, EventLog
from rmini_drake.lcm_conventions import DriverFault, RobotMode
from rmini_drake.robot_description import load_robot_description

Q0 = (0.0, 1.5707963, 3.1415927, 0.0, 3.1415927, 0.0)


def connected_pair():
    """An emulated board and a driver that has greeted it and heard its STATUS for 0.3 s."""
    arm = EmulatedArm(EmulatorConfig(initial_position=Q0), load_robot_description(),
                      events=EventLog(io.StringIO()))
    config = DriverConfig(port=arm.slave_path, startup_guard=0.0)
    link = ArmLink(arm.slave_path, config.baud)
    link.open()
    deadline = time.monotonic() + 3.0
    while link.info is None and time.monotonic() < deadline:
        now = time.monotonic()
        arm._step(now)
        link.service(now)
        link.poll(now)
        time.sleep(0.002)
    assert link.info is not None, "the emulated board did not answer the HELLO"
    lcm = DrakeLcm("memq://")  # one process here; the driver CLI refuses memq, rightly
    driver = Driver(config, lcm, link)
    heard = []
    lcm.Subscribe(config.status_channel, lambda data: heard.append(lcm_bridge.decode_status(data)))
    end = time.monotonic() + 0.3
    while (now := time.monotonic()) < end:
        arm._step(now)
        for status in link.poll(now):
            driver._on_status(status, now)
        driver._control_step(now)
        time.sleep(0.005)
    lcm.HandleSubscriptions(0)
    return arm, driver, lcm, heard


def test_a_port_lost_while_writing_the_command_is_told_in_that_steps_status():
    arm, driver, lcm, heard = connected_pair()
    try:
        assert heard and heard[-1].robot_mode in (RobotMode.kIdle, RobotMode.kMove)
        assert driver.link.faults(time.monotonic()) == 0
        arm.close()  # the cable is pulled after the driver's read, before its write
        heard.clear()
        driver._control_step(time.monotonic())
        while lcm.HandleSubscriptions(0) > 0:
            pass
        assert driver.link.counters.link_losses == 1  # found by the write, in this step
        assert driver.fault_bits(time.monotonic()) & DriverFault.LINK_LOST
        assert [s.robot_mode for s in heard] == [RobotMode.kOther]
    finally:
        arm.close()
        driver.link.close()
