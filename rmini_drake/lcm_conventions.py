"""The LCM contract between the Drake diagram and the r_mini driver: URLs, channels, modes, faults.

Neither side's: the driver (`rmini_drake.hardware`) and the hardware station
(`rmini_drake.station.hardware`) both import it, and so does the scenario loader (the
`hardware:` block's defaults and URL check), which imports nothing from either side.

The hardware station subscribes to
`RMINI_STATUS` and publishes `RMINI_COMMAND`, both Drake's Panda messages with 6 joints.

* RMINI_COMMAND  `drake.lcmt_panda_command`: `num_joint_position = 6`, `joint_position` [rad],
  `control_mode_expected` 0 or CONTROL_MODE_POSITION (1); velocity/torque fields ignored.
  `PandaCommandSender(num_joints=6, control_mode=PandaControlMode.kPosition)` produces it.
  A message whose non-zero `utime` equals the previous one's is a republished old command
  and does not refresh the command expiry (utime 0: every message counts as new).
* RMINI_STATUS   `drake.lcmt_panda_status`: `joint_position` (measured or, encoderless,
  estimated), `joint_velocity`, `joint_position_desired` (the last target the arm
  acknowledged), `robot_mode` (below), `robot_utime` (the arm's clock, µs),
  `control_command_success_rate` (share of recent commands acknowledged). First published
  once the arm has answered, so its first message always carries a real pose.
* RMINI_RESET    `drake.lcmt_panda_command` with the arm's *current* pose: clears latched
  faults (a rejected jump, the arm's watchdog/limit/hardware faults) if that pose is
  within the reset tolerance of the measured one.
* RMINI_DRIVER_DIAG `drake.lcmt_drake_signal`, 10 Hz: named values `DIAG_FIELDS` — the
  fault bits, link and rejection counters, loop and status rates.
* RMINI_OBSTACLES `drake.lcmt_drake_signal`, from an obstacle tracker (predictive mode,
  `perception.source: lcm`; `rmini obstacle-tracker` stands in for one): one message per
  sample of one or more obstacles, `timestamp` = the sample time [µs, the diagram's clock:
  time since the run started], `coord` names `<obstacle>.x`, `<obstacle>.y`, `<obstacle>.z`
  (world frame, m) and `val` the values; an obstacle not in view is left out. Names the
  scenario does not have are ignored. The diagram's subscriber is its `LcmObstacleMeasurements`.

`r_mini.fault`, the stations' fault output: `STATION_FAULT_NONE` (0) when `robot_mode` is
kIdle or kMove (`is_healthy`), `STATION_FAULT_ROBOT_MODE` (1) for any other mode
(`DriverFault` bits on the diag channel say why), `STATION_FAULT_STALE` (2) when no new
status arrived within the status timeout. The simulated station always reports 0.
"""

from __future__ import annotations

import enum
import ipaddress
from urllib.parse import parse_qs, urlsplit

from rmini_drake.errors import RminiUserError

COMMAND_CHANNEL = "RMINI_COMMAND"
STATUS_CHANNEL = "RMINI_STATUS"
RESET_CHANNEL = "RMINI_RESET"
DIAG_CHANNEL = "RMINI_DRIVER_DIAG"
OBSTACLES_CHANNEL = "RMINI_OBSTACLES"
OBSTACLE_AXES = ("x", "y", "z")  # RMINI_OBSTACLES coord names: f"{obstacle}.{axis}"
DEFAULT_LCM_URL = "udpm://239.255.76.67:7667?ttl=0"
STATUS_TIMEOUT_S = 0.1  # the diagram: status older than this is a fault (STATION_FAULT_STALE)
STARTUP_TIMEOUT_S = 5.0  # the diagram: how long to wait for the driver's first status
COMMAND_PERIOD_S = 0.01  # 100 Hz: the driver's loop rate and the diagram's command rate

STATION_FAULT_NONE = 0.0
STATION_FAULT_ROBOT_MODE = 1.0
STATION_FAULT_STALE = 2.0

_UDPM_OPTIONS = {"ttl", "recv_buf_size"}


class RobotMode(enum.IntEnum):
    """`lcmt_panda_status.robot_mode` values (Franka's), as the r_mini driver uses them."""

    kOther = 0  # link lost, arm silent or link too slow: the arm's state is unknown; holding
    kIdle = 1  # healthy, not following commands: start-up guard, no fresh command (holding)
    kMove = 2  # following commands
    kGuiding = 3  # unused
    kReflex = 4  # latched fault (rejected jump, arm watchdog/limit/hardware): holding until reset
    kUserStopped = 5  # unused
    kAutomaticErrorRecovery = 6  # reset sent, waiting for the arm to confirm


class DriverFault(enum.IntFlag):
    """Why the driver is not (or not only) following commands; `fault_bits` on the diag channel."""

    STARTUP_GUARD = 0x001  # commands are refused for a moment after the link comes up
    COMMAND_STALE = 0x002  # no command yet, or the last one is older than its expiry: holding
    BAD_COMMAND = 0x004  # the last command was rejected (joint count, control mode, not finite)
    JUMP = 0x008  # latched: a command jumped too far from the measured pose
    ARM_FAULT = 0x010  # latched on the arm: see arm_faults (watchdog, limit, hardware)
    LINK_LOST = 0x020  # the serial port is closed or failing
    ARM_SILENT = 0x040  # no valid STATUS within the status timeout
    LINK_SLOW = 0x080  # commands are acknowledged later than the latency limit
    RESET_PENDING = 0x100  # a reset was sent; waiting for the arm to confirm


LATCHED_FAULTS = DriverFault.JUMP | DriverFault.ARM_FAULT
LINK_FAULTS = DriverFault.LINK_LOST | DriverFault.ARM_SILENT | DriverFault.LINK_SLOW


def robot_mode(faults: int, tracking: bool) -> RobotMode:
    """The `robot_mode` the driver reports for its fault bits."""
    if faults & LINK_FAULTS:
        return RobotMode.kOther
    if faults & LATCHED_FAULTS:
        return RobotMode.kReflex
    if faults & DriverFault.RESET_PENDING:
        return RobotMode.kAutomaticErrorRecovery
    return RobotMode.kMove if tracking else RobotMode.kIdle


HEALTHY_MODES = (RobotMode.kIdle, RobotMode.kMove)


def is_healthy(mode: int) -> bool:
    """What the diagram's `r_mini.fault` output should be 0 for."""
    return mode in HEALTHY_MODES


DIAG_FIELDS = (
    "fault_bits", "arm_faults", "arm_mode", "encoderless", "link_up", "robot_mode",
    "loop_rate_hz", "status_rate_hz", "round_trip_ms", "command_success_rate",
    "frames_ok", "frames_rejected", "crc_error", "cobs_error", "bad_length", "unexpected_type",
    "unknown_type", "bad_field", "oversize", "duplicate", "out_of_order", "frames_lost",
    "arm_rx_rejected", "tx_frames", "tx_dropped", "link_losses",
    "commands_received", "commands_accepted", "rejected_startup", "rejected_faulted", "rejected_jump",
    "rejected_joint_count", "rejected_control_mode", "rejected_non_finite", "rejected_malformed",
    "commands_repeated", "commands_clamped", "commands_expired",
    "resets_accepted", "resets_rejected", "resets_failed",
    "loop_overruns", "tick_late_max_ms",
)


def validate_lcm_url(url: str) -> str:
    """Returns the URL if the driver can use it; RminiUserError naming the problem otherwise."""
    parts = urlsplit(url)
    if parts.scheme == "memq":
        raise RminiUserError(f"--lcm-url {url}: memq:// works only inside one process; the driver "
                             "is a separate process (use udpm://GROUP:PORT?ttl=0)")
    if parts.scheme != "udpm":
        raise RminiUserError(f"--lcm-url {url}: unknown LCM provider {parts.scheme!r} "
                             "(use udpm://GROUP:PORT?ttl=0)")
    try:
        group = ipaddress.IPv4Address(parts.hostname or "")
        port = parts.port
    except ValueError as error:
        raise RminiUserError(f"--lcm-url {url}: {error}") from None
    if not group.is_multicast:
        raise RminiUserError(f"--lcm-url {url}: {group} is not a multicast address (224.0.0.0/4)")
    if port is None or not 0 < port < 65536:
        raise RminiUserError(f"--lcm-url {url}: needs a port, e.g. udpm://{group}:7667?ttl=0")
    options = parse_qs(parts.query, keep_blank_values=True)
    unknown = sorted(set(options) - _UDPM_OPTIONS)
    if unknown:
        raise RminiUserError(f"--lcm-url {url}: unknown option {unknown[0]!r} (known: ttl, recv_buf_size)")
    for name, values in options.items():
        if not values[-1].isdigit():
            raise RminiUserError(f"--lcm-url {url}: option {name} must be a whole number")
    return url
