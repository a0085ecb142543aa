"""ObstacleSensor on its own: rate, latency, noise, dropout, seeding and absent obstacles."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource

from rmini_drake.predictive.measurements import RECENT_MEASUREMENTS
from rmini_drake.predictive.sensor import ObstacleSensor, SensorSpec

POSITION = np.array([1.0, -0.2, 0.5])
PRESENT = np.concatenate([POSITION, np.zeros(3), [1.0]])


def _run(spec, until_s, *, seed=1, state=PRESENT, obstacles=("cyl",)):
    """Advances a sensor with fixed obstacle states; returns every measurement seen on the
    output port (by obstacle, keyed by sample time) and the dut with its context."""
    dut = ObstacleSensor(list(obstacles), spec, seed=seed)
    context = dut.CreateDefaultContext()
    for k in range(len(obstacles)):
        dut.get_input_port(k).FixValue(context, state)
    seen = [dict() for _ in obstacles]

    def monitor(root_context):
        for k, samples in enumerate(dut.GetOutputPort("measurements").Eval(root_context).per_obstacle):
            for m in samples:
                seen[k][m.sample_time_s] = m
        return EventStatus.Succeeded()

    simulator = Simulator(dut, context)
    simulator.set_monitor(monitor)
    simulator.AdvanceTo(until_s)
    return seen, dut, context


def test_sensor_samples_at_its_rate():
    seen, _, _ = _run(SensorSpec(rate_hz=20.0), 1.99)
    times = np.array(sorted(seen[0]))
    assert len(times) == 40  # samples at 0, 0.05, ..., 1.95
    np.testing.assert_allclose(np.diff(times), 0.05, atol=1e-9)
    assert times[0] == pytest.approx(0.0)


def test_faster_sensor_delivers_more_measurements():
    slow, _, _ = _run(SensorSpec(rate_hz=10.0), 2.99)
    fast, _, _ = _run(SensorSpec(rate_hz=30.0), 2.99)
    assert len(slow[0]) == 30
    assert len(fast[0]) == 90


def test_measurement_is_invisible_until_latency_has_passed():
    dut = ObstacleSensor(["cyl"], SensorSpec(rate_hz=20.0, latency_s=0.1), seed=1)
    context = dut.CreateDefaultContext()
    dut.get_input_port(0).FixValue(context, PRESENT)
    simulator = Simulator(dut, context)
    port = dut.GetOutputPort("measurements")
    simulator.AdvanceTo(0.1 - 1e-6)
    assert port.Eval(context).per_obstacle[0] == ()
    simulator.AdvanceTo(0.1)
    delivered = port.Eval(context).per_obstacle[0]
    assert len(delivered) == 1
    assert delivered[0].sample_time_s == pytest.approx(0.0)
    assert delivered[0].arrival_time_s == pytest.approx(0.1)


def test_latency_only_delays_delivery_between_samples():
    dut = ObstacleSensor(["cyl"], SensorSpec(rate_hz=20.0, latency_s=0.1), seed=1)
    context = dut.CreateDefaultContext()
    dut.get_input_port(0).FixValue(context, PRESENT)
    simulator = Simulator(dut, context)
    port = dut.GetOutputPort("measurements")
    simulator.AdvanceTo(0.15 - 1e-6)
    assert [m.sample_time_s for m in port.Eval(context).per_obstacle[0]] == pytest.approx([0.0])
    simulator.AdvanceTo(0.15)
    assert [m.sample_time_s for m in port.Eval(context).per_obstacle[0]] == pytest.approx([0.0, 0.05])


def test_every_delivered_measurement_arrives_latency_after_its_sample_time():
    seen, _, _ = _run(SensorSpec(rate_hz=30.0, latency_s=0.07), 1.0)
    for m in seen[0].values():
        assert m.arrival_time_s - m.sample_time_s == pytest.approx(0.07)
    assert max(seen[0]) <= 1.0 - 0.07 + 1e-9


def test_port_carries_only_the_recent_measurements_oldest_first():
    _, dut, context = _run(SensorSpec(rate_hz=20.0), 1.99)
    delivered = dut.GetOutputPort("measurements").Eval(context).per_obstacle[0]
    assert len(delivered) == RECENT_MEASUREMENTS
    times = [m.sample_time_s for m in delivered]
    assert times == sorted(times)
    assert times[-1] == pytest.approx(1.95)


def test_zero_noise_measures_the_exact_position():
    seen, _, _ = _run(SensorSpec(rate_hz=30.0), 0.5)
    assert len(seen[0]) > 0
    for m in seen[0].values():
        np.testing.assert_array_equal(m.position, POSITION)


def test_noise_has_the_specified_standard_deviation():
    seen, _, _ = _run(SensorSpec(rate_hz=50.0, noise_std_m=0.01), 8.0)
    errors = np.array([m.position - POSITION for m in seen[0].values()])
    assert len(errors) >= 400
    assert np.std(errors) == pytest.approx(0.01, rel=0.1)
    assert np.all(np.abs(np.mean(errors, axis=0)) < 0.002)  # unbiased


def test_dropout_drops_about_that_fraction_of_samples():
    seen, _, _ = _run(SensorSpec(rate_hz=50.0, dropout=0.3), 9.99)
    assert len(seen[0]) / 500 == pytest.approx(0.7, abs=0.06)


def test_no_dropout_drops_nothing():
    seen, _, _ = _run(SensorSpec(rate_hz=50.0, dropout=0.0), 9.99)
    assert len(seen[0]) == 500


def test_same_seed_gives_identical_measurements():
    spec = SensorSpec(rate_hz=30.0, noise_std_m=0.01, dropout=0.2)
    a, _, _ = _run(spec, 2.0, seed=5)
    b, _, _ = _run(spec, 2.0, seed=5)
    assert sorted(a[0]) == sorted(b[0])
    for t in a[0]:
        np.testing.assert_array_equal(a[0][t].position, b[0][t].position)


def test_different_seed_gives_different_measurements():
    spec = SensorSpec(rate_hz=30.0, noise_std_m=0.01)
    a, _, _ = _run(spec, 1.0, seed=5)
    b, _, _ = _run(spec, 1.0, seed=6)
    common = sorted(set(a[0]) & set(b[0]))
    assert len(common) > 10
    assert not any(np.array_equal(a[0][t].position, b[0][t].position) for t in common)


def test_different_seed_drops_different_samples():
    spec = SensorSpec(rate_hz=30.0, dropout=0.5)
    a, _, _ = _run(spec, 3.0, seed=5)
    b, _, _ = _run(spec, 3.0, seed=6)
    assert sorted(a[0]) != sorted(b[0])


def test_obstacles_get_independent_noise():
    seen, _, _ = _run(SensorSpec(rate_hz=30.0, noise_std_m=0.01), 1.0, obstacles=("a", "b"))
    assert sorted(seen[0]) == sorted(seen[1])
    assert not any(np.array_equal(seen[0][t].position, seen[1][t].position) for t in seen[0])
    assert all(m.obstacle == 1 for m in seen[1].values())


def test_absent_obstacle_yields_no_measurements():
    absent = PRESENT.copy()
    absent[6] = 0.0
    seen, _, _ = _run(SensorSpec(rate_hz=30.0), 2.0, state=absent)
    assert seen[0] == {}


def test_sensor_in_a_diagram_measures_its_source():
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(PRESENT))
    dut = builder.AddSystem(ObstacleSensor(["cyl"], SensorSpec(rate_hz=30.0, latency_s=0.05), seed=3))
    builder.Connect(source.get_output_port(), dut.GetInputPort("cyl.state"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.5)
    context = dut.GetMyContextFromRoot(simulator.get_context())
    delivered = dut.GetOutputPort("measurements").Eval(context).per_obstacle[0]
    assert len(delivered) == RECENT_MEASUREMENTS
    np.testing.assert_array_equal(delivered[-1].position, POSITION)
