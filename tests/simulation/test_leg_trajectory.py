import numpy as np
import pytest

from rmini_drake.planning.leg_trajectory import JointCommandTrajectory, TimedSegment, time_leg
from rmini_drake.planning.world import CollisionSettings, PlanningWorld


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(settings=CollisionSettings(margin=0.02, parallelism=False))


def test_leg_respects_scaled_velocity_and_acceleration_limits(world, kinematics, description):
    waypoints = np.array([[0.5, 1.9, 2.9, 1.3, 3.6, -1.3], [0.0, 2.2, 2.5, 1.0, 3.2, -1.0],
                          [-0.5, 2.0, 2.8, 1.6, 2.6, -1.7]])
    scale = 0.5
    vmax, amax = description.velocity_limits * scale, description.acceleration_limits * scale
    timing = time_leg(waypoints, 2.0, plant=kinematics.plant, velocity_limit=vmax, acceleration_limit=amax, world=world)
    command = JointCommandTrajectory(timing.trajectory)
    assert command.start_time == pytest.approx(2.0) and command.end_time == pytest.approx(2.0 + timing.duration_s)
    ts = np.linspace(command.start_time, command.end_time, 3000)
    velocities = np.array([command.velocity(t) for t in ts])
    assert np.all(np.abs(velocities) <= vmax * 1.005)
    assert np.all(np.abs(_accelerations(timing)) <= amax)  # never over the model's (scaled) limit
    # Starts and ends at rest on the first and last waypoints: legs join without jumps.
    assert np.allclose(command.value(command.start_time), waypoints[0], atol=1e-9)
    assert np.allclose(command.value(command.end_time), waypoints[-1], atol=1e-6)
    assert np.allclose(command.velocity(command.start_time), 0, atol=1e-6)
    assert np.allclose(command.value(command.end_time + 10), waypoints[-1], atol=1e-6)


def _accelerations(timing, samples_per_segment=4000):
    """The timed leg's joint accelerations, sampled densely (Toppra's grid has 200 points)."""
    out = []
    for segment in timing.trajectory:
        if segment.trajectory is None:
            continue
        for tau in np.linspace(0.0, segment.t1 - segment.t0, samples_per_segment):
            out.append(segment.trajectory.EvalDerivative(tau, 2).ravel())
    return np.array(out)


@pytest.mark.parametrize("scale", [1.0, 0.5, 0.1])
def test_sampled_accelerations_of_timed_legs_never_exceed_the_models_limits(world, kinematics, description, scale):
    waypoints = np.array([[0.5, 1.9, 2.9, 1.3, 3.6, -1.3], [0.0, 2.2, 2.5, 1.0, 3.2, -1.0],
                          [-0.5, 2.0, 2.8, 1.6, 2.6, -1.7], [0.3, 1.5, 2.4, 1.2, 3.0, -0.9]])
    amax = description.acceleration_limits * scale
    timing = time_leg(waypoints, 0.0, plant=kinematics.plant, velocity_limit=description.velocity_limits * scale,
                      acceleration_limit=amax, world=world)
    assert np.max(np.abs(_accelerations(timing)) / amax) <= 1.0


def test_slower_speed_scaling_gives_a_longer_leg(world, kinematics, description):
    waypoints = np.array([[0.5, 1.9, 2.9, 1.3, 3.6, -1.3], [-0.5, 2.0, 2.8, 1.6, 2.6, -1.7]])
    def timed(scale):
        return time_leg(waypoints, 0.0, plant=kinematics.plant, velocity_limit=description.velocity_limits * scale,
                        acceleration_limit=description.acceleration_limits * scale, world=world)
    fast, slow = timed(0.5), timed(0.1)
    assert slow.duration_s > 4 * fast.duration_s


def test_hold_then_leg_command_holds_until_the_leg_starts():
    q0, q1 = np.zeros(6), np.ones(6)
    command = JointCommandTrajectory([TimedSegment(0.0, 1.0, None, q0)])
    assert np.allclose(command.value(0.5), q0) and np.allclose(command.velocity(0.5), 0)
    assert np.allclose(JointCommandTrajectory.hold(q1, 3.0).value(100.0), q1)
