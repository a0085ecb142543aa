"""ObstaclePrediction / ScenePrediction: centres and radii over time, capping and the worst case."""

import numpy as np
import pytest

from rmini_drake.predictive.prediction import MAX_RADIUS_M, ObstaclePrediction, PeriodicModel, ScenePrediction

POSITION = np.array([1.0, 0.0, 0.5])
VELOCITY = np.array([-0.2, 0.1, 0.0])


def _prediction(**changes):
    fields = dict(obstacle=0, present=True, made_at_s=2.0, position=POSITION, velocity=VELOCITY,
                  position_std_m=0.002, velocity_std_mps=0.01, speed_bound_mps=0.3, accel_bound_mps2=0.5,
                  base_radius_m=0.006, confidence=3.0)
    fields.update(changes)
    return ObstaclePrediction(**fields)


def _periodic(period_s=2.0, mismatch_m=0.004):
    times = np.arange(0.0, 8.0 + 1e-9, 0.05)
    positions = np.stack([1.0 + 0.5 * np.sin(2 * np.pi * times / period_s), np.zeros_like(times),
                          np.full_like(times, 0.5)], axis=1)
    return PeriodicModel(period_s, times, positions, mismatch_m)


def test_centre_moves_with_the_velocity_from_the_time_it_was_made():
    centres, _ = _prediction().centres_and_radii([2.0, 3.0])
    np.testing.assert_allclose(centres[0], POSITION)
    np.testing.assert_allclose(centres[1], POSITION + VELOCITY)


def test_centre_before_the_time_it_was_made_is_the_position():
    centres, _ = _prediction().centres_and_radii(1.0)
    np.testing.assert_allclose(centres[0], POSITION)


def test_radius_at_zero_lead_is_the_base_radius():
    assert _prediction().centres_and_radii(2.0)[1][0] == pytest.approx(0.006)


def test_radius_grows_with_lead_time():
    _, radii = _prediction().centres_and_radii(2.0 + np.array([0.0, 0.1, 0.5, 1.0, 3.0]))
    assert np.all(np.diff(radii) > 0)


def test_radius_is_capped_at_the_maximum():
    assert _prediction().centres_and_radii(1000.0)[1][0] == MAX_RADIUS_M


def test_unknown_velocity_spreads_no_faster_than_the_fastest_obstacle():
    # A velocity std of 100 m/s is not believed: no obstacle moves faster than max_speed_mps.
    _, radii = _prediction(velocity=np.zeros(3), velocity_std_mps=100.0, accel_bound_mps2=0.0).centres_and_radii(
        [2.0, 2.5])
    assert radii[1] - radii[0] == pytest.approx(0.5 * 3.0)


def test_not_seen_has_no_occupancy():
    _, radii = ScenePrediction.nothing_seen(2).obstacles[1].centres_and_radii([0.0, 5.0])
    assert np.all(radii == -np.inf)


def test_capped_radii_stop_growing_at_the_cap():
    capped = ScenePrediction((_prediction(accel_bound_mps2=0.05),)).capped(0.5)
    _, radii = capped.at(2.0 + np.array([0.5, 1.0, 4.0]))
    assert radii[0, 0] == pytest.approx(radii[1, 0])
    assert radii[0, 0] == pytest.approx(radii[2, 0])


def test_capped_keeps_the_centres():
    scene = ScenePrediction((_prediction(),))
    np.testing.assert_allclose(scene.capped(0.5).at([5.0])[0][0][0], scene.at([5.0])[0][0][0])


def test_capped_radii_below_the_cap_are_unchanged():
    scene = ScenePrediction((_prediction(),))
    assert scene.capped(1.0).at([2.4])[1][0, 0] == pytest.approx(scene.at([2.4])[1][0, 0])


def test_tight_periodic_model_replaces_the_constant_velocity_centre():
    prediction = _prediction(made_at_s=8.0, periodic=_periodic())
    centres, radii = prediction.centres_and_radii([8.5, 9.0])
    # One period back: 1 + 0.5 sin(2 pi t / 2) at t = 6.5 and 7.0.
    np.testing.assert_allclose(centres[:, 0], [1.5, 1.0], atol=1e-9)
    np.testing.assert_allclose(radii, 3.0 * 0.004)


def test_periodic_radius_grows_with_each_further_period():
    prediction = _prediction(made_at_s=8.0, periodic=_periodic(), velocity_std_mps=10.0, speed_bound_mps=3.0)
    _, radii = prediction.centres_and_radii([9.0, 11.0, 13.0])
    assert radii[0] < radii[1] < radii[2]


def test_loose_periodic_model_is_not_used_at_short_lead():
    prediction = _prediction(made_at_s=8.0, periodic=_periodic(mismatch_m=0.1))
    centres, radii = prediction.centres_and_radii(8.0)
    np.testing.assert_allclose(centres[0], POSITION)
    assert radii[0] == pytest.approx(0.006)


def test_scene_at_gives_one_centre_per_obstacle_and_none_for_unseen():
    scene = ScenePrediction((_prediction(), ScenePrediction.nothing_seen(2).obstacles[1]))
    centres, radii = scene.at([2.0, 3.0, 4.0])
    assert radii.shape == (3, 2)
    assert len(centres) == 3
    assert centres[1][1] is None
    np.testing.assert_allclose(centres[1][0], POSITION + VELOCITY)


def test_an_erratic_motion_is_bounded_by_its_reach_not_extrapolated():
    # Jumps of 1 m/s: the line's bound grows by 1 m/s, faster than the 0.3 m/s speed bound lets
    # it go anywhere: the ball round where it is (3 sigma + speed bound x lead) is the tighter.
    erratic = _prediction(jump_bound_mps=1.0)
    centres, radii = erratic.centres_and_radii([3.0])
    np.testing.assert_allclose(centres[0], POSITION)
    assert radii[0] == pytest.approx(0.006 + 0.3 * 1.0)


def test_a_velocity_jump_widens_the_line_linearly():
    # A corner can change the velocity now: after 0.1 s the jump's 2 cm beats 0.5 a tau^2.
    _, smooth = _prediction().centres_and_radii([2.1])
    _, cornering = _prediction(jump_bound_mps=0.2).centres_and_radii([2.1])
    assert cornering[0] - smooth[0] == pytest.approx(0.2 * 0.1 - 0.5 * 0.5 * 0.1 ** 2)
