"""The emulated arm's parts: joint dynamics, paced UART and seeded frame faults."""

import random

import numpy as np
import pytest

from rmini_drake.hardware.emulated_arm import PacedLine
from rmini_drake.hardware.fault_injection import FrameMangler, FrameSplitter, LinkFaults
from rmini_drake.hardware.joint_model import JointModel


def test_joints_approach_the_target_first_order_and_never_exceed_the_velocity_limit():
    joints = JointModel([0.0] * 6, [1.0] * 6, tau=0.05)
    joints.step([0.01] * 6, 0.05)  # small error: unsaturated, about 1 - e^-1 of the way
    assert joints.q[0] == pytest.approx(0.01 * (1 - np.exp(-1)), rel=0.02)
    joints = JointModel([0.0] * 6, [1.0] * 6, tau=0.05)
    joints.step([1.0] * 6, 0.1)  # large error: saturated at 1 rad/s
    assert joints.q[0] == pytest.approx(0.1, abs=1e-9)
    joints.step([1.0] * 6, 5.0)
    assert joints.q[0] == pytest.approx(1.0, abs=1e-6)


def test_encoders_quantise_and_encoderless_reports_the_estimate():
    joints = JointModel([0.12345] * 6, [1.0] * 6, encoder_counts=4096)
    resolution = 2 * np.pi / 4096
    assert abs(joints.measured_position()[0] - 0.12345) <= resolution / 2
    assert joints.measured_position()[0] != 0.12345
    assert JointModel([0.12345] * 6, [1.0] * 6).measured_position()[0] == 0.12345


def test_the_uart_delivers_no_faster_than_its_baud():
    line = PacedLine(115200)
    line.push(b"x" * 115, 0.0)
    assert line.pop(0.005) == b"x" * 57  # 11 520 bytes/s
    assert line.pop(0.0101) == b"x" * 58


def test_frames_are_split_at_the_delimiter_keeping_partial_ones():
    splitter = FrameSplitter()
    assert splitter.feed(b"ab\x00cd") == [b"ab\x00"]
    assert splitter.feed(b"e\x00\x00") == [b"cde\x00", b"\x00"]


def test_fault_injection_is_deterministic_for_a_seed_and_counts_what_it_did():
    def run(seed):
        mangler = FrameMangler(LinkFaults(drop=0.1, duplicate=0.1, bit_flips=0.2), random.Random(seed))
        out = []
        for k in range(2000):
            mangler.push(bytes([k % 250 + 1, 7, 0]), 0.0)
            out += mangler.pop_due(0.0)
        return out, vars(mangler.counters)
    first, counters = run(1)
    assert run(1) == (first, counters)
    assert run(2)[0] != first
    assert 150 < counters["dropped"] < 250 and 300 < counters["corrupted"] < 420
    assert len(first) == 2000 - counters["dropped"] + counters["duplicated"]
    assert sum(corrupted for _, corrupted in first) >= counters["corrupted"]


def test_delayed_frames_come_out_after_the_delay():
    mangler = FrameMangler(LinkFaults(delay=0.15), random.Random(0))
    mangler.push(b"a\x00", 1.0)
    assert mangler.pop_due(1.149) == []
    assert mangler.pop_due(1.15) == [(b"a\x00", False)]
