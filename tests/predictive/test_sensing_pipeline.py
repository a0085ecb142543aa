"""MovingObstacle -> ObstacleSensor -> ObstacleEstimator in one small diagram."""

import numpy as np
import pytest
from pydrake.geometry import GeometryFrame, SceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from rmini_drake.predictive.estimator import EstimatorSpec, ObstacleEstimator
from rmini_drake.predictive.sensor import ObstacleSensor, SensorSpec
from rmini_drake.scene.obstacle_motion import HarmonicMotion
from rmini_drake.systems.moving_obstacle import MovingObstacle

MOTION = HarmonicMotion([1.0, 0.0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, appear_time_s=1.0)


def _pipeline(spec, estimator_period_s):
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    frame = scene_graph.RegisterFrame(scene_graph.RegisterSource("test"), GeometryFrame("cyl"))
    obstacle = builder.AddSystem(MovingObstacle("cyl", MOTION, frame))
    sensor = builder.AddSystem(ObstacleSensor(["cyl"], spec, seed=2))
    dut = builder.AddSystem(ObstacleEstimator(1, EstimatorSpec(noise_std_m=spec.noise_std_m),
                                              period_s=estimator_period_s))
    builder.Connect(obstacle.GetOutputPort("state"), sensor.GetInputPort("cyl.state"))
    builder.Connect(sensor.GetOutputPort("measurements"), dut.GetInputPort("measurements"))
    simulator = Simulator(builder.Build())
    return simulator, dut


def _prediction(simulator, dut):
    return dut.GetOutputPort("prediction").Eval(dut.GetMyContextFromRoot(simulator.get_context())).obstacles[0]


def test_nothing_is_predicted_before_the_obstacle_appears():
    simulator, dut = _pipeline(SensorSpec(rate_hz=30.0), 0.1)
    simulator.AdvanceTo(0.95)
    assert not _prediction(simulator, dut).present


def test_obstacle_is_predicted_soon_after_it_appears():
    simulator, dut = _pipeline(SensorSpec(rate_hz=30.0, latency_s=0.05), 0.1)
    simulator.AdvanceTo(1.25)
    prediction = _prediction(simulator, dut)
    assert prediction.present
    assert prediction.made_at_s >= 1.0


def test_estimator_polling_at_a_third_of_the_sensor_rate_misses_no_measurement():
    simulator, dut = _pipeline(SensorSpec(rate_hz=30.0, latency_s=0.05), 0.1)
    simulator.AdvanceTo(4.0)
    history = dut.tracks(dut.GetMyContextFromRoot(simulator.get_context()))[0].history_t
    assert history[0] == pytest.approx(1.0)
    np.testing.assert_allclose(np.diff(history), 1 / 30.0, atol=1e-9)


def test_noisy_late_lossy_sensor_still_teaches_the_period():
    simulator, dut = _pipeline(SensorSpec(rate_hz=30.0, noise_std_m=0.005, latency_s=0.05, dropout=0.1), 0.1)
    simulator.AdvanceTo(13.0)
    prediction = _prediction(simulator, dut)
    assert prediction.periodic is not None
    assert prediction.periodic.period_s == pytest.approx(1 / 0.6, rel=0.01)


def test_prediction_is_made_at_a_sample_the_latency_ago_at_least():
    simulator, dut = _pipeline(SensorSpec(rate_hz=30.0, latency_s=0.2), 0.1)
    simulator.AdvanceTo(3.0)
    assert _prediction(simulator, dut).made_at_s <= 3.0 - 0.2 + 1e-9
