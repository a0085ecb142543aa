"""LcmObstacleMeasurements on its own (the message fixed on its input, as an LcmSubscriberSystem
would hold it), then behind a real LcmSubscriberSystem on memq://, and the planner's hold."""

import numpy as np
import pytest
from drake import lcmt_drake_signal
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmSubscriberSystem

from rmini_drake.lcm_conventions import OBSTACLES_CHANNEL
from rmini_drake.predictive.lcm_tracker import LcmObstacleMeasurements, message_positions, tracker_message
from rmini_drake.predictive.measurements import RECENT_MEASUREMENTS, MeasurementSet

NAMES = ["cylinder", "box"]
TIMEOUT_S = 0.5


def _dut():
    dut = LcmObstacleMeasurements(NAMES, timeout_s=TIMEOUT_S)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("tracker_message").FixValue(context, lcmt_drake_signal())
    return dut, context, Simulator(dut, context)


def _give(dut, context, message):
    dut.GetInputPort("tracker_message").FixValue(context, message)


def _ok(dut, context) -> float:
    return dut.GetOutputPort("tracker_ok").Eval(context)[0]


def test_the_message_format_round_trips_and_ignores_unknown_or_partial_names():
    message = tracker_message({"cylinder": [1.0, 0.1, 0.5], "ghost": [0, 0, 0]}, 1.25)
    assert message.timestamp == 1_250_000 and message.coord[:3] == ["cylinder.x", "cylinder.y", "cylinder.z"]
    decoded = lcmt_drake_signal.decode(message.encode())
    found = message_positions(decoded, NAMES)
    assert list(found) == [0]
    np.testing.assert_allclose(found[0], [1.0, 0.1, 0.5])
    partial = lcmt_drake_signal()
    partial.coord, partial.val, partial.dim = ["box.x", "box.y"], [1.0, 2.0], 2
    assert message_positions(partial, NAMES) == {}


def test_no_message_yet_gives_empty_measurements_and_not_ok():
    dut, context, simulator = _dut()
    simulator.AdvanceTo(1.0)
    measurements = dut.GetOutputPort("measurements").Eval(context)
    assert isinstance(measurements, MeasurementSet) and measurements.per_obstacle == ((), ())
    assert _ok(dut, context) == 0.0
    assert dut.stale_reason(context) == "no tracker message yet"


def test_messages_become_the_sensor_ports_measurement_set_with_their_sample_times():
    dut, context, simulator = _dut()
    for k in range(RECENT_MEASUREMENTS + 3):
        t = 0.1 + 0.05 * k
        simulator.AdvanceTo(t)
        _give(dut, context, tracker_message({"cylinder": [1.0 + k, 0.0, 0.5]}, t - 0.02))  # 20 ms old
    simulator.AdvanceTo(t + 0.02)
    measurements = dut.GetOutputPort("measurements").Eval(context)
    cylinder, box = measurements.per_obstacle
    assert box == ()
    assert len(cylinder) == RECENT_MEASUREMENTS  # the latest ones, oldest first
    assert [m.obstacle for m in cylinder] == [0] * RECENT_MEASUREMENTS
    samples = np.array([m.sample_time_s for m in cylinder])
    np.testing.assert_allclose(np.diff(samples), 0.05, atol=1e-6)
    assert samples[-1] == pytest.approx(t - 0.02)
    assert all(m.arrival_time_s >= m.sample_time_s for m in cylinder)
    np.testing.assert_allclose(cylinder[-1].position, [1.0 + RECENT_MEASUREMENTS + 2, 0.0, 0.5])
    assert measurements.newer_than(0, samples[-2]) == [cylinder[-1]]  # what the estimator asks
    assert _ok(dut, context) == 1.0


def test_a_repeated_message_is_taken_once():
    dut, context, simulator = _dut()
    _give(dut, context, tracker_message({"cylinder": [1.0, 0.0, 0.5]}, 0.05))
    simulator.AdvanceTo(0.5)  # the subscriber keeps its last message: polled 50 times, taken once
    assert len(dut.GetOutputPort("measurements").Eval(context).per_obstacle[0]) == 1


def test_a_tracker_that_falls_silent_is_not_ok_after_the_timeout():
    dut, context, simulator = _dut()
    _give(dut, context, tracker_message({}, 0.0 + 1e-6))  # a heartbeat: nothing in view yet
    simulator.AdvanceTo(0.02)
    assert _ok(dut, context) == 1.0
    simulator.AdvanceTo(TIMEOUT_S - 0.05)
    assert _ok(dut, context) == 1.0
    simulator.AdvanceTo(TIMEOUT_S + 0.1)
    assert _ok(dut, context) == 0.0 and "no tracker message for" in dut.stale_reason(context)


def test_an_obstacle_seen_once_and_then_missing_is_not_ok():
    dut, context, simulator = _dut()
    _give(dut, context, tracker_message({"cylinder": [1.0, 0.0, 0.5]}, 0.01))
    simulator.AdvanceTo(0.1)
    t = 0.1
    while t < 1.0:  # the tracker goes on, but without the cylinder
        t += 0.05
        _give(dut, context, tracker_message({"box": [0.0, 0.0, 0.0]}, t))
        simulator.AdvanceTo(t)
    assert _ok(dut, context) == 0.0 and "no measurement of cylinder" in dut.stale_reason(context)


def test_through_a_real_subscriber_on_memq():
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    subscriber = builder.AddSystem(LcmSubscriberSystem.Make(OBSTACLES_CHANNEL, lcmt_drake_signal, lcm))
    dut = builder.AddSystem(LcmObstacleMeasurements(NAMES, timeout_s=TIMEOUT_S))
    builder.Connect(subscriber.get_output_port(), dut.GetInputPort("tracker_message"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.Initialize()
    context = dut.GetMyContextFromRoot(simulator.get_context())
    for k in range(5):
        t = 0.1 * (k + 1)
        simulator.AdvanceTo(t)
        lcm.Publish(OBSTACLES_CHANNEL, tracker_message({"box": [0.1 * k, 0.0, 0.2]}, t - 0.01).encode())
        simulator.AdvanceTo(t + 0.02)
    box = dut.GetOutputPort("measurements").Eval(context).per_obstacle[1]
    assert len(box) == 5
    np.testing.assert_allclose([m.sample_time_s for m in box], [0.09, 0.19, 0.29, 0.39, 0.49], atol=1e-6)
    assert dut.GetOutputPort("tracker_ok").Eval(context)[0] == 1.0
