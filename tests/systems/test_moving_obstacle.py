"""MovingObstacle on its own: a function of time, parked while absent."""

import numpy as np
import pytest
from pydrake.geometry import GeometryFrame, SceneGraph

from rmini_drake.scene import ABSENT_POSITION, HarmonicMotion, WaypointMotion
from rmini_drake.systems.moving_obstacle import MovingObstacle


def _dut(motion):
    scene_graph = SceneGraph()
    source = scene_graph.RegisterSource("test")
    frame = scene_graph.RegisterFrame(source, GeometryFrame("cylinder"))
    return MovingObstacle("cylinder", motion, frame), frame


@pytest.fixture
def harmonic():
    return HarmonicMotion([1.0, 0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, appear_time_s=5.0)


def test_it_declares_its_ports_and_no_inputs_or_state(harmonic):
    dut, _ = _dut(harmonic)
    assert dut.num_input_ports() == 0
    assert [dut.get_output_port(i).get_name() for i in range(dut.num_output_ports())] == ["geometry_pose", "state"]
    context = dut.CreateDefaultContext()
    assert context.num_total_states() == 0 and context.num_abstract_states() == 0


def test_state_says_absent_before_the_appear_time(harmonic):
    dut, _ = _dut(harmonic)
    context = dut.CreateDefaultContext()
    context.SetTime(4.0)
    assert dut.GetOutputPort("state").Eval(context)[6] == 0.0


def test_pose_is_parked_far_below_the_floor_while_absent(harmonic):
    dut, frame = _dut(harmonic)
    context = dut.CreateDefaultContext()
    context.SetTime(4.0)
    translation = dut.GetOutputPort("geometry_pose").Eval(context).value(frame).translation()
    assert np.allclose(translation, ABSENT_POSITION)


def test_state_follows_the_harmonic_motion_once_present(harmonic):
    dut, _ = _dut(harmonic)
    context = dut.CreateDefaultContext()
    context.SetTime(5.0 + 0.25 / 0.6)  # a quarter period after appearing: at the far end, at rest
    state = dut.GetOutputPort("state").Eval(context)
    assert state[6] == 1.0
    assert state[0] == pytest.approx(1.7)
    assert abs(state[3]) < 1e-9


def test_pose_and_state_agree(harmonic):
    dut, frame = _dut(harmonic)
    context = dut.CreateDefaultContext()
    context.SetTime(6.3)
    state = dut.GetOutputPort("state").Eval(context)
    translation = dut.GetOutputPort("geometry_pose").Eval(context).value(frame).translation()
    assert np.allclose(translation, state[:3])


def test_waypoint_velocity_is_the_segment_velocity():
    motion = WaypointMotion([[1.0, 0, 0.5], [1.0, 1.0, 0.5]], [0.0, 2.0], loop=False, appear_time_s=0.0)
    dut, _ = _dut(motion)
    context = dut.CreateDefaultContext()
    context.SetTime(1.0)
    assert np.allclose(dut.GetOutputPort("state").Eval(context)[3:6], [0.0, 0.5, 0.0])
