"""PredictionGhosts on its own (dut): a translucent ghost per obstacle, shown where the prediction puts it."""

import msgpack
import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from rmini_drake.predictive.ghosts import PredictionGhosts
from rmini_drake.predictive.prediction import ObstaclePrediction, ScenePrediction
from rmini_drake.scene import MovingObstacleDef, ShapeSpec
from rmini_drake.scene.obstacle_motion import HarmonicMotion

MESHCAT = Meshcat()


def _dut():
    motion = HarmonicMotion([1, 0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, 0.0)
    obstacle = MovingObstacleDef("cylinder", ShapeSpec("cylinder", (0.1, 1.0)), motion, 0.0)
    return PredictionGhosts(MESHCAT, [obstacle], period_s=0.05, recording=False)


def test_ports_are_named():
    dut = _dut()
    assert dut.num_input_ports() == 1 and dut.get_input_port(0).get_name() == "obstacle_prediction"
    assert dut.num_output_ports() == 0


def _drawn(path):
    matrix = msgpack.unpackb(MESHCAT._GetPackedTransform(path))["matrix"]
    visible = msgpack.unpackb(MESHCAT._GetPackedProperty(path, "visible"))["value"]
    return np.array(matrix[12:15]), visible


def test_a_ghost_is_drawn_at_the_predicted_centre():
    dut = _dut()
    context = dut.CreateDefaultContext()
    centre = np.array([0.8, 0.1, 0.5])
    prediction = ScenePrediction((ObstaclePrediction(0, True, 0.0, centre, np.zeros(3), 0.0, 0.0, 0.2, 0.2, 0.0,
                                                     3.0),))
    dut.get_input_port(0).FixValue(context, prediction)
    Simulator(dut, context).Initialize()  # its periodic publish runs at t = 0
    position, visible = _drawn("/predicted/cylinder")
    np.testing.assert_allclose(position, centre)
    assert visible is True


def test_an_obstacle_not_seen_yet_has_a_hidden_ghost():
    dut = _dut()
    context = dut.CreateDefaultContext()
    dut.get_input_port(0).FixValue(context, ScenePrediction.nothing_seen(1))
    Simulator(dut, context).Initialize()  # its periodic publish runs at t = 0
    assert _drawn("/predicted/cylinder")[1] is False
