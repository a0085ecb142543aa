"""A raw, non-blocking serial port on termios/os (no pyserial): open, configure, read, write.

`open_serial` turns every way a port can be wrong (missing, not a terminal, no
permission, locked by another driver, a non-standard baud rate) into a one-line
`RminiUserError`. At run time, a read or write that finds the device gone raises
`LinkLost`; a write that would block is dropped and counted, never queued (a stale
command is worse than none).
"""

from __future__ import annotations

import errno
import fcntl
import os
import termios

from rmini_drake.errors import RminiUserError

# termios speed constants this platform has, e.g. {115200: termios.B115200, ...}
STANDARD_BAUDS = {int(name[1:]): getattr(termios, name) for name in dir(termios)
                  if name.startswith("B") and name[1:].isdigit() and int(name[1:]) > 0}
_BAUD_OF_CONSTANT = {constant: baud for baud, constant in STANDARD_BAUDS.items()}


class LinkLost(OSError):
    """The serial device reported an error or end of file: the arm is unreachable."""


def baud_constant(baud: int) -> int:
    """The termios constant of a standard baud rate; RminiUserError for anything else."""
    if baud not in STANDARD_BAUDS:
        common = ", ".join(str(b) for b in (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)
                           if b in STANDARD_BAUDS)
        raise RminiUserError(f"--baud {baud}: not a standard serial rate (use one of {common})")
    return STANDARD_BAUDS[baud]


def baud_of(fd: int) -> int | None:
    """The output baud rate a terminal is configured for (None if unknown)."""
    return _BAUD_OF_CONSTANT.get(termios.tcgetattr(fd)[5])


def configure_raw(fd: int, baud: int) -> None:
    """8N1, raw (no echo, no line editing, no flow control), the given baud."""
    speed = baud_constant(baud)
    attrs = termios.tcgetattr(fd)
    iflag, oflag, cflag, lflag = attrs[0], attrs[1], attrs[2], attrs[3]
    iflag &= ~(termios.IGNBRK | termios.BRKINT | termios.PARMRK | termios.ISTRIP | termios.INLCR
               | termios.IGNCR | termios.ICRNL | termios.IXON | termios.IXOFF | termios.IXANY)
    oflag &= ~termios.OPOST
    lflag &= ~(termios.ECHO | termios.ECHONL | termios.ICANON | termios.ISIG | termios.IEXTEN)
    cflag &= ~(termios.CSIZE | termios.PARENB | termios.CSTOPB | getattr(termios, "CRTSCTS", 0))
    cflag |= termios.CS8 | termios.CREAD | termios.CLOCAL
    attrs[0:4] = [iflag, oflag, cflag, lflag]
    attrs[4] = attrs[5] = speed
    attrs[6][termios.VMIN] = 1  # with O_NONBLOCK: no data -> EAGAIN, hang-up -> EOF or EIO
    attrs[6][termios.VTIME] = 0
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


class SerialPort:
    """An open, raw serial device. Counts bytes and dropped writes."""

    def __init__(self, fd: int, path: str, baud: int):
        self.fd = fd
        self.path = path
        self.baud = baud
        self.bytes_read = 0
        self.bytes_written = 0
        self.writes_dropped = 0

    def fileno(self) -> int:
        return self.fd

    def read(self, limit: int = 4096) -> bytes:
        """Whatever bytes are waiting (b"" if none); LinkLost if the device is gone."""
        try:
            data = os.read(self.fd, limit)
        except BlockingIOError:
            return b""
        except OSError as error:
            raise LinkLost(error.errno, f"{self.path}: {error.strerror}") from None
        if not data:
            raise LinkLost(errno.EIO, f"{self.path}: end of file (device closed)")
        self.bytes_read += len(data)
        return data

    def write(self, data: bytes) -> bool:
        """Writes a whole frame or nothing (False: the output buffer is full, frame dropped)."""
        try:
            written = os.write(self.fd, data)
        except BlockingIOError:
            self.writes_dropped += 1
            return False
        except OSError as error:
            raise LinkLost(error.errno, f"{self.path}: {error.strerror}") from None
        self.bytes_written += written
        if written < len(data):  # a torn frame: the receiver drops it at the next 0x00
            self.writes_dropped += 1
            return False
        return True

    def close(self) -> None:
        if self.fd >= 0:
            try:
                os.close(self.fd)
            except OSError:
                pass
            self.fd = -1


def open_serial(path: str, baud: int) -> SerialPort:
    """Opens and configures a serial device for the driver, or raises RminiUserError naming the problem."""
    baud_constant(baud)
    try:
        fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise RminiUserError(f"--port {path}: no such device (is the arm plugged in?)") from None
    except PermissionError:
        raise RminiUserError(f"--port {path}: permission denied "
                             "(is your user in the 'dialout' group?)") from None
    except OSError as error:
        raise RminiUserError(f"--port {path}: cannot open ({error.strerror})") from None
    try:
        if not os.isatty(fd):
            raise RminiUserError(f"--port {path}: not a serial port (not a terminal device)")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise RminiUserError(f"--port {path}: in use by another process (locked)") from None
        configure_raw(fd, baud)
        termios.tcflush(fd, termios.TCIOFLUSH)  # drop whatever piled up before we opened it
    except BaseException:
        os.close(fd)
        raise
    return SerialPort(fd, path, baud)
