import math

import numpy as np

from rmini_drake.scene.obstacle_motion import HarmonicMotion, WaypointMotion


def test_harmonic_motion_is_the_papers_oscillation_between_0_3_and_1_7_m():
    motion = HarmonicMotion([1.0, 0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, appear_time_s=5.0)
    xs = [motion.sample(t).position[0] for t in np.linspace(5.0, 5.0 + 1 / 0.6, 400)]
    assert min(xs) == np.float64(min(xs)) and abs(min(xs) - 0.3) < 1e-3 and abs(max(xs) - 1.7) < 1e-3
    # Period 1/0.6 s: the same place one period later.
    assert np.allclose(motion.sample(6.0).position, motion.sample(6.0 + 1 / 0.6).position)
    # Velocity is the derivative of position.
    h = 1e-6
    numeric = (motion.sample(7.0 + h).position - motion.sample(7.0 - h).position) / (2 * h)
    assert np.allclose(motion.sample(7.0).velocity, numeric, atol=1e-5)
    assert motion.max_speed() == 0.7 * 2 * math.pi * 0.6


def test_obstacle_is_absent_before_it_appears():
    motion = HarmonicMotion([1.0, 0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, appear_time_s=5.0)
    assert not motion.sample(4.99).present and motion.sample(5.0).present


def test_waypoint_motion_interpolates_and_loops():
    motion = WaypointMotion([[0, 0, 0], [1, 0, 0], [1, 1, 0]], [0, 1, 3], loop=True, appear_time_s=1.0)
    assert np.allclose(motion.sample(1.5).position, [0.5, 0, 0])
    assert np.allclose(motion.sample(3.0).position, [1, 0.5, 0])
    assert np.allclose(motion.sample(3.0).velocity, [0, 0.5, 0])
    assert np.allclose(motion.sample(1.5 + 3).position, motion.sample(1.5).position)  # looped
    stopping = WaypointMotion([[0, 0, 0], [1, 0, 0]], [0, 1], loop=False, appear_time_s=0.0)
    assert np.allclose(stopping.sample(5).position, [1, 0, 0]) and np.allclose(stopping.sample(5).velocity, 0)


# last_sudden_change: where a contact's warning is counted from

def test_a_harmonics_only_sudden_change_is_its_appearance():
    motion = HarmonicMotion([1.0, 0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, appear_time_s=5.0)
    assert motion.last_sudden_change(4.9) is None
    assert motion.last_sudden_change(5.0) == 5.0 and motion.last_sudden_change(60.0) == 5.0


def test_a_waypoint_tracks_sudden_changes_are_its_corners_stops_and_starts():
    # Appears at 1 s; a corner at 2 s, a stop at 3 s (pause), a start at 4 s, and a straight
    # waypoint at 4.5 s (same velocity on both sides: no change), the end (a stop) at 5 s.
    motion = WaypointMotion([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 0], [1, 1.5, 0], [1, 2, 0]],
                            [0, 1, 2, 3, 3.5, 4], loop=False, appear_time_s=1.0)
    assert motion.last_sudden_change(0.5) is None
    assert motion.last_sudden_change(1.7) == 1.0  # since it appeared
    assert motion.last_sudden_change(2.5) == 2.0
    assert motion.last_sudden_change(3.9) == 3.0
    assert motion.last_sudden_change(4.9) == 4.0  # the straight waypoint at 4.5 s is no change
    assert motion.last_sudden_change(9.0) == 5.0


def test_a_loops_wrap_is_a_sudden_change_in_every_cycle_after_the_first():
    motion = WaypointMotion([[0, 0, 0], [1, 0, 0], [1, 1, 0]], [0, 1, 3], loop=True, appear_time_s=1.0)
    assert motion.last_sudden_change(1.5) == 1.0  # appearance
    assert motion.last_sudden_change(3.5) == 2.0  # the corner at the second point
    assert motion.last_sudden_change(4.5) == 4.0  # back at the first point: it turns there
    assert motion.last_sudden_change(5.5) == 5.0
