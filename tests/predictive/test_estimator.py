"""TrackEstimator, fit_period and the ObstacleEstimator system: what is learnt from measurements alone."""

import dataclasses

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator

from rmini_drake.predictive import estimator as estimator_module
from rmini_drake.predictive.estimator import EstimatorSpec, ObstacleEstimator, Track, TrackEstimator, fit_period
from rmini_drake.predictive.measurements import MeasurementSet, ObstacleMeasurement
from rmini_drake.predictive.prediction import ScenePrediction, cubic_on_grid
from rmini_drake.scene.obstacle_motion import HarmonicMotion, ObstacleSample, WaypointMotion

RATE_HZ = 30.0
NOISE_M = 0.005
HARMONIC = HarmonicMotion([1.0, 0.0, 0.5], [1, 0, 0], 0.7, 0.6, 0.0, appear_time_s=0.0)
LOOP = WaypointMotion([[0.55, 0.6, 0.75], [0.55, -0.6, 0.75], [0.55, 0.6, 0.75]], [0.0, 3.0, 6.0], True, 0.0)


class ConstantVelocity:
    def __init__(self, start, velocity, start_time_s=0.0):
        self.start, self.velocity = np.asarray(start, dtype=float), np.asarray(velocity, dtype=float)
        self.start_time = start_time_s

    def sample(self, t):
        return ObstacleSample(True, self.start + self.velocity * (t - self.start_time), self.velocity)


def _times(t0, t1):
    return np.arange(int(round(t0 * RATE_HZ)), int(round(t1 * RATE_HZ)) + 1) / RATE_HZ


def _measure(motion, times, noise=NOISE_M, seed=0):
    rng = np.random.default_rng(seed)
    return np.array([motion.sample(t).position + (rng.normal(0.0, noise, 3) if noise > 0 else 0.0) for t in times])


def _feed(estimator, motion, t0, t1, *, track=None, noise=NOISE_M, seed=0):
    track = Track() if track is None else track
    times = _times(t0, t1)
    for t, z in zip(times, _measure(motion, times, noise, seed)):
        track = estimator.ingest(track, t, z)
    return track


def _error_and_radius(prediction, motion, t):
    centres, radii = prediction.centres_and_radii(t)
    return float(np.linalg.norm(centres[0] - motion.sample(t).position)), float(radii[0])


@pytest.fixture(scope="module")
def estimator():
    return TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))


@pytest.fixture(scope="module")
def harmonic_track(estimator):
    return _feed(estimator, HARMONIC, 0.0, 20.0)


@pytest.fixture(scope="module")
def loop_track(estimator):
    return _feed(estimator, LOOP, 0.0, 19.0)  # 1 s ahead lies mid-leg (see the corner test below)


# fit_period (pure)

def test_fit_period_finds_the_period_of_a_noisy_harmonic():
    times = _times(0.0, 20.0)
    model = fit_period(times, _measure(HARMONIC, times), NOISE_M)
    assert model is not None
    assert model.period_s == pytest.approx(1 / 0.6, rel=0.01)


def test_fit_period_finds_the_fundamental_period_not_a_multiple():
    times = _times(0.0, 20.0)
    model = fit_period(times, _measure(HARMONIC, times), NOISE_M)
    assert model.period_s < 1.5 / 0.6


def test_fit_period_finds_the_period_of_a_looping_waypoint_track():
    times = _times(0.0, 20.0)
    model = fit_period(times, _measure(LOOP, times), NOISE_M)
    assert model is not None
    assert model.period_s == pytest.approx(6.0, rel=0.01)


def test_fit_period_finds_none_for_constant_velocity():
    times = _times(0.0, 20.0)
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.03, 0.0])
    assert fit_period(times, _measure(motion, times), NOISE_M) is None


def test_fit_period_finds_none_for_a_still_obstacle():
    times = _times(0.0, 10.0)
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.0, 0.0, 0.0])
    assert fit_period(times, _measure(motion, times), NOISE_M) is None


def test_fit_period_needs_enough_history():
    times = _times(0.0, 1.5)
    assert fit_period(times, _measure(HARMONIC, times), NOISE_M) is None


def test_fit_period_mismatch_is_of_the_order_of_the_noise():
    times = _times(0.0, 20.0)
    model = fit_period(times, _measure(HARMONIC, times), NOISE_M)
    assert 0.0 < model.mismatch_m < 2 * np.sqrt(3) * NOISE_M


def test_fit_period_averages_the_whole_periods_it_holds():
    # 20 s of a 1.67 s swing: the replayed period is the mean of several, so its error
    # against the true motion is well below one smoothed copy's (~5 mm for 5 mm noise).
    times = _times(0.0, 20.0)
    model = fit_period(times, _measure(HARMONIC, times), NOISE_M)
    assert model.copies >= 5
    window = model.times[-int(1.0 / 0.6 / 0.05):]
    replayed, _ = model.centres(window + model.period_s)
    truth = np.array([HARMONIC.sample(t).position for t in window + model.period_s])
    assert np.sqrt(np.mean(np.sum((replayed - truth) ** 2, axis=1))) < 0.5 * np.sqrt(3) * NOISE_M
    assert model.period_s == pytest.approx(1 / 0.6, rel=1e-3)  # refined over all the copies


def test_cubic_replay_follows_a_fast_swing_between_grid_samples():
    grid = np.arange(0.0, 4.0, 0.05)
    positions = np.array([HARMONIC.sample(t).position for t in grid])
    times = np.linspace(0.5, 3.0, 200)
    truth = np.array([HARMONIC.sample(t).position for t in times])
    error = np.max(np.linalg.norm(cubic_on_grid(grid, positions, times) - truth, axis=1))
    linear = np.stack([np.interp(times, grid, positions[:, k]) for k in range(3)], axis=1)
    assert error < 0.001 < np.max(np.linalg.norm(linear - truth, axis=1))


TRIANGLE = WaypointMotion([[0.5, 0.5, 0.5], [0.8, -0.3, 0.5], [0.3, -0.2, 0.8], [0.5, 0.5, 0.5]],
                          [0.0, 1.2, 2.0, 3.1], True, 0.0)


@pytest.mark.parametrize("motion, seconds", [(HARMONIC, 30.0), (LOOP, 40.0), (TRIANGLE, 40.0)],
                         ids=["harmonic", "loop", "sharp-cornered loop"])
def test_periodic_prediction_covers_the_true_motion(estimator, motion, seconds):
    # Predictions made every 0.5 s over the second half of the run, 0 to 1.5 s ahead: the
    # true position lies within the radius, sharp corners included (the averaged template
    # is not smoothed, and the constant-velocity bound, which a corner outruns, is not
    # preferred to it for a marginal gain).
    track, ratios = Track(), []
    times = _times(0.0, seconds)
    for i, (t, z) in enumerate(zip(times, _measure(motion, times, seed=3))):
        track = estimator.ingest(track, t, z)
        if t > seconds / 2 and i % 15 == 0:
            prediction = estimator.predict(0, track)
            assert prediction.periodic is not None
            lead = t + np.linspace(0.0, 1.5, 16)
            centres, radii = prediction.centres_and_radii(lead)
            truth = np.array([motion.sample(x).position for x in lead])
            ratios += list(np.linalg.norm(centres - truth, axis=1) / radii)
    assert max(ratios) <= 1.0


# TrackEstimator: periodic motions

def test_harmonic_motion_gets_a_periodic_model(estimator, harmonic_track):
    prediction = estimator.predict(0, harmonic_track)
    assert prediction.periodic is not None
    assert prediction.periodic.period_s == pytest.approx(1 / 0.6, rel=0.01)


def test_harmonic_prediction_one_second_ahead_is_within_its_radius(estimator, harmonic_track):
    prediction = estimator.predict(0, harmonic_track)
    error, radius = _error_and_radius(prediction, HARMONIC, harmonic_track.t + 1.0)
    assert error <= radius
    assert error < 0.03


def test_harmonic_prediction_is_tighter_than_the_constant_velocity_one(estimator, harmonic_track):
    # The obstacle moves at up to 2.6 m/s: a second ahead, only the periodic model is useful.
    radius = _error_and_radius(estimator.predict(0, harmonic_track), HARMONIC, harmonic_track.t + 1.0)[1]
    assert radius < 0.03


def test_looping_waypoint_motion_gets_a_periodic_model(estimator, loop_track):
    prediction = estimator.predict(0, loop_track)
    assert prediction.periodic is not None
    assert prediction.periodic.period_s == pytest.approx(6.0, rel=0.01)


def test_looping_waypoint_prediction_one_second_ahead_is_within_its_radius(estimator, loop_track):
    prediction = estimator.predict(0, loop_track)
    error, radius = _error_and_radius(prediction, LOOP, loop_track.t + 1.0)
    assert error <= radius
    assert error < 0.03


def test_noiseless_looping_waypoint_prediction_at_a_turn_is_within_its_radius():
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=0.0))
    track = _feed(estimator, LOOP, 0.0, 17.5, noise=0.0)
    prediction = estimator.predict(0, track)
    assert prediction.periodic is not None
    error, radius = _error_and_radius(prediction, LOOP, 18.0)  # the track turns at 18 s
    assert error <= radius


def test_periodic_model_can_be_switched_off():
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M, periodic=False))
    track = _feed(estimator, HARMONIC, 0.0, 10.0)
    assert estimator.predict(0, track).periodic is None


# TrackEstimator: motions that do not repeat

def test_constant_velocity_gets_no_periodic_model(estimator):
    track = _feed(estimator, ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.03, 0.0]), 0.0, 10.0)
    assert estimator.predict(0, track).periodic is None


def test_noiseless_constant_velocity_prediction_is_exact():
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=0.0))
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.03, 0.0])
    track = _feed(estimator, motion, 0.0, 5.0, noise=0.0)
    error, _ = _error_and_radius(estimator.predict(0, track), motion, track.t + 1.0)
    assert error < 1e-3


def test_noiseless_constant_velocity_learns_the_velocity():
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=0.0))
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.03, 0.0])
    track = _feed(estimator, motion, 0.0, 5.0, noise=0.0)
    np.testing.assert_allclose(estimator.predict(0, track).velocity, [0.05, 0.03, 0.0], atol=1e-3)


def test_noisy_constant_velocity_prediction_is_within_its_radius(estimator):
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.03, 0.0])
    track = _feed(estimator, motion, 0.0, 10.0)
    prediction = estimator.predict(0, track)
    for lead in (0.0, 0.5, 1.0, 2.0):
        error, radius = _error_and_radius(prediction, motion, track.t + lead)
        assert error <= radius


def test_radius_grows_with_lead_time(estimator):
    track = _feed(estimator, ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.03, 0.0]), 0.0, 10.0)
    _, radii = estimator.predict(0, track).centres_and_radii(track.t + np.array([0.0, 0.2, 0.5, 1.0, 2.0]))
    assert np.all(np.diff(radii) > 0)


def test_periodic_radius_does_not_shrink_with_lead_time(estimator, harmonic_track):
    prediction = estimator.predict(0, harmonic_track)
    _, radii = prediction.centres_and_radii(harmonic_track.t + np.linspace(0.0, 6.0, 61))
    assert np.all(np.diff(radii) >= -1e-12)
    assert radii[-1] > radii[0]


def test_no_measurement_no_prediction(estimator):
    prediction = estimator.predict(0, Track())
    assert not prediction.present
    assert prediction.centres_and_radii(1.0)[1][0] == -np.inf


def test_prediction_starts_from_the_newest_sample_time(estimator, harmonic_track):
    assert estimator.predict(0, harmonic_track).made_at_s == pytest.approx(20.0)


def test_fast_motion_raises_the_learnt_speed_bound(estimator, harmonic_track):
    slow = _feed(estimator, ConstantVelocity([0.5, -0.5, 0.5], [0.05, 0.0, 0.0]), 0.0, 3.0)
    assert estimator.predict(0, slow).speed_bound_mps < 0.5  # 0.05 m/s plus what 5 mm noise looks like
    assert estimator.predict(0, harmonic_track).speed_bound_mps > 0.7 * 2 * np.pi * 0.6


class StopsAt:
    """Moves at `velocity` from `start` until `stop_s`, then stands still."""

    def __init__(self, start, velocity, stop_s):
        self.moving, self.stop_s = ConstantVelocity(start, velocity), stop_s

    def sample(self, t):
        sample = self.moving.sample(min(t, self.stop_s))
        return ObstacleSample(True, sample.position, sample.velocity * (t < self.stop_s))


def test_learnt_bounds_forget_a_fast_past():
    # Fast (0.8 m/s) for 2 s, then still: the bounds widen, and 10 s (BOUND_WINDOW_S) later
    # they are back at their floors, so a parked obstacle is no longer predicted to rush off.
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))
    motion = StopsAt([1.4, 0.0, 0.5], [-0.4, 0.0, 0.0], 2.0)
    soon = _feed(estimator, motion, 0.0, 4.0)
    later = _feed(estimator, motion, 4.0 + 1.0 / RATE_HZ, 16.0, track=soon, seed=1)
    assert estimator.predict(0, soon).speed_bound_mps > 0.45
    assert estimator.predict(0, later).speed_bound_mps == pytest.approx(EstimatorSpec().min_speed_bound_mps)
    assert estimator.predict(0, later).accel_bound_mps2 == pytest.approx(EstimatorSpec().min_accel_bound_mps2)
    _, radius_soon = _error_and_radius(estimator.predict(0, soon), motion, soon.t + 1.0)
    error, radius_later = _error_and_radius(estimator.predict(0, later), motion, later.t + 1.0)
    assert error <= radius_later < 0.6 * radius_soon


SLOW_SHUTTLE = WaypointMotion([[0.55, 0.6, 0.75], [0.55, -0.6, 0.75], [0.55, 0.6, 0.75]], [0.0, 7.0, 14.0], True, 0.0)


def test_an_instant_reversal_raises_the_learnt_jump_bound(estimator):
    # 0.17 m/s one way, then the other at a corner (7 s): a velocity jump of 0.34 m/s.
    before = _feed(estimator, SLOW_SHUTTLE, 0.0, 6.5)
    after = _feed(estimator, SLOW_SHUTTLE, 0.0, 8.5)
    assert estimator.predict(0, before).jump_bound_mps < 0.15  # noise only
    assert estimator.predict(0, after).jump_bound_mps > 0.34


@pytest.mark.parametrize("seed", [0, 1])
def test_predictions_across_a_corner_before_any_period_is_known_cover_the_motion(estimator, seed):
    # The second corner (14 s) is met by the constant-velocity bound alone (no period is
    # known before two have passed); the first corner taught it the jump. Before the jump
    # bound, 2.5 % of these missed by up to 1.7 x the radius.
    track = _feed(estimator, SLOW_SHUTTLE, 0.0, 12.0, seed=seed)
    times = _times(12.0, 15.0)
    worst = 0.0
    for t, z in zip(times[1:], _measure(SLOW_SHUTTLE, times[1:], seed=seed + 10)):
        track = estimator.ingest(track, t, z)
        assert track.periodic is None
        prediction = estimator.predict(0, track)
        for lead in (0.1, 0.5, 1.0, 1.5):
            error, radius = _error_and_radius(prediction, SLOW_SHUTTLE, t + lead)
            worst = max(worst, error / radius)
    assert worst <= 1.0


def test_a_still_obstacle_is_predicted_by_the_smooth_filter():
    # 5 mm noise at 30 Hz: the manoeuvre filter's velocity is ~14 cm/s uncertain, the smooth one ~4 cm/s.
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))
    track = _feed(estimator, ConstantVelocity([0.6, 0.0, 0.5], [0.0, 0.0, 0.0]), 0.0, 12.0)
    prediction = estimator.predict(0, track)
    manoeuvre_velocity_std = float(np.sqrt(np.max(np.diag(track.P)[3:])))
    assert prediction.velocity_std_mps < 0.5 * manoeuvre_velocity_std
    _, radius = prediction.centres_and_radii(track.t + 1.0)
    assert radius[0] < 0.3


def test_a_sudden_start_switches_to_the_manoeuvre_filter_and_is_followed():
    # Still for 6 s, then off at 1 m/s: within 0.3 s the smooth filter's innovations give it
    # away, and 0.5 s after the start the prediction 0.3 s ahead holds the true position.
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))

    class StartsAt:
        def sample(self, t):
            return ObstacleSample(True, np.array([1.2 - max(0.0, t - 6.0), 0.0, 0.5]), np.zeros(3))
    motion = StartsAt()
    still = _feed(estimator, motion, 0.0, 6.0)
    assert still.smooth_consistent > 100
    started = _feed(estimator, motion, 6.0 + 1.0 / RATE_HZ, 6.3, track=still, seed=2)
    assert started.smooth_consistent < 10  # re-seeded: the manoeuvre filter predicts now
    followed = _feed(estimator, motion, 6.3 + 1.0 / RATE_HZ, 6.5, track=started, seed=3)
    error, radius = _error_and_radius(estimator.predict(0, followed), motion, followed.t + 0.3)
    assert error <= radius


# Only the sensor is knowledge

def test_a_change_after_the_last_measurement_is_not_foreseen(estimator, harmonic_track):
    # B equals A up to t0 = 20 s, then stops where it is; the prediction follows A.
    t0 = harmonic_track.t
    stopped = ConstantVelocity(HARMONIC.sample(t0).position, [0.0, 0.0, 0.0])
    prediction = estimator.predict(0, harmonic_track)
    centre = prediction.centres_and_radii(t0 + 1.0)[0][0]
    assert np.linalg.norm(centre - HARMONIC.sample(t0 + 1.0).position) < 0.03
    assert np.linalg.norm(centre - stopped.sample(t0 + 1.0).position) > 0.3  # B is 0.41 m from A there


def test_a_slow_swing_keeps_its_periodic_model_through_its_turning_points(estimator):
    # The paper's cylinder at 0.06 Hz: near each end it barely moves for seconds, so a refit
    # there finds no period; the model it had must stay (it predicts the turn well).
    slow = HarmonicMotion([1.0, 0.0, 0.5], [1, 0, 0], 0.7, 0.06, 0.0, appear_time_s=0.0)
    track = _feed(estimator, slow, 0.0, 40.0)
    assert track.periodic is not None
    times = _times(40.0 + 1.0 / RATE_HZ, 60.0)  # a turning point at 45.8 s (near end) and 54.2 s
    lost = []
    for t, z in zip(times, _measure(slow, times, seed=1)):
        track = estimator.ingest(track, t, z)
        if track.periodic is None:
            lost.append(t)
    assert lost == []


def test_periodic_model_is_discarded_after_the_motion_changes(estimator, harmonic_track):
    t0 = harmonic_track.t
    elsewhere = ConstantVelocity([1.0, 0.6, 0.5], [0.0, 0.0, 0.0])
    track = _feed(estimator, elsewhere, t0 + 1 / RATE_HZ, t0 + 0.2, track=harmonic_track, seed=1)
    assert estimator.predict(0, track).periodic is None


def test_one_unforeseen_measurement_keeps_the_periodic_model(estimator, harmonic_track):
    t = harmonic_track.t + 1 / RATE_HZ
    track = estimator.ingest(harmonic_track, t, np.array([1.0, 0.6, 0.5]))
    assert track.periodic is not None
    assert track.periodic_misses == 1


def test_after_a_change_the_prediction_follows_the_new_motion(estimator, harmonic_track):
    t0 = harmonic_track.t
    elsewhere = ConstantVelocity([1.0, 0.6, 0.5], [0.0, 0.0, 0.0])
    track = _feed(estimator, elsewhere, t0 + 1 / RATE_HZ, t0 + 1.0, track=harmonic_track, seed=1)
    error, radius = _error_and_radius(estimator.predict(0, track), elsewhere, track.t + 0.5)
    assert error <= radius


# ObstacleEstimator (the system)

def _measurement_set(motion, times, noise=0.0):
    positions = _measure(motion, times, noise)
    return MeasurementSet((tuple(ObstacleMeasurement(0, t, t, z) for t, z in zip(times, positions)),))


def _estimator_system(measurements, until_s, period_s=0.1):
    dut = ObstacleEstimator(1, EstimatorSpec(noise_std_m=0.0), period_s=period_s)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("measurements").FixValue(context, AbstractValue.Make(measurements))
    Simulator(dut, context).AdvanceTo(until_s)
    return dut, context


def test_estimator_system_predicts_nothing_before_any_measurement():
    dut, context = _estimator_system(MeasurementSet.empty(1), 0.35)
    prediction = dut.GetOutputPort("prediction").Eval(context)
    assert isinstance(prediction, ScenePrediction)
    assert not prediction.obstacles[0].present


def test_estimator_system_predicts_from_its_input_measurements():
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.1, 0.0, 0.0])
    times = _times(0.0, 7 / RATE_HZ)
    dut, context = _estimator_system(_measurement_set(motion, times), 0.35)
    prediction = dut.GetOutputPort("prediction").Eval(context).obstacles[0]
    assert prediction.present
    assert prediction.made_at_s == pytest.approx(times[-1])
    np.testing.assert_allclose(prediction.position, motion.sample(times[-1]).position, atol=2e-3)


def test_estimator_system_ingests_each_measurement_once():
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.1, 0.0, 0.0])
    times = _times(0.0, 7 / RATE_HZ)
    dut, context = _estimator_system(_measurement_set(motion, times), 0.55)  # six updates, the same set
    track = dut.tracks(context)[0]
    assert len(track.history_t) == len(times)


def test_estimator_system_matches_the_track_estimator():
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.1, 0.0, 0.0])
    times = _times(0.0, 7 / RATE_HZ)
    dut, context = _estimator_system(_measurement_set(motion, times, noise=NOISE_M), 0.15)
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=0.0))
    track = Track()
    for m in _measurement_set(motion, times, noise=NOISE_M).per_obstacle[0]:
        track = estimator.ingest(track, m.sample_time_s, m.position)
    np.testing.assert_allclose(dut.GetOutputPort("prediction").Eval(context).obstacles[0].position, track.x[:3])



def test_estimator_system_hands_out_the_same_prediction_until_a_measurement_arrives():
    """Updates without a new measurement rewrite the state; the prediction is not rebuilt
    (the planner's re-check knows a prediction it has already checked by its identity)."""
    motion = ConstantVelocity([0.5, -0.5, 0.5], [0.1, 0.0, 0.0])
    times = _times(0.0, 7 / RATE_HZ)
    measurements = _measurement_set(motion, times)
    dut, context = _estimator_system(measurements, 0.35)
    port = dut.GetOutputPort("prediction")
    first = port.Eval(context)
    simulator = Simulator(dut, context)
    simulator.AdvanceTo(0.55)  # two more updates, nothing new
    assert port.Eval(context) is first
    later = times[-1] + 0.5
    newer = MeasurementSet((measurements.per_obstacle[0]
                            + (ObstacleMeasurement(0, later, later, motion.sample(later).position),),))
    dut.GetInputPort("measurements").FixValue(context, AbstractValue.Make(newer))
    simulator.AdvanceTo(0.75)
    fresh = port.Eval(context)
    assert fresh is not first and fresh.obstacles[0].made_at_s == pytest.approx(later)
    # The same as a prediction made from the tracks afresh.
    rebuilt = dut._estimator.predict(0, dut.tracks(context)[0])
    np.testing.assert_array_equal(fresh.obstacles[0].position, rebuilt.position)

# The trend (the best guess that ranks options when none is predicted safe)

def test_trend_at_the_end_of_a_swing_says_the_obstacle_comes_back(estimator):
    # 0.2 Hz, 0.55 m along y: at its +y end 1.25 s after crossing the centre, no period seen yet.
    swing = HarmonicMotion([0.6, 0.0, 0.45], [0, 1, 0], 0.55, 0.2, 0.0, appear_time_s=0.0)
    track = _feed(estimator, swing, 0.0, 1.25)
    prediction = estimator.predict(0, track)
    assert prediction.periodic is None and prediction.trend is not None
    later = 2.25
    truth = swing.sample(later).position
    guess = prediction.nominal_centres([later])[0]
    straight_on = prediction.centres_and_radii([later])[0][0]
    assert np.linalg.norm(guess - truth) < 0.08  # back toward the centre (truth: y = 0.17 m)
    assert np.linalg.norm(straight_on - truth) > 0.3  # the constant-velocity line stays at the end


def _filter_line(prediction, t):
    return prediction.position + (t - prediction.made_at_s) * prediction.velocity


def test_a_noisy_straight_line_has_no_trend_its_best_guess_is_the_filter_line(estimator):
    line = ConstantVelocity([1.2, 0.3, 0.5], [-0.4, 0.1, 0.0])
    track = _feed(estimator, line, 0.0, 2.0)
    prediction = estimator.predict(0, track)
    assert prediction.trend is None  # its fitted acceleration is noise
    np.testing.assert_allclose(prediction.nominal_centres([3.0]), prediction.centres_and_radii([3.0])[0])


def test_trend_needs_enough_measurements(estimator):
    track = _feed(estimator, ConstantVelocity([1.2, 0.3, 0.5], [-0.4, 0.1, 0.0]), 0.0, 0.1)
    prediction = estimator.predict(0, track)
    assert prediction.trend is None
    np.testing.assert_allclose(prediction.nominal_centres([1.0]), prediction.centres_and_radii([1.0])[0])


def test_a_parabola_through_a_corner_is_no_trend_the_filter_line_follows_the_turn(monkeypatch):
    # A sphere flying at 1 m/s turns sharply down (the r3_02 motion that hit a parked arm): 0.13 s
    # after the corner a parabola through the last 0.8 s still flies on the old way; it does not
    # foresee the newest measurements, so there is no trend: the manoeuvre filter's line, which
    # follows the turn, is the guess.
    corner = WaypointMotion([[1.0, 0.24, 0.69], [0.54, 0.42, 0.80], [0.46, 0.26, 0.39]], [0.0, 0.47, 0.96],
                            False, 0.0)
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))
    track = _feed(estimator, corner, 0.0, 0.6)
    prediction = estimator.predict(0, track)
    assert prediction.trend is None
    later = track.t + 0.2
    truth = corner.sample(later).position
    guess = _filter_line(prediction, later)
    # Without the forecast test the parabola is the guess, and it is far off.
    monkeypatch.setattr(estimator_module, "TREND_FORECAST_TOLERANCE_M", np.inf)
    through = estimator_module.fit_trend(track.history_t, track.history_z, track.t, NOISE_M, np.inf)
    assert through is not None
    parabola = through.centres(np.array([later - track.t]))[0]
    assert np.linalg.norm(guess - truth) < 0.06
    assert np.linalg.norm(parabola - truth) > 2.0 * np.linalg.norm(guess - truth)


@pytest.mark.parametrize("amplitude_m, frequency_hz", [(0.55, 0.2), (0.2, 0.6), (0.36, 0.46)])
def test_a_smooth_swing_keeps_its_trend_through_the_forecast_test(amplitude_m, frequency_hz):
    # The test that drops a parabola through a corner keeps most of a smooth swing's.
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))
    swing = HarmonicMotion([0.6, 0.0, 0.45], [0, 1, 0], amplitude_m, frequency_hz, 0.0, appear_time_s=0.0)
    track, kept, total = Track(), 0, 0
    times = _times(0.0, 1.0 / frequency_hz)
    for t, z in zip(times, _measure(swing, times)):
        track = estimator.ingest(track, t, z)
        if t >= 1.0:
            prediction = estimator.predict(0, track)
            total += 1
            kept += prediction.trend is not None
    assert kept >= 0.8 * total


def test_a_learnt_period_replaces_the_trend_as_the_best_guess(estimator, harmonic_track):
    prediction = estimator.predict(0, harmonic_track)
    assert prediction.periodic is not None
    times = harmonic_track.t + np.array([0.3, 1.0])
    np.testing.assert_allclose(prediction.nominal_centres(times), prediction.centres_and_radii(times)[0])


# The analog (what followed the last state like the present one: the best guess before a period is learnt)

def test_analog_on_a_swings_second_pass_knows_where_it_turns(estimator):
    # The paper's cylinder (0.6 Hz, x between 0.3 and 1.7 m), 2.3 s after it appeared: heading
    # for the near end for the second time, one period seen, too little to learn it.
    track = _feed(estimator, HARMONIC, 0.0, 2.3)
    prediction = estimator.predict(0, track)
    assert prediction.periodic is None and prediction.analog is not None
    turn, back = (0.75 + 1.0) / 0.6, 3.2  # the near end (x = 0.3 m), and 0.28 s later (x = 0.66 m)
    guess = prediction.nominal_centres([turn, back])
    # (0.28 s after the turn it moves at 2.3 m/s: 10 cm is 40 ms of timing.)
    for t, g, within in zip((turn, back), guess, (0.05, 0.1)):
        assert np.linalg.norm(g - HARMONIC.sample(t).position) < within
    # The trend, the guess before the analog, runs on through where the swing turns.
    lead = np.array([turn, back]) - prediction.made_at_s
    assert np.all(prediction.trend.centres(lead)[:, 0] < 0.2)
    without = dataclasses.replace(prediction, analog=None).nominal_centres([turn])[0]
    assert np.linalg.norm(without - HARMONIC.sample(turn).position) > 0.3


def test_a_motion_that_never_was_where_it_is_now_has_no_analog(estimator):
    line = ConstantVelocity([1.2, 0.3, 0.5], [-0.4, 0.1, 0.0])
    prediction = estimator.predict(0, _feed(estimator, line, 0.0, 4.0))
    assert prediction.analog is None
    np.testing.assert_allclose(prediction.nominal_centres([5.0]), prediction.centres_and_radii([5.0])[0])


def test_a_still_obstacle_has_no_analog_its_past_does_not_say_when_it_moves(estimator):
    # At rest where it rested before (a stop-and-go track): still, so no analog.
    track = WaypointMotion([[0.9, 0.0, 0.5], [0.9, 0.0, 0.5], [0.5, 0.0, 0.5], [0.9, 0.0, 0.5], [0.9, 0.0, 0.5]],
                           [0.0, 1.0, 2.0, 3.0, 6.0], False, 0.0)
    prediction = estimator.predict(0, _feed(estimator, track, 0.0, 5.0))
    assert prediction.analog is None


def test_analog_replays_from_the_match_once_its_history_runs_out():
    from rmini_drake.predictive.prediction import Analog
    times = np.linspace(0.0, 1.0, 11)
    positions = np.stack([times, np.zeros(11), np.zeros(11)], axis=1)
    analog = Analog(offset=np.array([0.0, 0.0, 0.5]), times=times, positions=positions)
    np.testing.assert_allclose(analog.centres(np.array([0.25, 1.25]))[:, 0], [0.25, 0.25])
    np.testing.assert_allclose(analog.centres(np.array([0.25]))[0, 2], 0.5)


def test_visited_cells_are_numpys_unique_cells_in_the_same_order():
    # Packed into one int64 per cell for speed: the same cells, lexicographically ordered, for
    # points on both sides of the origin and far from it (farthest_points then picks the same).
    from rmini_drake.predictive.estimator import _packed_cells, _unpacked_cells
    rng = np.random.default_rng(3)
    for scale in (0.05, 1.0, 50.0):
        points = rng.normal(size=(500, 3)) * scale + np.array([0.7, -0.4, 0.5])
        np.testing.assert_array_equal(_unpacked_cells(_packed_cells(points, 0.05)),
                                      np.unique(np.floor(points / 0.05).astype(int), axis=0))


def test_the_trends_suffix_sums_fit_the_parabola_lstsq_fits_on_every_run_of_samples():
    # The trend's fits (three windows, each with and without its newest samples) come from one
    # pass of suffix sums and the normal equations: each must be the least-squares parabola of
    # its samples, and the held-out mean miss the mean of their residuals.
    from rmini_drake.predictive.estimator import _SuffixMoments
    rng = np.random.default_rng(5)
    times = np.sort(rng.uniform(10.0, 10.8, 25))
    positions = np.stack([np.sin(3 * times), 0.5 * times ** 2, np.zeros(25)], axis=1) + rng.normal(0, 0.005, (25, 3))
    moments = _SuffixMoments(times, positions, times[-1])
    tau = times - times[-1]
    A = np.stack([np.ones_like(tau), tau, 0.5 * tau ** 2], axis=1)
    for first, stop in ((0, 25), (5, 25), (0, 20), (7, 19)):
        expected = np.linalg.lstsq(A[first:stop], positions[first:stop], rcond=None)[0]
        coefficients, normal_inverse = moments.parabola(first, stop)
        np.testing.assert_allclose(coefficients, expected, atol=1e-9)
        np.testing.assert_allclose(normal_inverse, np.linalg.inv(A[first:stop].T @ A[first:stop]), rtol=1e-9)
        np.testing.assert_allclose(moments.mean_miss(coefficients, 20),
                                   np.mean(positions[20:] - A[20:] @ coefficients, axis=0), atol=1e-12)
    assert moments.first_after(times[4]) == 5  # strictly later, as the mask times > t


def test_a_region_seen_before_is_the_same_points_and_cannot_be_changed_by_a_consumer():
    # The farthest points of a cell set are cached: a sweep over the same cells gives the very
    # points made the first time (read-only, so no prediction can alter another's), and a sweep
    # into new cells makes new ones.
    estimator = TrackEstimator(EstimatorSpec(noise_std_m=NOISE_M))
    track = Track()
    for i in range(300):
        t = i / 30
        track = estimator.ingest(track, t, np.array([0.8, 0.4 * np.sin(2 * np.pi * 0.5 * t), 0.5]))
    first = estimator.predict(0, track).region
    later = estimator.ingest(track, 10.0, np.array([0.8, 0.0, 0.5]))  # inside cells already visited
    assert estimator.predict(0, later).region is first
    with pytest.raises(ValueError):
        first[0, 0] = 1.0
    moved = estimator.ingest(later, 10.04, np.array([0.8, 0.0, 1.5]))  # a cell never visited
    assert not np.array_equal(estimator.predict(0, moved).region, first)
