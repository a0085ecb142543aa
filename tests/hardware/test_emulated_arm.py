"""`rmini emulate-arm --pty` as a process, driven by the test as the host (no driver, no LCM)."""

import os
import signal
import time

import pytest
from harness import mode_is

from rmini_drake.hardware.protocol import (
    HOST_ACCEPTS,
    ArmMode,
    Capability,
    Command,
    CommandFlag,
    Hello,
    Info,
    Status,
    StatusFlag,
    StreamDecoder,
    encode_frame,
    to_micro_vector,
)
from rmini_drake.hardware.serial_port import LinkLost, open_serial


class Host:
    """The test's end of the pty: greet, command, collect statuses."""

    def __init__(self, path, baud=115200):
        self.port = open_serial(path, baud)
        self.decoder = StreamDecoder(HOST_ACCEPTS)
        self.seq = 0
        self.messages = []
        self.received_at = []

    def send(self, message):
        self.port.write(encode_frame(message))
        self.seq += 1

    def hello(self):
        self.send(Hello(seq=self.seq, time_us=0))

    def command(self, q, flags=0):
        self.send(Command(seq=self.seq, time_us=0, flags=flags, position_urad=to_micro_vector(q)))

    def pump(self, duration):
        deadline = time.monotonic() + duration
        while time.monotonic() < deadline:
            new = self.decoder.feed(self.port.read())
            self.messages += new
            self.received_at += [time.monotonic()] * len(new)
            time.sleep(0.002)

    def statuses(self):
        return [m for m in self.messages if isinstance(m, Status)]

    def greet(self, timeout=5.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.hello()
            self.pump(0.1)
            if any(isinstance(m, Info) for m in self.messages) and self.statuses():
                return self.statuses()[-1]
        raise AssertionError("the emulated arm did not answer")


def positions(status):
    return [p / 1e6 for p in status.position_urad]


def test_prints_the_pty_path_first_and_answers_hello_with_info(procs):
    arm = procs.emulator()
    assert arm.path.startswith("/dev/pts/")
    host = Host(arm.path)
    status = host.greet()
    info = [m for m in host.messages if isinstance(m, Info)][-1]
    assert (info.protocol_version, info.num_joints, info.watchdog_ms) == (1, 6, 200)
    assert info.firmware == "emulator"
    assert status.mode == ArmMode.IDLE
    host.pump(0.5)  # idle: heartbeat STATUS every 50 ms
    assert 6 <= len(host.statuses()) <= 14


def test_follows_commands_velocity_limited(procs, description):
    arm = procs.emulator()
    host = Host(arm.path)
    q0 = positions(host.greet())
    goal = list(q0)
    goal[0] += 0.3
    start = time.monotonic()
    while time.monotonic() - start < 0.5:
        host.command(goal)
        host.pump(0.01)
    q = positions(host.statuses()[-1])
    assert host.statuses()[-1].mode == ArmMode.TRACKING
    assert 0.3 * 0.8 < q[0] - q0[0] <= 0.3 + 1e-3
    speeds = [abs(s.velocity_urad_s[0]) / 1e6 for s in host.statuses()]
    assert max(speeds) <= description.velocity_limits[0] + 1e-6


def test_watchdog_holds_and_latches_200_ms_after_the_last_command_until_reset(procs):
    arm = procs.emulator()
    host = Host(arm.path)
    q0 = positions(host.greet())
    for _ in range(20):
        host.command(q0)
        host.pump(0.01)
    last_command = time.monotonic()
    fault = arm.wait_for_event(mode_is("fault"), timeout=2.0)
    assert fault is not None and fault["faults"] == ["watchdog"]
    assert 200.0 <= fault["since_command_ms"] <= 200.0 + 30.0  # the arm's own clock
    assert fault["t"] - last_command <= 0.2 + 0.1  # wall clock, with scheduler noise
    host.pump(0.05)
    host.command(q0)  # an ordinary command does not clear it
    host.pump(0.1)
    assert host.statuses()[-1].mode == ArmMode.FAULT
    host.command(q0, flags=int(CommandFlag.RESET_FAULT))
    host.pump(0.1)
    assert (host.statuses()[-1].mode, host.statuses()[-1].faults) == (ArmMode.HOLDING, 0)


def test_encoderless_mode_reports_its_estimate_as_such(procs):
    arm = procs.emulator("--encoderless")
    host = Host(arm.path)
    status = host.greet()
    info = [m for m in host.messages if isinstance(m, Info)][-1]
    assert info.capabilities & Capability.ENCODERLESS
    assert status.flags & StatusFlag.ESTIMATED


def test_under_20_percent_bit_flips_no_corrupted_frame_is_accepted_either_way(procs):
    arm = procs.emulator("--bit-flips", "0.2", "--seed", "7", "--stats-interval", "0.5")
    host = Host(arm.path)
    q0 = positions(host.greet())
    start = time.monotonic()
    while time.monotonic() - start < 3.0:
        host.command(q0)
        host.pump(0.01)
    arm.stop()
    stats = arm.last_stats()
    assert stats["rx_injected"]["corrupted"] > 30
    assert stats["rx_corrupted_accepted"] == 0  # ground truth: the arm knows what it corrupted
    assert stats["rx"]["rejected"] >= stats["rx_injected"]["corrupted"]
    assert host.decoder.counters.rejected >= 0.7 * stats["tx_injected"]["corrupted"]
    assert host.decoder.counters.frames_ok <= stats["tx_frames"] - stats["tx_injected"]["corrupted"]
    for status in host.statuses():  # every accepted status is sane
        assert all(abs(p - q) < 0.01 for p, q in zip(positions(status), q0))


def test_a_host_at_the_wrong_baud_gets_only_garbage(procs):
    arm = procs.emulator("--baud", "115200")
    host = Host(arm.path, baud=9600)
    for _ in range(5):
        host.hello()
        host.pump(0.1)
    assert host.messages == []
    assert host.decoder.counters.rejected > 0
    assert arm.wait_for_event(lambda e: e["event"] == "baud_mismatch", timeout=1.0)["host_baud"] == 9600


def test_disconnect_closes_the_pty_after_the_set_time(procs):
    arm = procs.emulator("--disconnect-after", "0.5")
    host = Host(arm.path)
    host.greet()
    with pytest.raises(LinkLost):
        host.pump(3.0)
    assert arm.wait(5.0) == 0
    assert arm.wait_for_event(lambda e: e["event"] == "disconnect", timeout=1.0) is not None


def test_a_frozen_board_falls_silent_then_latches_its_watchdog(procs):
    arm = procs.emulator("--freeze-after", "0.3", "--freeze-for", "0.5")
    host = Host(arm.path)
    q0 = positions(host.greet())
    start = time.monotonic()
    while time.monotonic() - start < 1.5:
        host.command(q0)
        host.pump(0.01)
    freeze = arm.wait_for_event(lambda e: e["event"] == "freeze", timeout=0.1)
    unfreeze = arm.wait_for_event(lambda e: e["event"] == "unfreeze", timeout=0.1)
    assert freeze and unfreeze
    assert unfreeze["t"] - freeze["t"] == pytest.approx(0.5, abs=0.1)
    heard = [t for t, m in zip(host.received_at, host.messages) if isinstance(m, Status)]
    assert not [t for t in heard if freeze["t"] + 0.02 < t < unfreeze["t"]]  # silent while frozen
    fault = arm.wait_for_event(mode_is("fault"), timeout=1.0)
    assert fault is not None and fault["faults"] == ["watchdog"]
    assert fault["t"] >= unfreeze["t"]  # detected on the first pass after the freeze


def test_a_stall_of_the_emulator_process_is_told_as_a_loop_stall_event(procs):
    # A real board never stalls; the emulator's process can (a busy host), and says so, so a
    # late acknowledgement in a test can be laid at the host machine's door.
    arm = procs.emulator("--stats-interval", "0.2")
    time.sleep(0.5)
    assert not [e for e in arm.events() if e.get("event") == "loop_stall"]
    os.kill(arm.proc.pid, signal.SIGSTOP)
    time.sleep(0.25)
    os.kill(arm.proc.pid, signal.SIGCONT)
    stall = arm.wait_for_event(lambda e: e.get("event") == "loop_stall", timeout=2.0)
    assert stall is not None and 200 <= stall["ms"] < 2000, stall
    time.sleep(0.3)
    arm.stop()
    stats = arm.last_stats()
    assert stats["loop_stalls"] >= 1 and stats["loop_stall_max_ms"] >= stall["ms"]
