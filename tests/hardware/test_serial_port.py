"""Opening, configuring and using a serial port (a pty stands in for /dev/ttyACM0)."""

import os

import pytest

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware.serial_port import LinkLost, baud_of, configure_raw, open_serial


@pytest.fixture
def pty():
    master, slave = os.openpty()
    configure_raw(slave, 115200)
    path = os.ttyname(slave)
    yield master, path
    for fd in (master, slave):
        try:
            os.close(fd)
        except OSError:
            pass


@pytest.mark.parametrize("path, problem", [
    ("/dev/ttyACM97", "no such device"),
    ("/dev/null", "not a serial port"),
    ("/", "cannot open"),
])
def test_a_wrong_port_is_a_one_line_error_naming_it(path, problem):
    with pytest.raises(RminiUserError, match=problem) as info:
        open_serial(path, 115200)
    assert path in str(info.value) and "\n" not in str(info.value)


def test_a_regular_file_is_not_a_serial_port(tmp_path):
    path = tmp_path / "ttyFAKE"
    path.write_bytes(b"")
    with pytest.raises(RminiUserError, match="not a serial port"):
        open_serial(str(path), 115200)


@pytest.mark.parametrize("baud", [115201, 0, -9600])
def test_a_non_standard_baud_is_a_one_line_error(pty, baud):
    with pytest.raises(RminiUserError, match=f"--baud {baud}: not a standard serial rate"):
        open_serial(pty[1], baud)


def test_a_port_already_open_in_another_driver_is_refused(pty):
    first = open_serial(pty[1], 115200)
    try:
        with pytest.raises(RminiUserError, match="in use by another process"):
            open_serial(pty[1], 115200)
    finally:
        first.close()


def test_bytes_flow_both_ways_raw_and_the_baud_is_visible_to_the_other_end(pty):
    master, path = pty
    port = open_serial(path, 57600)
    assert baud_of(master) == 57600
    assert port.read() == b""  # nothing waiting: no exception, no blocking
    os.write(master, b"\x00\x11\r\n\x03")  # raw: no CR/LF translation, no signals
    assert port.read() == b"\x00\x11\r\n\x03"
    assert port.write(b"\x05\x00")
    assert os.read(master, 10) == b"\x05\x00"
    port.close()


def test_a_closed_device_raises_link_lost(pty):
    master, path = pty
    port = open_serial(path, 115200)
    os.close(master)
    with pytest.raises(LinkLost):
        port.read()
    with pytest.raises(LinkLost):
        port.write(b"\x00")
    port.close()
