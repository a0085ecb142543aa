"""`rmini driver` refuses bad input with one line and exit code 2."""

import subprocess
import sys

import pytest

from rmini_drake.hardware.arm_link import IncompatibleArm, check_info
from rmini_drake.hardware.protocol import Info


def run_driver(*args, timeout=30):
    result = subprocess.run([sys.executable, "-m", "rmini_drake.cli", "driver", *args], capture_output=True,
                            text=True, timeout=timeout)
    return result.returncode, result.stderr.strip()


def assert_one_line_error(code, stderr, *needles):
    assert code == 2, stderr
    assert stderr.count("\n") == 0 and stderr.startswith("rmini: error: "), stderr
    for needle in needles:
        assert needle in stderr, stderr


def test_a_missing_port(lcm_url):
    assert_one_line_error(*run_driver("--port", "/dev/ttyACM97", "--lcm-url", lcm_url),
                          "/dev/ttyACM97", "no such device")


def test_a_port_that_is_not_a_serial_device(lcm_url):
    assert_one_line_error(*run_driver("--port", "/dev/null", "--lcm-url", lcm_url), "not a serial port")


def test_a_non_standard_baud(lcm_url):
    assert_one_line_error(*run_driver("--port", "/dev/null", "--baud", "115201", "--lcm-url", lcm_url),
                          "--baud 115201", "not a standard serial rate")


def test_a_baud_too_slow_for_the_control_rate(lcm_url):
    assert_one_line_error(*run_driver("--port", "/dev/null", "--baud", "9600", "--lcm-url", lcm_url),
                          "--rate 100 at --baud 9600", "67000 baud")


def test_a_baud_that_differs_from_the_arms(procs, lcm_url):
    arm = procs.emulator("--baud", "115200")
    assert_one_line_error(*run_driver("--port", arm.path, "--baud", "230400", "--connect-timeout", "1",
                                      "--lcm-url", lcm_url),
                          arm.path, "no valid reply from the arm", "230400 baud", "wrong --baud")


@pytest.mark.parametrize("url, needle", [
    ("foo://bar", "unknown LCM provider 'foo'"),
    ("memq://", "only inside one process"),
    ("udpm://239.255.76.67:99999?ttl=0", "--lcm-url"),
])
def test_an_unusable_lcm_url(url, needle):
    assert_one_line_error(*run_driver("--port", "/dev/ttyACM0", "--lcm-url", url), needle)


def test_an_arm_with_another_joint_count_or_protocol_is_refused():
    with pytest.raises(IncompatibleArm, match="joint-count mismatch: the arm reports 7 joints"):
        check_info(Info(seq=0, time_us=0, num_joints=7), "/dev/ttyACM0")
    with pytest.raises(IncompatibleArm, match="protocol version 2"):
        check_info(Info(seq=0, time_us=0, protocol_version=2), "/dev/ttyACM0")
