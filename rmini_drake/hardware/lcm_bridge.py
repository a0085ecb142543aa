"""LCM for the driver: URL checks, a DrakeLcm that is known to work, and the Panda message codecs.

DrakeLcm accepts any URL and only prints an error from the C library when it cannot use
it, so `open_lcm` checks the URL itself and then sends a probe message to itself: a
driver that cannot hear its own multicast (no route, bad group) stops at start-up with
a one-line error instead of running deaf. Decoding a command never raises: it returns
the positions or the name of the rejection counter.
"""

from __future__ import annotations

import math
import os
import time
from typing import NamedTuple

from drake import lcmt_drake_signal, lcmt_panda_command, lcmt_panda_status

from rmini_drake.errors import RminiUserError
from rmini_drake.hardware.protocol import NUM_JOINTS
from rmini_drake.lcm_conventions import DIAG_FIELDS, validate_lcm_url

__all__ = ["validate_lcm_url", "open_lcm", "decode_command"]  # validate_lcm_url: the contract's, re-exported


def open_lcm(url: str, probe_timeout: float = 1.0):
    """A DrakeLcm on a checked URL that has been seen to deliver its own messages."""
    from pydrake.lcm import DrakeLcm

    validate_lcm_url(url)
    lcm = DrakeLcm(url)
    channel = f"RMINI_PROBE_{os.getpid()}"
    heard = []
    lcm.Subscribe(channel, heard.append)
    deadline = time.monotonic() + probe_timeout
    while not heard and time.monotonic() < deadline:
        lcm.Publish(channel, b"probe")
        lcm.HandleSubscriptions(50)
    if not heard:
        raise RminiUserError(f"--lcm-url {url}: a probe message did not come back within {probe_timeout:g} s "
                             "(no multicast route? on one machine: ip route add 224.0.0.0/4 dev lo)")
    return lcm


class DecodedCommand(NamedTuple):
    positions: list[float] | None  # None when the command cannot be used
    problem: str | None  # the rejection counter suffix: joint_count, control_mode, non_finite, malformed
    utime: int = 0


def decode_command(data: bytes) -> DecodedCommand:
    """The positions of a usable lcmt_panda_command, or the reason it cannot be used (never raises)."""
    try:
        message = lcmt_panda_command.decode(data)
    except Exception:  # a foreign message type or truncated bytes
        return DecodedCommand(None, "malformed")
    if message.num_joint_position != NUM_JOINTS or len(message.joint_position) != NUM_JOINTS:
        return DecodedCommand(None, "joint_count", message.utime)
    if message.control_mode_expected not in (0, lcmt_panda_status.CONTROL_MODE_POSITION):
        return DecodedCommand(None, "control_mode", message.utime)
    positions = [float(v) for v in message.joint_position]
    if not all(math.isfinite(v) for v in positions):
        return DecodedCommand(None, "non_finite", message.utime)
    return DecodedCommand(positions, None, message.utime)


def encode_command(positions, utime: int | None = None) -> bytes:
    """An lcmt_panda_command for position control (what PandaCommandSender publishes).

    `utime` defaults to this machine's monotonic clock in µs, so every call is a new command
    (the driver takes a repeated non-zero utime for a republished, stale one)."""
    if utime is None:
        utime = time.monotonic_ns() // 1000
    message = lcmt_panda_command()
    message.utime = int(utime)
    message.num_joint_position = len(positions)
    message.joint_position = [float(v) for v in positions]
    message.control_mode_expected = lcmt_panda_status.CONTROL_MODE_POSITION
    return message.encode()


def encode_status(*, utime: int, position, velocity, position_desired, robot_mode: int, robot_utime: int,
                  success_rate: float) -> bytes:
    message = lcmt_panda_status()
    message.utime = int(utime)
    message.num_joints = NUM_JOINTS
    zeros = [0.0] * NUM_JOINTS
    message.joint_position = [float(v) for v in position]
    message.joint_position_desired = [float(v) for v in position_desired]
    message.joint_velocity = [float(v) for v in velocity]
    message.joint_velocity_desired = zeros
    message.joint_acceleration_desired = zeros
    message.joint_torque = zeros
    message.joint_torque_desired = zeros
    message.joint_torque_external = zeros
    message.control_command_success_rate = float(success_rate)
    message.robot_mode = int(robot_mode)
    message.robot_utime = int(robot_utime)
    message.control_mode = lcmt_panda_status.CONTROL_MODE_POSITION
    return message.encode()


def decode_status(data: bytes):
    return lcmt_panda_status.decode(data)


def encode_diag(values: dict, utime: int) -> bytes:
    message = lcmt_drake_signal()
    message.dim = len(DIAG_FIELDS)
    message.coord = list(DIAG_FIELDS)
    message.val = [float(values.get(name, 0.0)) for name in DIAG_FIELDS]
    message.timestamp = int(utime)
    return message.encode()


def decode_diag(data: bytes) -> dict[str, float]:
    message = lcmt_drake_signal.decode(data)
    return dict(zip(message.coord, message.val))
