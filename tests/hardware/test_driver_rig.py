"""The driver and the emulated arm as separate processes over a pty, commanded over udpm:// LCM.

Each test injects one fault and asserts the safe outcome. Timing bounds carry a margin for
this machine's scheduler noise (a bare 10 ms sleep loop here sees 50-100 ms stalls now and
then); the measured values are in the assertion messages.
"""

import re
import time

import numpy as np
import pytest
from harness import mode_is

from rmini_drake.hardware import lcm_bridge
from rmini_drake.lcm_conventions import DriverFault, RobotMode

FAST_GUARD = ("--startup-guard", "0.2")
SLACK = 0.1  # [s] scheduler noise allowance on reaction times


def offset(q, joint, delta):
    q = list(q)
    q[joint] += delta
    return q


def has_fault(bit):
    return lambda d: int(d["fault_bits"]) & bit


def mode(m):
    return lambda s: s.robot_mode == m


def usual_mode(peer, seconds=0.5):
    """The most common robot_mode of the last `seconds` of status (robust to a one-off stall)."""
    recent = [s.message.robot_mode for s in peer.statuses if s.t > time.monotonic() - seconds]
    return max(set(recent), key=recent.count)


def test_tracks_commands_and_publishes_status_at_the_loop_rate(make_rig, description):
    rig = make_rig(driver_args=FAST_GUARD)
    goal = offset(rig.q0, 0, 0.1)
    time.sleep(0.2)
    rig.peer.stream(goal, 2.0)
    status = rig.peer.latest_status()
    assert usual_mode(rig.peer) == RobotMode.kMove
    np.testing.assert_allclose(status.joint_position, goal, atol=2e-3)  # encoder resolution 0.4 mrad
    np.testing.assert_allclose(status.joint_position_desired, goal, atol=1e-5)  # what the arm acknowledged
    diags = [d for t, d in rig.peer.diags if t > time.monotonic() - 1.0]
    assert np.median([d["loop_rate_hz"] for d in diags]) >= 90
    assert np.median([d["status_rate_hz"] for d in diags]) >= 85
    assert diags[-1]["command_success_rate"] >= 0.9
    assert diags[-1]["frames_rejected"] <= 1  # at most the partial frame in flight when the port opened
    speeds = [abs(s.message.joint_velocity[0]) for s in rig.peer.statuses]
    assert max(speeds) <= description.velocity_limits[0] + 1e-6


def test_commands_during_the_startup_guard_are_rejected(make_rig):
    rig = make_rig(driver_args=("--startup-guard", "1.5"))
    goal = offset(rig.q0, 0, 0.1)
    rig.peer.stream(goal, 0.5)
    status = rig.peer.latest_status()
    assert status.robot_mode == RobotMode.kIdle
    np.testing.assert_allclose(status.joint_position, rig.q0, atol=1e-9)  # not moved
    diag = rig.peer.latest_diag()
    assert diag["rejected_startup"] > 10 and int(diag["fault_bits"]) & DriverFault.STARTUP_GUARD
    assert rig.peer.wait_for_status(lambda s: abs(s.joint_position[0] - goal[0]) < 2e-3, timeout=5.0,
                                    command=goal) is not None  # and after the guard it moves


def test_a_command_beyond_a_joint_limit_is_clamped_inside_the_margin(make_rig, description):
    upper = description.upper_limits[0]
    start = [upper - 0.1, 1.5707963, 3.1415927, 0.0, 3.1415927, 0.0]
    rig = make_rig(emulator_args=("--initial-pose", ",".join(map(str, start))), driver_args=FAST_GUARD)
    beyond = offset(rig.q0, 0, 0.2)  # 0.1 rad past the limit, within the jump threshold
    time.sleep(0.2)
    rig.peer.stream(beyond, 1.5)
    status = rig.peer.latest_status()
    assert status.joint_position_desired[0] == pytest.approx(upper - 0.05, abs=1e-6)
    assert status.joint_position[0] == pytest.approx(upper - 0.05, abs=2e-3)
    assert rig.peer.latest_diag()["commands_clamped"] > 0


def test_each_step_is_limited_to_velocity_limit_times_period(make_rig, description):
    rig = make_rig(driver_args=FAST_GUARD)
    joint, step = 1, 0.25  # below the 0.3 rad jump threshold
    goal = offset(rig.q0, joint, step)
    time.sleep(0.2)
    rig.peer.stream(goal, 1.2)
    desired = [(s.message.robot_utime / 1e6, s.message.joint_position_desired[joint] - rig.q0[joint])
               for s in rig.peer.statuses]
    moving = [(t, d) for t, d in desired if 1e-6 < d]
    arrived = [t for t, d in moving if d > step - 1e-6]
    assert moving and arrived
    ramp = arrived[0] - moving[0][0]
    v_max = description.velocity_limits[joint]
    assert ramp >= step / v_max - 0.03, f"the target ramped in {ramp:.3f} s"
    # Each control tick moves the target by at most v_max x period, a full step while the goal is
    # farther. Statuses sample those ticks at the arm's pace (a late one covers two ticks), so
    # every increment short of the goal is a whole number of full steps; the ramp's duration
    # above bounds how many ticks there were. (Comparing increments with the arm's own status
    # intervals instead flaked under load: 2 ticks acknowledged 8.9 ms apart.)
    full_step = v_max * 0.01  # the driver's default 100 Hz
    for (_, d0), (_, d1) in zip(moving, moving[1:]):
        if d1 < step - 1e-6:
            steps = (d1 - d0) / full_step
            assert abs(steps - round(steps)) < 1e-3, f"a {d1 - d0:.6f} rad increment is not whole steps"


def test_a_half_radian_jump_is_rejected_and_latched_until_a_reset_at_the_current_pose(make_rig):
    rig = make_rig(driver_args=FAST_GUARD)
    peer = rig.peer
    time.sleep(0.2)
    peer.stream(rig.q0, 0.3)
    jump = offset(rig.q0, 2, 0.5)
    assert peer.wait_for_status(mode(RobotMode.kReflex), timeout=2.0, command=jump) is not None
    assert peer.wait_for_diag(has_fault(DriverFault.JUMP), timeout=1.0)["rejected_jump"] >= 1
    small = offset(rig.q0, 2, 0.05)
    peer.stream(small, 0.5)  # a sensible command does not clear the latch
    status = peer.latest_status()
    assert status.robot_mode == RobotMode.kReflex
    np.testing.assert_allclose(status.joint_position, rig.q0, atol=2e-3)  # the arm never moved
    assert peer.latest_diag()["rejected_faulted"] > 0
    peer.publish_reset(offset(rig.q0, 2, 0.2))  # not the current pose: refused
    peer.pump(0.3)
    assert peer.latest_status().robot_mode == RobotMode.kReflex and peer.latest_diag()["resets_rejected"] >= 1
    peer.publish_reset(list(peer.latest_status().joint_position))
    assert peer.wait_for_status(mode(RobotMode.kIdle), timeout=2.0) is not None
    assert peer.wait_for_status(lambda s: abs(s.joint_position[2] - small[2]) < 2e-3, timeout=3.0,
                                command=small) is not None
    log = "\n".join(rig.driver.stderr)  # the driver's log says what latched, and why, and when it cleared
    assert re.search(r"s: fault JUMP \(joint 3 commanded 0\.(49|50)\d rad from the measured pose", log), log
    assert "cleared JUMP" in log, log


def test_a_command_with_the_wrong_joint_count_is_counted_and_flagged(make_rig):
    rig = make_rig(driver_args=FAST_GUARD)
    seven = lcm_bridge.encode_command(rig.q0 + [0.0])
    time.sleep(0.3)
    for _ in range(30):
        rig.peer.publish_raw(seven)
        rig.peer.pump(0.01)
    rig.peer.pump(0.3)
    diag = rig.peer.latest_diag()
    assert int(diag["fault_bits"]) & DriverFault.BAD_COMMAND
    assert diag["rejected_joint_count"] >= 25  # LCM itself may drop one when this machine stalls
    assert diag["commands_accepted"] == 0 and diag["rejected_joint_count"] == diag["commands_received"]
    assert rig.peer.latest_status().robot_mode == RobotMode.kIdle
    rig.peer.stream(rig.q0, 0.3)
    assert not int(rig.peer.latest_diag()["fault_bits"]) & DriverFault.BAD_COMMAND


def test_killing_the_lcm_peer_makes_the_arm_hold_within_the_command_expiry(procs, lcm_url):
    arm = procs.emulator()
    procs.driver(arm.path, lcm_url, *FAST_GUARD)
    began = time.monotonic()  # the emulator's event clock
    peer = procs.peer(lcm_url, "--amplitude", "0.05", "--frequency", "1")
    assert peer.wait_streaming(timeout=20.0)
    assert arm.wait_for_event(mode_is("tracking"), timeout=5.0, after=began) is not None
    time.sleep(0.3)
    killed = peer.kill()
    hold = arm.wait_for_event(mode_is("holding"), timeout=2.0, after=killed)
    assert hold is not None
    reaction = hold["t"] - killed
    assert 0.08 <= reaction <= 0.1 + 0.02 + SLACK, f"held {reaction * 1e3:.0f} ms after the peer died"
    assert hold["faults"] == []  # a stale command holds; it is not a latched fault


def test_killing_the_driver_latches_the_arms_watchdog_within_200_ms(procs, lcm_url):
    arm = procs.emulator()
    driver = procs.driver(arm.path, lcm_url, *FAST_GUARD)
    began = time.monotonic()  # the emulator's event clock
    peer = procs.peer(lcm_url, "--amplitude", "0.05", "--frequency", "1")
    assert peer.wait_streaming(timeout=20.0)
    assert arm.wait_for_event(mode_is("tracking"), timeout=5.0, after=began) is not None
    time.sleep(0.3)
    killed = driver.kill()
    fault = arm.wait_for_event(mode_is("fault"), timeout=2.0, after=killed)
    assert fault is not None and fault["faults"] == ["watchdog"]
    assert 200.0 <= fault["since_command_ms"] <= 200.0 + 20.0, fault
    reaction = fault["t"] - killed
    assert reaction <= 0.2 + SLACK, f"latched {reaction * 1e3:.0f} ms after the driver died"


def test_a_closed_pty_is_reported_as_link_lost_while_status_keeps_flowing(make_rig):
    rig = make_rig(emulator_args=("--disconnect-after", "1.5"), driver_args=FAST_GUARD)
    diag = rig.peer.wait_for_diag(has_fault(DriverFault.LINK_LOST), timeout=5.0, command=rig.q0)
    assert diag is not None and diag["link_losses"] >= 1 and diag["link_up"] == 0
    unplugged = rig.emulator.wait_for_event(lambda e: e["event"] == "disconnect", timeout=1.0)
    assert unplugged is not None
    rig.peer.pump(0.05)  # a status published with that diag may still be in the socket
    told = [s.t for s in rig.peer.statuses
            if s.t > unplugged["t"] and s.message.robot_mode == RobotMode.kOther]
    assert told and told[0] - unplugged["t"] <= 0.02 + SLACK, f"kOther after {told[0] - unplugged['t']:.3f} s"
    before = len(rig.peer.statuses)
    rig.peer.stream(rig.q0, 0.5)
    assert len(rig.peer.statuses) - before >= 5  # the diagram keeps hearing that the arm is gone
    assert all(s.message.robot_mode == RobotMode.kOther for s in rig.peer.statuses[before:])
    assert rig.driver.alive()


def test_under_20_percent_bit_flips_no_corrupted_frame_is_accepted_and_rejections_are_counted(make_rig,
                                                                                              description):
    rig = make_rig(emulator_args=("--bit-flips", "0.2", "--seed", "3"), driver_args=FAST_GUARD)
    time.sleep(0.2)
    rig.peer.stream(lambda t: offset(rig.q0, 0, 0.05 * np.sin(2 * np.pi * t)), 4.0)
    diag = rig.peer.latest_diag()
    rig.emulator.stop()
    stats = rig.emulator.last_stats()
    assert stats["rx_injected"]["corrupted"] > 50 and stats["tx_injected"]["corrupted"] > 50
    assert stats["rx_corrupted_accepted"] == 0  # the arm acted on no corrupted command
    assert diag["frames_rejected"] >= 0.5 * stats["tx_injected"]["corrupted"]
    assert diag["frames_ok"] <= stats["tx_frames"] - stats["tx_injected"]["corrupted"]
    assert diag["arm_rx_rejected"] > 0
    assert 0.4 < diag["command_success_rate"] < 0.95
    for received in rig.peer.statuses:  # nothing wild reached the diagram
        q = np.array(received.message.joint_position)
        assert np.all(q >= description.lower_limits) and np.all(q <= description.upper_limits)
        assert abs(q[0] - rig.q0[0]) <= 0.05 + 2e-3
    # It kept tracking through the noise: nearly every status the peer heard says kMove. (A
    # count against the nominal 100 Hz failed once in a full CI run with the peer hearing few
    # statuses while the command success rate above was fine: the peer's share of a loaded
    # 2-core machine, not the driver's tracking.)
    moving = [s for s in rig.peer.statuses if s.message.robot_mode == RobotMode.kMove]
    assert len(rig.peer.statuses) > 20
    assert len(moving) > 0.6 * len(rig.peer.statuses)


def test_link_delays_beyond_the_expiry_make_the_driver_hold_and_report_a_slow_link(make_rig, description):
    rig = make_rig(emulator_args=("--delay", "0.15"), driver_args=FAST_GUARD)
    goal = offset(rig.q0, 0, 0.2)
    time.sleep(0.2)
    rig.peer.stream(goal, 2.0)
    diag = rig.peer.latest_diag()
    assert int(diag["fault_bits"]) & DriverFault.LINK_SLOW and diag["robot_mode"] == RobotMode.kOther
    assert rig.peer.latest_status().robot_mode == RobotMode.kOther
    hold = rig.emulator.wait_for_event(mode_is("holding"), timeout=1.0)
    assert hold is not None
    moved = abs(rig.peer.latest_status().joint_position[0] - rig.q0[0])
    assert moved <= description.velocity_limits[0] * (0.1 + 0.05) + 2e-3, f"moved {moved:.3f} rad"
    later = [e["mode"] for e in rig.emulator.events() if e.get("event") == "mode" and e["t"] > hold["t"]]
    assert "tracking" not in later, later  # it never followed the slow link's commands again
    log = "\n".join(rig.driver.stderr)  # the log says how late the acknowledgement was
    late = re.search(r"s: fault [A-Z_|]*LINK_SLOW[A-Z_|]* \(.*a command unacknowledged for (\d+) ms", log)
    assert late is not None and int(late.group(1)) >= 100, log  # the limit, 100 ms, is passed


def test_a_republished_command_with_the_same_utime_is_not_fresh_and_the_arm_holds(make_rig):
    """LcmPublisherSystem republishes its last message; a diagram with nothing new keeps utime still."""
    rig = make_rig(driver_args=FAST_GUARD)
    time.sleep(0.2)
    rig.peer.stream(offset(rig.q0, 0, 0.02), 0.3)
    stale = lcm_bridge.encode_command(offset(rig.q0, 0, 0.02), utime=123456789)
    started = time.monotonic()
    while time.monotonic() - started < 0.6:
        rig.peer.publish_raw(stale)
        rig.peer.pump(0.01)
    assert usual_mode(rig.peer, 0.3) == RobotMode.kIdle
    diag = rig.peer.latest_diag()
    assert int(diag["fault_bits"]) & DriverFault.COMMAND_STALE and diag["commands_repeated"] >= 30
    hold = rig.emulator.wait_for_event(mode_is("holding"), timeout=1.0, after=started)
    assert hold is not None and hold["t"] - started <= 0.1 + 0.02 + SLACK


def test_a_paused_peer_holds_the_arm_and_tracking_resumes_without_a_reset(make_rig):
    rig = make_rig(driver_args=FAST_GUARD)
    time.sleep(0.2)
    rig.peer.stream(offset(rig.q0, 0, 0.02), 0.5)
    assert usual_mode(rig.peer, 0.3) == RobotMode.kMove
    paused = time.monotonic()
    rig.peer.pump(0.3)
    status = rig.peer.latest_status()
    assert status.robot_mode == RobotMode.kIdle
    assert int(rig.peer.latest_diag()["fault_bits"]) & DriverFault.COMMAND_STALE
    hold = rig.emulator.wait_for_event(mode_is("holding"), timeout=1.0, after=paused)
    assert hold is not None and hold["faults"] == []
    assert rig.peer.wait_for_status(mode(RobotMode.kMove), timeout=1.0, command=offset(rig.q0, 0, 0.04))
    assert rig.emulator.wait_for_event(mode_is("tracking"), timeout=1.0, after=hold["t"]) is not None
    assert not [e for e in rig.emulator.events() if e["event"] == "mode" and e["faults"]]  # no reset needed


def test_a_frozen_arm_is_reported_silent_then_faulted_until_reset(make_rig):
    rig = make_rig(emulator_args=("--freeze-after", "1.2", "--freeze-for", "0.4"), driver_args=FAST_GUARD)
    rig.peer.stream(rig.q0, 0.5)
    freeze = rig.emulator.wait_for_event(lambda e: e["event"] == "freeze", timeout=3.0)
    assert freeze is not None
    silent = rig.peer.wait_for_diag(has_fault(DriverFault.ARM_SILENT), timeout=1.0, command=rig.q0)
    assert silent is not None and silent["robot_mode"] == RobotMode.kOther
    faulted = rig.peer.wait_for_status(mode(RobotMode.kReflex), timeout=2.0, command=rig.q0)
    assert faulted is not None
    assert rig.peer.wait_for_diag(lambda d: d["arm_faults"] == 1, timeout=1.0) is not None  # WATCHDOG
    rig.peer.publish_reset(list(faulted.joint_position))
    assert rig.peer.wait_for_status(mode(RobotMode.kIdle), timeout=2.0) is not None
    assert rig.peer.wait_for_status(mode(RobotMode.kMove), timeout=2.0, command=rig.q0) is not None


def test_an_encoderless_arm_is_reported_as_such(make_rig):
    rig = make_rig(emulator_args=("--encoderless",), driver_args=FAST_GUARD)
    assert rig.peer.wait_for_diag(lambda d: d["encoderless"] == 1, timeout=2.0) is not None


def test_a_stopped_driver_holds_the_arm_and_a_new_one_resynchronises(procs, lcm_url):
    arm = procs.emulator()
    first = procs.driver(arm.path, lcm_url, *FAST_GUARD)
    from harness import LcmPeer
    peer = LcmPeer(lcm_url)
    q0 = list(peer.wait_for_status(timeout=20.0).joint_position)
    time.sleep(0.2)
    peer.stream(q0, 0.4)
    stopped = time.monotonic()
    assert first.stop() == 0  # SIGTERM: a clean shutdown sends a last HOLD
    hold = arm.wait_for_event(mode_is("holding"), timeout=1.0, after=stopped - 0.2)
    fault = arm.wait_for_event(mode_is("fault"), timeout=1.0, after=stopped)
    assert hold is not None and hold["t"] - stopped <= 0.1 + SLACK
    assert fault is not None and 200.0 <= fault["since_command_ms"] <= 220.0
    assert fault["t"] - stopped <= 0.2 + SLACK
    procs.driver(arm.path, lcm_url, *FAST_GUARD)  # its sequence numbers start again at 0
    status = peer.wait_for_status(mode(RobotMode.kReflex), timeout=20.0)
    assert status is not None, "the new driver must report the arm's latched watchdog"
    peer.publish_reset(list(status.joint_position))
    assert peer.wait_for_status(mode(RobotMode.kIdle), timeout=2.0) is not None
    assert peer.wait_for_status(mode(RobotMode.kMove), timeout=2.0, command=q0) is not None


def test_a_lost_port_is_reopened_and_the_new_session_starts_with_the_guard(procs, lcm_url, tmp_path):
    """The cable is pulled and plugged back: the device path (a by-id style symlink) returns."""
    from harness import LcmPeer
    port = tmp_path / "ttyRMINI"
    first = procs.emulator()
    port.symlink_to(first.path)
    procs.driver(str(port), lcm_url, *FAST_GUARD)
    peer = LcmPeer(lcm_url)
    q0 = list(peer.wait_for_status(timeout=20.0).joint_position)
    assert peer.wait_for_status(mode(RobotMode.kMove), timeout=3.0, command=q0) is not None
    first.kill()
    lost = peer.wait_for_diag(has_fault(DriverFault.LINK_LOST), timeout=2.0, command=q0)
    assert lost is not None
    second = procs.emulator()
    port.unlink()
    port.symlink_to(second.path)
    back = peer.wait_for_diag(lambda d: d["link_up"] == 1 and d["link_losses"] >= 1, timeout=5.0, command=q0)
    assert back is not None
    assert peer.wait_for_status(mode(RobotMode.kMove), timeout=3.0, command=q0) is not None
    assert peer.latest_diag()["rejected_startup"] > lost["rejected_startup"]  # the guard ran again
