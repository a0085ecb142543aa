"""PredictiveCyclePlanner on its own (dut), with real planning on the seed scene and a prediction set by hand."""

import dataclasses

import numpy as np
import pytest
from helpers import REPO, sphere_scene
from pydrake.systems.analysis import Simulator

from rmini_drake.modes.paper import cycle_targets
from rmini_drake.modes.predictive import make_predictive_leg_planner, predictive_settings, region_planner
from rmini_drake.planning.leg_trajectory import JointCommandTrajectory
from rmini_drake.predictive import planner as planner_module
from rmini_drake.predictive.planner import PredictiveCyclePlanner
from rmini_drake.predictive.prediction import ObstaclePrediction, PeriodicModel, ScenePrediction
from rmini_drake.predictive.reactions import refuge_candidates
from rmini_drake.predictive.spacetime import SpaceTimeChecker
from rmini_drake.scenario.loader import build_planning_problem, load_scenario

SCENARIO = REPO / "scenarios" / "seed_dynamic_50.yaml"


@pytest.fixture(scope="module")
def setting():
    scenario = load_scenario(SCENARIO, overrides={"planning.mode": "predictive"})
    problem = build_planning_problem(scenario, parallelism=False)
    return scenario, problem


def _dut(setting, *, with_region_planner=False, fixed_latency_s=0.05, **settings):
    scenario, problem = setting
    description = problem.ik.kinematics.description
    refuges = refuge_candidates(problem.world, description.lower_limits, description.upper_limits,
                                [problem.start_q, problem.goal_q], count=4, seed=0)
    legs = make_predictive_leg_planner(scenario, problem)
    return PredictiveCyclePlanner(
        leg_planner=legs, checker=SpaceTimeChecker(problem.world),
        region_planner=region_planner(scenario, legs.planner.settings) if with_region_planner else None,
        targets=cycle_targets(scenario), q_initial=problem.start_q, obstacle_count=1,
        full_velocity_limit=description.velocity_limits, full_acceleration_limit=description.acceleration_limits,
        refuges=refuges, latency_model="fixed", fixed_latency_s=fixed_latency_s,
        settings=dataclasses.replace(predictive_settings(scenario.spec), **settings))


def _still(position, made_at=0.0, accel_bound=0.2):
    """A prediction of an obstacle standing still at `position`, known to within a centimetre."""
    z = np.zeros(3)
    return ScenePrediction((ObstaclePrediction(0, True, made_at, np.asarray(position, float), z, 0.003, 0.01,
                                               0.2, accel_bound, 0.01, 3.0),))


# Seen at t = 1 s, standing still ahead of the first leg's arm: 8.7 cm from it then, in its
# way 0.5 s later (the leg would pass 3.5 cm inside it), 0.31 m from where the leg began.
BLOCKER_AHEAD = [0.65, -0.15, 0.5]


def _run(dut, prediction, until_s, context=None, simulator=None):
    if simulator is None:
        context = dut.CreateDefaultContext()
        dut.GetInputPort("position_measured").FixValue(context, np.zeros(6))
        simulator = Simulator(dut, context)
    dut.GetInputPort("obstacle_prediction").FixValue(simulator.get_mutable_context(), prediction)
    simulator.AdvanceTo(until_s)
    return simulator


def _samples(command: JointCommandTrajectory, t0, t1, dt=0.002):
    times = np.arange(t0, t1, dt)
    q = np.array([command.value(t) for t in times])
    return times, q


def _assert_within_limits(times, q, description):
    """Finite-difference velocity and acceleration of sampled joints within the model's limits."""
    velocity = np.diff(q, axis=0) / np.diff(times)[:, None]
    acceleration = np.diff(velocity, axis=0) / np.diff(times)[1:, None]
    assert np.all(np.abs(velocity) <= description.velocity_limits * 1.01)
    assert np.all(np.abs(acceleration) <= description.acceleration_limits * 1.05)


def _in_the_first_leg(setting):
    """A dut run to t = 1 s with nothing seen: (dut, simulator, the command of its first leg, still running)."""
    dut = _dut(setting)
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 1.0)
    before = dut.cycle_state(simulator.get_context()).command
    assert before.end_time > 1.2, "the first leg should be running"
    return dut, simulator, before


def test_ports_are_named(setting):
    dut = _dut(setting)
    assert [dut.get_input_port(i).get_name() for i in range(dut.num_input_ports())] == \
        ["position_measured", "obstacle_prediction", "perception_ok"]
    assert [dut.get_output_port(i).get_name() for i in range(dut.num_output_ports())] == \
        ["command_trajectory", "cycle_status", "mode_status"]


def test_with_nothing_seen_the_cycle_runs(setting):
    dut = _dut(setting)
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 6.0)
    assert dut.cycle_state(simulator.get_context()).legs_completed >= 1


def test_while_perception_is_not_ok_no_leg_starts_and_the_hold_is_reported(setting):
    dut = _dut(setting)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position_measured").FixValue(context, np.zeros(6))
    dut.GetInputPort("perception_ok").FixValue(context, [0.0])  # a stale or absent tracker
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 2.0, context, Simulator(dut, context))
    state = dut.cycle_state(context)
    assert len(state.log) == 0 and not state.leg_active  # held: not one leg started
    np.testing.assert_allclose(dut.GetOutputPort("command_trajectory").Eval(context).value(2.0), setting[1].start_q)
    assert dut.metrics.perception_hold_s == pytest.approx(2.0, abs=0.05)
    assert [e[1] for e in dut.metrics.events] == ["perception_hold"]  # reported once, when it began
    dut.GetInputPort("perception_ok").FixValue(context, [1.0])  # the tracker is back
    simulator.AdvanceTo(6.0)
    assert dut.cycle_state(context).legs_completed >= 1
    assert [e[1] for e in dut.metrics.events][:2] == ["perception_hold", "perception_live"]


def test_an_obstacle_appearing_just_after_a_leg_ends_keeps_the_arm_parked_where_it_arrived(setting):
    # The first leg runs; perception goes stale, so the arm stays parked at the leg's target;
    # then an obstacle appears whose motion is not known yet (one sample: its radius a second
    # ahead is metres). Going "back to where the leg began" would cross the workspace
    # towards it: the arm stays where it arrived.
    dut = _dut(setting)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position_measured").FixValue(context, np.zeros(6))
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 0.5, context, Simulator(dut, context))
    leg = dut.cycle_state(context)
    assert leg.leg_active
    dut.GetInputPort("perception_ok").FixValue(context, [0.0])
    simulator.AdvanceTo(leg.leg_end_s + 0.1)
    parked = dut.cycle_state(context)
    assert parked.legs_completed == 1 and not parked.leg_active
    target_q = parked.command.final_position
    z = np.zeros(3)
    now = simulator.get_context().get_time()
    unknown = ScenePrediction((ObstaclePrediction(0, True, now, np.array([1.0, 0.0, 0.5]), z, 0.003, 2.0,
                                                  0.2, 0.2, 0.01, 3.0),))
    _run(dut, unknown, leg.leg_end_s + 0.6, simulator=simulator)
    command = dut.cycle_state(context).command
    for t in np.arange(leg.leg_end_s + 0.1, leg.leg_end_s + 0.6, 0.05):
        np.testing.assert_allclose(command.value(t), target_q, atol=1e-9)
    assert dut.metrics.retreats == 0


def test_an_arm_that_does_not_follow_is_held_where_it_is_before_the_drivers_jump_threshold(setting):
    import dataclasses

    from pydrake.systems.framework import EventStatus
    scenario, problem = setting
    dut = _dut(setting)
    dut._settings = dataclasses.replace(dut._settings, max_tracking_error_rad=0.2)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position_measured").FixValue(context, problem.start_q)  # the arm does not move
    dut.GetInputPort("obstacle_prediction").FixValue(context, ScenePrediction.nothing_seen(1))
    gaps = []

    def monitor(root_context):
        command = dut.GetOutputPort("command_trajectory").Eval(root_context)
        gaps.append(float(np.max(np.abs(command.value(root_context.get_time()) - problem.start_q))))
        return EventStatus.Succeeded()
    simulator = Simulator(dut, context)
    simulator.set_monitor(monitor)
    simulator.AdvanceTo(3.0)
    assert dut.metrics.tracking_stops >= 1 and dut.metrics.events[0][1] == "tracking_stop"
    step = float(np.max(dut._legs.velocity_limit)) * dut._settings.recheck_period_s
    assert 0.2 < max(gaps) <= 0.2 + step + 1e-6  # never as far as the driver's 0.3 rad


def test_a_leg_keeps_clear_of_an_obstacle_predicted_to_stand_on_the_direct_path(setting):
    dut = _dut(setting)
    # The cylinder parked where the direct crossing goes, 9.6 cm from the arm at rest: calm
    # enough (0.05 m/s^2) that resting there stays predicted-safe (at 0.2 m/s^2 it may be
    # 0.14 m away in 1 s: the arm would rightly leave first).
    blocker = _still([0.45, 0.0, 0.5], accel_bound=0.05)
    simulator = _run(dut, blocker, 0.5)
    state = dut.cycle_state(simulator.get_context())
    checker = dut._checker
    command = state.command
    motion = checker.sample(command, 0.0, command.end_time + 0.5)
    # Legs are accepted against radii frozen at the reaction horizon (1 s): beyond it the
    # re-check looks again with fresher measurements.
    assert checker.first_conflict(motion, blocker.capped(1.0), 0.0) is None



def test_a_recheck_against_the_prediction_it_already_checked_is_not_repeated_while_the_command_moves(setting):
    dut = _dut(setting)
    far = _still([1.4, 0.9, 0.5])
    simulator = _run(dut, far, 0.5)
    command = dut.cycle_state(simulator.get_context()).command
    checker, t = dut._checker, 0.5 * (command.start_time + command.end_time)
    assert t > 0.5  # mid-leg
    before = checker.queries
    assert dut._recheck(t, command, far) is None
    measured = checker.queries - before
    reused = dut.metrics.rechecks_reused
    assert dut._recheck(t + 0.02, command, far) is None  # no new measurement: proved by the last
    assert checker.queries - before == measured and dut.metrics.rechecks_reused == reused + 1
    # A new prediction (even one saying the same) is checked; so is a command parked at its end.
    assert dut._recheck(t + 0.04, command, _still([1.4, 0.9, 0.5])) is None
    assert checker.queries - before > measured
    parked = command.end_time + 0.1
    dut._recheck(parked, command, far)
    dut._recheck(parked + 0.02, command, far)
    assert dut.metrics.rechecks_reused == reused + 1
    # A conflict is never carried over: an obstacle on the path is found by the next check.
    blocker = _still(BLOCKER_AHEAD)
    assert dut._recheck(command.start_time + 0.02, command, blocker) is not None


def test_the_recheck_samples_the_command_finer_than_legs_are_accepted_and_finds_the_same_conflicts(setting):
    # recheck_coarseness 0.5: the committed command's samples half as far apart (in time and
    # in any arm point's motion) as a leg's acceptance check, so fewer near misses need
    # refining; an obstacle on the path is still found, and one far away still passes.
    from rmini_drake.predictive.spacetime import MAX_SAMPLE_DT_S
    far, blocker = _still([1.4, 0.9, 0.5]), _still(BLOCKER_AHEAD)
    spacing, steps = {}, {}
    for coarseness in (1.0, 0.5):
        dut = _dut(setting, recheck_coarseness=coarseness)
        simulator = _run(dut, far, 0.5)
        command = dut.cycle_state(simulator.get_context()).command
        assert dut._check_rest(0.52, command, far) is None
        motion = dut._recheck_motion
        assert np.all(np.diff(motion.times) <= coarseness * MAX_SAMPLE_DT_S + 1e-9)
        spacing[coarseness], steps[coarseness] = len(motion.times), float(np.max(motion.arm_step_m))
        conflict = dut._check_rest(0.54, command, blocker)
        assert conflict is not None and conflict.time_s > 0.54
    assert spacing[0.5] >= 1.8 * spacing[1.0] and steps[0.5] <= 0.6 * steps[1.0]


def test_a_near_miss_beyond_the_reaction_horizon_is_watched_as_a_conflict_and_refined_when_it_comes_closer(setting):
    # An obstacle crossing in front of the goal pose at 2 m/s, 2 cm beyond the react margin at
    # its closest, 0.5 s after the arm parks there: 10 cm between the re-check's samples, a
    # near miss that only finer samples prove clear. More than react_horizon_s ahead the
    # re-check answers it as a conflict (only watched: nothing reacts to it), closer it refines.
    from rmini_drake.predictive.reactions import straight_segments
    from rmini_drake.systems.collision_monitor import ObstacleDistances
    scenario, problem = setting
    dut = _dut(setting)
    distances, ys = ObstacleDistances(problem.world, 1.5), np.arange(-0.5, 0.0, 0.005)
    x = 0.6
    while min(distances.distances(problem.goal_q, [np.array([x, y, 0.5])])[0] for y in ys) \
            < dut._settings.react_margin_m + 0.02:
        x += 0.002
    command = JointCommandTrajectory(straight_segments([problem.start_q, problem.goal_q], 0.0,
                                                       np.full(6, 1.0), np.full(6, 2.0)))
    passing_s = command.end_time + 0.5
    crossing = ScenePrediction((ObstaclePrediction(0, True, 0.0, np.array([x, -0.28 - 2.0 * passing_s, 0.5]),
                                                   np.array([0.0, 2.0, 0.0]), 0.0, 0.0, 0.0, 0.0, 0.002, 3.0),))
    horizon = dut._settings.react_horizon_s
    far = passing_s - horizon - 0.5
    watched = dut._check_rest(far, command, crossing)
    assert watched is not None and watched.time_s - far > horizon
    assert _dut(setting, react_horizon_s=5.0)._check_rest(far, command, crossing) is None  # refined: clear
    assert _dut(setting)._check_rest(passing_s - 0.7, command, crossing) is None


def test_beyond_the_reaction_horizon_the_recheck_keeps_every_fourth_sample_with_the_motion_it_skips(setting):
    # A long command (there and back twice at a slow pace): up to react_horizon_s ahead every
    # sample of the command is checked; beyond it every recheck_far_stride-th (by its index
    # along the command) and the end, each step across skipped samples carrying their summed
    # arm motion (a bound however the joints turn between them); an obstacle on the path far
    # ahead is still found there, and one near is found where every sample finds it.
    from rmini_drake.predictive.reactions import straight_segments
    _, problem = setting
    command = JointCommandTrajectory(straight_segments([problem.start_q, problem.goal_q, problem.start_q,
                                                        problem.goal_q], 0.0, np.full(6, 0.5), np.full(6, 1.0)))
    assert command.end_time > 6.0
    checked = {}
    for stride in (1, 4):
        dut = _dut(setting, recheck_far_stride=stride)
        first_conflict = dut._checker.first_conflict

        def recording(motion, *args, stride=stride, first_conflict=first_conflict, **kwargs):
            if "depth" not in kwargs:  # the re-check's own call, not a refinement's
                checked[stride] = motion
            return first_conflict(motion, *args, **kwargs)
        dut._checker.first_conflict = recording
        assert dut._check_rest(0.3, command, _still([1.4, 0.9, 0.5], accel_bound=0.0)) is None
        blocker = _still(BLOCKER_AHEAD)
        near = dut._check_rest(0.3, command, blocker)
        assert near is not None and near.time_s - 0.3 <= dut._settings.react_horizon_s
        checked[stride, "near"] = near
        fine = dut._recheck_motion
    horizon_end = 0.3 + dut._settings.react_horizon_s
    every, strided = checked[1], checked[4]
    within = every.times <= horizon_end
    np.testing.assert_array_equal(strided.times[strided.times <= horizon_end], every.times[within])
    assert len(strided.times) < 0.5 * len(every.times)
    command_part = (strided.times > horizon_end) & (strided.times <= command.end_time)
    indices = np.searchsorted(fine.times, strided.times[command_part])
    np.testing.assert_allclose(fine.times[indices], strided.times[command_part])
    assert np.all((indices % 4 == 0) | (indices == len(fine.times) - 1))
    # Each step is at least the arm motion between its two samples, and across a skip it is the skipped steps' sum.
    assert np.all(strided.arm_step_m >= dut._checker.arm_steps(strided.qs) - 1e-12)
    k = int(np.flatnonzero(command_part)[0])
    a, b = indices[0], indices[1]
    assert strided.arm_step_m[k] == pytest.approx(float(np.sum(fine.arm_step_m[a:b])))
    assert checked[4, "near"] == checked[1, "near"]


def test_a_leg_goes_round_an_obstacle_whose_predicted_reach_is_wider_than_its_shape(setting):
    # Parked across the direct path, its velocity known to 2 cm/s: a second ahead it may be
    # ~10 cm from where it stands. The route planned around its bare shape hugs it (and
    # fails the space-time check); the one planned around the grown shape keeps the accept
    # margin. (The prediction is not refreshed here, so only the first tick is looked at.)
    dut = _dut(setting, with_region_planner=True)
    z = np.zeros(3)
    blocker = ScenePrediction((ObstaclePrediction(0, True, 0.0, np.array([0.62, 0.0, 0.5]), z, 0.003, 0.02,
                                                  0.1, 0.05, 0.01, 3.0),))
    simulator = _run(dut, blocker, 0.01)
    state = dut.cycle_state(simulator.get_context())
    assert state.leg_active
    command = state.command
    motion = dut._checker.sample(command, 0.0, command.end_time)
    assert dut._checker.first_conflict(motion, blocker.capped(1.0), 0.02) is None


def test_a_leg_keeps_the_parked_margin_at_its_poses_and_the_accept_margin_between(setting):
    # An arm (nearly) at a cycle pose needs what parking there needs (react_margin); away from
    # both poses a leg keeps accept_margin.
    scenario, problem = setting
    dut = _dut(setting, accept_taper_m=0.05)
    settings = dut._settings
    result = dut._legs.planner.plan(problem.start_q, problem.goal_q, None)
    candidate = dut._timed(result.path, result, toppra=True)
    assert candidate.margins[0] == pytest.approx(settings.react_margin_m)
    assert candidate.margins[-1] == pytest.approx(settings.react_margin_m)
    assert np.max(candidate.margins) == pytest.approx(settings.accept_margin_m)
    assert np.all(np.diff(candidate.margins[:5]) >= 0)
    plain = _dut(setting)  # the default: accept_margin throughout
    assert np.all(plain._timed(result.path, result, toppra=True).margins == pytest.approx(settings.accept_margin_m))


def test_a_route_round_the_whole_sweep_steps_out_of_it_where_the_sweep_reaches_both_poses(setting):
    # The paper's cylinder sweeps x = 0.3..1.7 m; at its closest it is 2 cm from both cycle
    # poses, inside the region world's 3 cm margin. The route steps out of that margin first
    # (a short straight edge, timed round the obstacle by the space-time check) and keeps the
    # full margin from every ghost from there, the near end's too: shrunk for the whole route
    # instead, the near end's ghost let the route hug it for 1.5 s of a 4 s leg, and no start
    # delay passed the cylinder there (every search of a 40 s run failed).
    scenario, problem = setting
    dut = _dut(setting, with_region_planner=True)
    z = np.zeros(3)
    sweep = np.array([[x, 0.0, 0.5] for x in np.linspace(0.3, 1.7, 12)])
    prediction = ScenePrediction((ObstaclePrediction(0, True, 0.0, sweep[0], z, 0.003, 0.02, 2.6, 10.0, 0.01, 3.0,
                                                     region=sweep),))
    route = dut._region_candidate(problem.start_q, cycle_targets(scenario)[1], prediction)
    assert route is not None
    world = dut._region_planner.world
    placed = [None] * dut._region_planner.ghosts_per_obstacle
    placed[0] = sweep[0]
    assert not world.config_free(problem.start_q, placed)  # the near end touches the pose at 3 cm
    middle = route.motion.qs[len(route.motion.qs) // 3: 2 * len(route.motion.qs) // 3]
    assert all(world.config_free(q, list(sweep)) for q in middle)


def test_a_predicted_conflict_mid_leg_is_reacted_to_without_a_jump_and_within_the_limits(setting):
    _, problem = setting
    dut, simulator, before = _in_the_first_leg(setting)
    # Now an obstacle is seen standing in the arm's way.
    _run(dut, _still(BLOCKER_AHEAD, made_at=1.0), 1.1, simulator=simulator)
    after = dut.cycle_state(simulator.get_context()).command
    assert after is not before
    times, q = _samples(after, 0.9, after.end_time)
    description = problem.ik.kinematics.description
    assert np.max(np.abs(np.diff(q, axis=0))) < description.velocity_limits.max() * 0.002 * 1.01  # no jump
    _assert_within_limits(times, q, description)


def test_the_reaction_keeps_the_committed_past(setting):
    dut = _dut(setting)
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 1.0)
    before = dut.cycle_state(simulator.get_context()).command
    _run(dut, _still(BLOCKER_AHEAD, made_at=1.0), 1.1, simulator=simulator)
    after = dut.cycle_state(simulator.get_context()).command
    for t in (0.5, 0.9, 1.0):
        np.testing.assert_allclose(after.value(t), before.value(t), atol=1e-9)


def test_mode_status_counts_reactions(setting):
    dut = _dut(setting)
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 1.0)
    _run(dut, _still(BLOCKER_AHEAD, made_at=1.0), 1.1, simulator=simulator)
    replans, retreats, stops, _ = dut.GetOutputPort("mode_status").Eval(simulator.get_context())
    assert replans + retreats + stops >= 1


def test_a_retreat_is_judged_over_its_start_window_with_the_obstacles_travel_in_it(setting):
    # A retreat that may start anywhere in a 0.2 s window, next to an obstacle moving at
    # 0.5 m/s: checked 0.1 s late, each sample where the arm moves keeps another 5 cm
    # (0.5 m/s x 0.1 s); where it is at rest it keeps the react margin only.
    from rmini_drake.predictive.reactions import brake, straight_segments
    _, problem = setting
    dut = _dut(setting)
    description = problem.ik.kinematics.description
    stop = brake(problem.start_q, np.zeros(6), 2.0, description.acceleration_limits)
    retreat = straight_segments([stop.stop_q, problem.goal_q], stop.stop_time_s, description.velocity_limits,
                                description.acceleration_limits)
    moving = ScenePrediction((ObstaclePrediction(0, True, 2.0, np.array([1.2, 0.0, 0.5]), np.array([0.0, 0.5, 0.0]),
                                                 0.003, 0.01, 0.6, 0.2, 0.01, 3.0),))
    prefix = dut._checker.hold(stop.stop_q, 2.0, 2.0)
    motion, margins = dut._start_window(stop, prefix, retreat, moving, 0.2)
    react = dut._settings.react_margin_m
    arm_moves = np.concatenate([motion.arm_step_m, [0.0]]) > 0
    assert arm_moves.any()
    np.testing.assert_allclose(margins[arm_moves], react + 0.05, atol=1e-6)
    assert margins[0] == react and margins[-1] == react
    # It leaves half the window late and is parked at its refuge for the hold horizon after.
    leaves = motion.times[np.argmax(arm_moves)]
    assert leaves == pytest.approx(retreat[0].t0 + 0.1, abs=0.06)
    assert motion.times[-1] == pytest.approx(retreat[-1].t1 + 0.1 + dut._settings.hold_horizon_s)


GOAL_TOOL = [0.46, -0.29, 0.5]  # the cylinder's axis through the goal pose's tool (seed_dynamic_50)
START_TOOL = [0.43, 0.25, 0.5]  # ... and through the start pose's


def _periodic_visitor(at, far, period_s=8.0, window=(0.5, 1.5), more_visits=()):
    """An obstacle known to repeat every period_s: far away, except at `at` for `window` (s into
    each period, counted from t = 0) and at each (place, window) of `more_visits`, standing still
    far away when last measured (t = 0)."""
    grid = np.arange(-period_s, 1e-9, 0.05)
    positions = np.tile(np.asarray(far, float), (len(grid), 1))
    for place, (begin, end) in [(at, window), *more_visits]:
        inside = ((grid + period_s) >= begin) & ((grid + period_s) <= end)
        positions[inside] = np.asarray(place, float)
    periodic = PeriodicModel(period_s=period_s, times=grid, positions=positions, mismatch_m=0.005)
    z = np.zeros(3)
    return ScenePrediction((ObstaclePrediction(0, True, 0.0, np.asarray(far, float), z, 0.003, 0.01, 0.2, 0.2,
                                               0.01, 3.0, periodic=periodic),))


def test_a_target_inside_a_periodic_obstacles_sweep_is_not_parked_at(setting):
    # The cylinder comes to the goal (tool at [0.46, -0.29, 0.43]) for 1 s of every 8, while the
    # first leg is still near its start: with a 1 s parking check the leg arrives between its
    # visits and is accepted; parking through a whole period finds none (it would be hit there).
    _, problem = setting
    prediction = _periodic_visitor(at=GOAL_TOOL, far=[1.6, 0.0, 0.5])
    # (A search budget no load can exhaust: the answers are the geometry's, not the machine's.)
    short = _dut(setting, park_through_period=False, search_budget_s=10.0)
    assert short._park_horizon(prediction) == 1.0
    assert short._search(problem.start_q, 0.0, 0.05, 1, prediction) is not None
    through = _dut(setting, park_through_period=True, visit_between_passes=False, search_budget_s=10.0)
    assert through._park_horizon(prediction) == pytest.approx(8.0)
    assert through._search(problem.start_q, 0.0, 0.05, 1, prediction) is None
    # Its visits elsewhere (beyond the goal's reach): the leg is accepted either way.
    elsewhere = _periodic_visitor(at=[1.2, 0.6, 0.5], far=[1.6, 0.0, 0.5])
    assert through._search(problem.start_q, 0.0, 0.05, 1, elsewhere) is not None


def test_a_target_inside_a_periodic_sweep_is_visited_between_passes_when_the_next_leg_can_leave(setting):
    # The cylinder at the goal for 1 s in every 8, as above: parking there through the period
    # is refused, but the leg back to the start pose can leave the goal well before the next
    # visit (8.5 s), and the start pose stays clear all period: the leg is accepted, knowing
    # how long the goal stays clear after it arrives.
    _, problem = setting
    far = [1.6, 0.0, 0.5]
    dut = _dut(setting, park_through_period=True, visit_between_passes=True, search_budget_s=10.0,
               way_out_budget_s=10.0)
    at_goal = _periodic_visitor(at=GOAL_TOOL, far=far)
    found = dut._search(problem.start_q, 0.0, 0.05, 1, at_goal)
    assert found is not None
    candidate, _, arrival = found
    assert arrival < 8.5 - dut._settings.hold_horizon_s
    assert dut.last_search_way_out == pytest.approx(8.5 - arrival, abs=0.3)
    goal_q = candidate.motion.qs[-1]
    park_s = dut._park_horizon(at_goal)  # the whole 8 s period
    assert dut._way_out(goal_q, 1, arrival, 8.5, at_goal.capped(1.0), park_s=park_s, deadline=np.inf)
    # ... but only if it can leave after its own decision (a guess, 0.05 s fixed here, and a
    # tick) and still when it leaves WAY_OUT_SLACK_S (0.5 s) later than that.
    first = arrival + 0.05 + dut._settings.recheck_period_s
    assert not dut._way_out(goal_q, 1, arrival, first + 0.3, at_goal.capped(1.0), park_s=park_s, deadline=np.inf)
    assert dut._way_out(goal_q, 1, arrival, first + 0.55, at_goal.capped(1.0), park_s=park_s, deadline=np.inf)
    # The cylinder also at the start pose for 1 s of each period: the next leg cannot park
    # there through a period, so it is no way out, and without an exit to a refuge the leg is
    # refused.
    both = _periodic_visitor(at=GOAL_TOOL, far=far, more_visits=[(START_TOOL, (4.5, 5.5))])
    assert not dut._way_out(goal_q, 1, arrival, 8.5, both.capped(1.0), park_s=park_s, deadline=np.inf)
    no_exit = _dut(setting, park_through_period=True, visit_between_passes=True, exit_to_refuge=False,
                   search_budget_s=10.0, way_out_budget_s=10.0)
    assert no_exit._search(problem.start_q, 0.0, 0.05, 1, both) is None
    assert no_exit.last_search_way_out is None and no_exit.last_search_exit is None


def test_a_target_whose_next_leg_has_no_way_out_is_visited_with_an_exit_to_a_refuge(setting):
    # Both cycle poses inside a periodic sweep (the goal visited 0.5-1.5 s into each 8 s, the
    # start 4.5-5.5 s): the next leg cannot leave the goal for a pose that stays clear through
    # a period, so no leg was ever accepted (a cylinder sweeping through both poses: 0 legs in
    # 60 s). The leg to the goal is accepted with an exit after it: on from the goal, before
    # the cylinder comes back, to a refuge that stays clear through the whole period; the
    # command committed holds the leg and that exit, and the next leg starts from the refuge.
    scenario, problem = setting
    description = problem.ik.kinematics.description
    both = _periodic_visitor(at=GOAL_TOOL, far=[1.6, 0.0, 0.5], more_visits=[(START_TOOL, (4.5, 5.5))])
    dut = _dut(setting, park_through_period=True, visit_between_passes=True, exit_to_refuge=True,
               search_budget_s=10.0, way_out_budget_s=10.0)
    found = dut._search(problem.start_q, 0.0, 0.05, 1, both)
    assert found is not None
    candidate, _, arrival = found
    exit_segments, refuge = dut.last_search_exit
    refuge_q = dut._refuges[refuge]
    assert exit_segments[0].t0 == pytest.approx(arrival)
    assert exit_segments[-1].t1 < 8.5  # reached before the cylinder is back at the goal
    assert np.allclose(exit_segments[-1].q_hold, refuge_q)
    assert not np.allclose(refuge_q, problem.start_q) and not np.allclose(refuge_q, problem.goal_q)
    end = exit_segments[-1].t1
    react = dut._settings.react_margin_m
    assert dut._checker.first_conflict(dut._checker.hold(refuge_q, end, end + 8.0), both.capped(1.0), react) is None
    # Run: the first leg arrives at the goal, is counted, and the arm goes on to the refuge,
    # continuous and within the limits, where the next leg's search starts once it is there.
    simulator = _run(dut, both, 0.02)
    command = dut.cycle_state(simulator.get_context()).command
    assert np.allclose(command.final_position, refuge_q)
    assert any(kind == "visit_between_passes" and f"refuge {refuge}" in detail
               for _, kind, detail in dut.metrics.events), dut.metrics.events
    _run(dut, both, command.end_time - 0.05, simulator=simulator)
    state = dut.cycle_state(simulator.get_context())
    assert state.legs_completed == 1 and state.command is command
    assert state.retry_at_s == pytest.approx(command.end_time)
    times, q = _samples(command, 0.0, command.end_time + 0.1)
    np.testing.assert_allclose(q[-1], refuge_q, atol=1e-9)
    _assert_within_limits(times, q, description)


def test_a_late_retreat_from_rest_is_judged_again_for_its_late_start_instead_of_dropped(setting):
    # Every reaction here takes longer than twice its guess (guessed at 0.1 ms, taking 0.2 s):
    # a retreat judged for an on-time start used to be replaced by a brake, which for
    # an arm at rest means staying where the conflict was predicted. The arm rests at the start
    # pose (perception not ok: no leg starts) and an obstacle closes on it at 0.3 m/s: the
    # retreat, re-timed to leave LATE_JUDGE_S after the late decision takes effect and clear
    # longer than staying, goes.
    from rmini_drake.predictive.planner import LATE_JUDGE_S
    _, problem = setting
    dut = _dut(setting)
    dut._reaction_guess = lambda: 1e-4
    dut._latency = lambda wall: 0.2
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position_measured").FixValue(context, np.zeros(6))
    dut.GetInputPort("perception_ok").FixValue(context, [0.0])
    closing = ScenePrediction((ObstaclePrediction(0, True, 0.0, np.array([0.43, 0.95, 0.5]), np.array([0.0, -0.3, 0.0]),
                                                  0.003, 0.01, 0.4, 0.2, 0.01, 3.0),))
    simulator = _run(dut, closing, 1.5, context, Simulator(dut, context))
    kinds = [e[1] for e in dut.metrics.events]
    assert dut.metrics.retreats >= 1, kinds
    at = next(e[0] for e in dut.metrics.events if e[1] in ("retreat", "unsafe_retreat"))
    command = dut.cycle_state(simulator.get_context()).command
    times, q = _samples(command, 0.0, command.end_time)
    moving = np.flatnonzero(np.any(np.abs(q - problem.start_q) > 1e-9, axis=1))
    assert len(moving), "the retreat never left the start pose"
    leaves = times[moving[0]]
    assert leaves >= at + 0.2 + LATE_JUDGE_S, "it must not leave before the late decision took effect and was judged"
    assert np.max(np.abs(q - problem.start_q)) > 0.1  # away, not a twitch
    _assert_within_limits(times, q, problem.ik.kinematics.description)


def test_a_late_retreat_in_a_leg_goes_from_the_late_brake_point_instead_of_stopping_mid_path(setting):
    # Every reaction takes longer than twice its guess (guessed at 0.1 ms, taking 0.2 s). In a
    # leg, the late retreat used to become a brake to a stop wherever it ended, mid-path (a
    # sweeping cylinder ran into the arm so stopped). Here an obstacle comes across the arm's
    # way at 0.3 m/s: the arm keeps its leg until the late decision takes effect, brakes, and
    # goes on to the refuge chosen.
    _, problem = setting
    dut, simulator, before = _in_the_first_leg(setting)
    dut._reaction_guess = lambda: 1e-4
    dut._latency = lambda wall: 0.2
    crossing = ScenePrediction((ObstaclePrediction(0, True, 1.0, np.array(BLOCKER_AHEAD), np.array([0.0, 0.3, 0.0]),
                                                   0.003, 0.01, 0.2, 0.2, 0.01, 3.0),))
    _run(dut, crossing, 1.02, simulator=simulator)
    first = dut.metrics.events[0]
    assert first[0] == pytest.approx(1.0) and first[1] in ("retreat", "unsafe_retreat"), dut.metrics.events
    assert "200 ms late" in first[2] and "late brake" in first[2]
    after = dut.cycle_state(simulator.get_context()).command
    poses = [problem.start_q, *dut._refuges]
    assert any(np.allclose(after.final_position, q) for q in poses), "it must end at rest at a refuge"
    for t in (1.0, 1.1, 1.2):  # the leg until the late decision takes effect
        np.testing.assert_allclose(after.value(t), before.value(t), atol=1e-9)
    times, q = _samples(after, 0.9, after.end_time)
    _assert_within_limits(times, q, problem.ik.kinematics.description)


def test_a_late_retreat_in_a_leg_is_dropped_for_the_stop_when_it_would_meet_the_obstacle_sooner(setting):
    # Judged against staying at the late brake's stop: a refuge the obstacle stands on is not
    # gone to; with the obstacle at the stop instead, it is.
    from rmini_drake.predictive.reactions import brake
    _, problem = setting
    dut = _dut(setting)
    description = problem.ik.kinematics.description
    middle = 0.5 * (problem.start_q + problem.goal_q)
    stop = brake(middle, 0.3 * (problem.goal_q - problem.start_q), 2.0, description.acceleration_limits)
    prefix = [stop.segment]
    on_the_refuge = _still(GOAL_TOOL, made_at=2.0)
    assert dut._late_retreat_in_leg(2.0, prefix, stop, problem.goal_q, on_the_refuge) is None
    tool = problem.ik.kinematics.tool_pose(stop.stop_q).translation()
    at_the_stop = _still([tool[0], tool[1], 0.5], made_at=2.0)  # the cylinder upright through the tool
    segments = dut._late_retreat_in_leg(2.0, prefix, stop, problem.start_q, at_the_stop)
    assert segments is not None and np.allclose(segments[-1].q_hold, problem.start_q)
    assert segments[0].t0 == pytest.approx(stop.stop_time_s)


def test_a_leg_found_by_a_search_slower_than_guessed_is_checked_again_for_its_later_start(setting, monkeypatch):
    # Every search takes 0.2 s where 0.1 ms was guessed (a route search after quick direct
    # legs set the guess): the leg found is checked again, alone, for a start after the time
    # spent, and goes then. (Before, it was thrown away and searched for afresh next tick: with
    # every search this late, no leg ever started.)
    _, problem = setting
    dut = _dut(setting)
    dut._guess = lambda walls: 1e-4
    dut._latency = lambda wall: 0.2
    calls = []
    search = dut._search

    def spy(*args, **kwargs):
        calls.append((args[2], kwargs.get("only")))
        return search(*args, **kwargs)

    monkeypatch.setattr(dut, "_search", spy)
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 0.3)
    state = dut.cycle_state(simulator.get_context())
    assert state.leg_active and [r.solved for r in state.log] == [True]
    asked_at = state.log[0].requested_at_s
    (ready, only), (later, again) = calls[:2]
    assert only is None and ready == pytest.approx(asked_at + 1e-4)
    assert again is not None and later >= asked_at + 0.2  # the candidate found, for a start after the wall time
    times, q = _samples(state.command, 0.0, state.command.end_time)
    moving = np.flatnonzero(np.any(np.abs(q - problem.start_q) > 1e-9, axis=1))
    assert len(moving) and times[moving[0]] >= asked_at + 0.2, "the leg must not start before the decision took effect"


def test_a_conflict_predicted_tightly_is_foreseen_though_the_prediction_a_second_on_is_wide(setting):
    # An obstacle whose acceleration is not learnt yet (bound 2 m/s^2: half a metre wide a
    # second ahead) heading into the arm at rest at the start pose at 0.5 m/s: the conflict
    # comes within a few tenths, where the prediction is a few centimetres wide. That is
    # foreseen (ranked like any other conflict), not a surprise to hold still for, unless it
    # is upon the arm already; an obstacle standing off whose velocity is unknown (one
    # measurement) is a surprise.
    from rmini_drake.predictive.planner import FORESEEN_LEAD_S, FORESEEN_RADIUS_M, SURPRISE_RADIUS_M
    _, problem = setting
    dut = _dut(setting)
    q = problem.start_q
    heading_in = ScenePrediction((ObstaclePrediction(0, True, 1.0, np.array([0.43, 0.55, 0.5]),
                                                     np.array([0.0, -0.5, 0.0]), 0.003, 0.01, 0.6, 2.0, 0.01, 3.0),))
    hold = dut._checker.hold(q, 1.0, 2.0)
    conflict = dut._checker.first_conflict(hold, heading_in, dut._settings.react_margin_m)
    assert conflict is not None and 1.0 + FORESEEN_LEAD_S <= conflict.time_s < 1.5
    _, radii = heading_in.at([1.0 + dut._settings.react_horizon_s, conflict.time_s])
    assert radii[0][0] > SURPRISE_RADIUS_M and radii[1][0] <= FORESEEN_RADIUS_M
    assert not dut._surprised(1.0, heading_in, q, conflict)
    # The same motion seen when it is already upon the arm: tight because it is now, a surprise.
    upon = ScenePrediction((dataclasses.replace(heading_in.obstacles[0], position=np.array([0.43, 0.3, 0.5])),))
    conflict = dut._checker.first_conflict(hold, upon, dut._settings.react_margin_m)
    assert conflict is not None and conflict.time_s - 1.0 < FORESEEN_LEAD_S
    assert dut._surprised(1.0, upon, q, conflict)
    unknown = ScenePrediction((ObstaclePrediction(0, True, 1.0, np.array([0.43, 0.7, 0.5]), np.zeros(3),
                                                  0.003, 2.0, 0.2, 0.2, 0.01, 3.0),))
    conflict = dut._checker.first_conflict(hold, unknown, dut._settings.react_margin_m)
    assert conflict is not None
    assert dut._surprised(1.0, unknown, q, conflict)


def test_refuges_are_scored_coarsely_and_a_retreat_called_safe_is_clear_at_full_resolution(setting):
    # ranking_coarseness: refuges scored on holds twice as coarse, near misses not refined
    # (fewer distance queries); whether the chosen retreat is safe is still its full check.
    from rmini_drake.predictive.reactions import brake
    _, problem = setting
    description = problem.ik.kinematics.description
    stop = brake(problem.start_q, np.zeros(6), 2.0, description.acceleration_limits)
    # Closing on the start pose from +x at 0.2 m/s (there in under 1 s), its motion well known.
    closing = ScenePrediction((ObstaclePrediction(0, True, 2.0, np.array([0.8, 0.25, 0.5]), np.array([-0.2, 0.0, 0.0]),
                                                  0.003, 0.005, 0.4, 0.02, 0.01, 3.0),))
    queries = {}
    for coarseness in (1.0, 2.0):
        dut = _dut(setting, ranking_coarseness=coarseness)
        prefix = dut._checker.hold(stop.stop_q, 2.0, 2.0)
        before = dut._checker.queries
        segments, safe, _ = dut._retreat(stop, prefix, closing, problem.start_q)
        queries[coarseness] = dut._checker.queries - before
        assert safe, coarseness
        full = SpaceTimeChecker(problem.world)  # a fresh checker: no cache, full resolution
        motion = full.sample(JointCommandTrajectory(segments), stop.stop_time_s,
                             segments[-1].t1 + dut._settings.hold_horizon_s)
        assert full.first_conflict(motion, closing, dut._settings.react_margin_m) is None
        assert np.max(np.abs(segments[-1].q_hold - problem.start_q)) > 0.1  # away from where it closes in
    assert queries[2.0] < queries[1.0]


def test_refuges_that_the_wide_prediction_reaches_alike_are_told_apart_by_the_best_guess(setting):
    # An obstacle first seen 0.6 m off, its velocity not known (its prediction ~1 m wide a
    # second ahead), its best guess heading through the goal pose and on into the start pose
    # where the arm is parked. That radius reaches most refuges in the same tenth of a second,
    # on whichever side of the guess they lie: by clear-until alone the first few listed were
    # tried (the cycle poses first), and the arm went where the guess runs. The best guess
    # tells them apart, and the retreat goes to a refuge it does not reach.
    from rmini_drake.predictive.prediction import Trend
    from rmini_drake.predictive.reactions import brake
    _, problem = setting
    description = problem.ik.kinematics.description
    dut = _dut(setting)
    dut._refuges.append(np.array([0.0, np.pi / 2, 1.4, 0.0, np.pi, 0.0]))  # the arm straight up over its base
    checker, settings = dut._checker, dut._settings
    seen_at = np.array([0.5, -0.6, 0.45])
    towards_goal = np.array([0.46, -0.29, 0.43]) - seen_at  # the goal pose's tool point
    towards_goal = 0.5 * towards_goal / np.linalg.norm(towards_goal)
    towards_goal[2] = 0.0
    unknown = ScenePrediction((dataclasses.replace(
        ObstaclePrediction(0, True, 0.0, seen_at, np.zeros(3), 0.003, 0.3, 1.0, 1.0, 0.01, 3.0),
        trend=Trend(seen_at, towards_goal, np.zeros(3))),))
    poses = [problem.start_q] + dut._refuges
    stop = brake(problem.start_q, np.zeros(6), 0.0, description.acceleration_limits)
    untils = checker.parked_clear_until(poses, 0.0, 2.0 + settings.hold_horizon_s, unknown, settings.react_margin_m,
                                        coarseness=settings.ranking_coarseness, refine=False)
    assert np.isfinite(untils).all()  # nothing is predicted safe
    order = dut._refuge_order(untils, poses, 0.0, unknown)  # no pose preferred
    top = [i for i, key in enumerate(order) if key[0] == max(order)[0]]
    assert len(top) > 4  # more tie than the retreat tries

    def guessed_contact(q):
        return checker.nominal_guess(checker.hold(q, 0.0, settings.nominal_horizon_s), unknown)[0] < np.inf
    assert guessed_contact(problem.start_q)  # staying meets the guess
    segments, safe, _ = dut._retreat(stop, checker.hold(stop.stop_q, 0.0, 0.0), unknown, problem.start_q)
    assert not safe
    assert not guessed_contact(segments[-1].q_hold)
    assert any(np.allclose(segments[-1].q_hold, poses[i]) for i in top)
    # A preferred pose (as _react calls it: a retreat under way, else the origin) counts
    # switch_delay_s longer clear: the origin, clear as long as the rest, is kept, as the
    # ranking keeps a reaction under way (swapped by the noise, the arm braked at every swap).
    kept, _, _ = dut._retreat(stop, checker.hold(stop.stop_q, 0.0, 0.0), unknown, problem.start_q,
                              preferred=problem.start_q)
    np.testing.assert_allclose(kept[-1].q_hold, problem.start_q)


def test_a_surprise_heading_for_an_arm_at_rest_is_ranked_and_one_passing_by_is_waited_out(setting):
    # An obstacle whose motion is not known well (a second ahead it may be anywhere within
    # 2 m) dropping onto the arm at rest at the start pose: a surprise. "Stay the course until
    # the motion is known" left an arm that had stopped in a falling sphere's way under it
    # until it was hit. Its best guess (the predicted centres) reaches the arm within the
    # reaction horizon, so the options are ranked now (a reaction is recorded). The same
    # obstacle passing beside the arm (its best guess misses) is waited out, as before: a
    # surprise's ranking means little.
    from rmini_drake.predictive.planner import SURPRISE_RADIUS_M
    _, problem = setting
    q = problem.start_q
    for velocity, heading_in in (([0.0, 0.0, -1.0], True), ([0.0, 1.0, 0.0], False)):
        dut = _dut(setting)
        checker, settings = dut._checker, dut._settings
        moving = ScenePrediction((ObstaclePrediction(0, True, 0.0, np.array([0.43, 0.25, 1.7]), np.array(velocity),
                                                     0.003, 0.2, 3.0, 3.0, 0.01, 3.0),))
        conflict = checker.first_conflict(checker.hold(q, 0.0, 1.0), moving, settings.react_margin_m)
        assert conflict is not None
        _, radii = moving.at([settings.react_horizon_s])
        assert radii[0][0] > SURPRISE_RADIUS_M and dut._surprised(0.0, moving, q, conflict)
        assert checker.nominal_contact(checker.hold(q, 0.0, settings.react_horizon_s), moving) == heading_in
        _run(dut, moving, 0.01)
        ranked = [kind for _, kind, _ in dut.metrics.events]
        assert (ranked[:1] in (["unsafe_retreat"], ["unsafe_stop"], ["keep"], ["retreat"])) == heading_in, ranked


def test_a_surprise_that_every_option_meets_on_its_best_guess_leaves_the_arm_at_rest_where_it_is(setting):
    # The demo's cylinder 60 ms after its first turn toward the arm, parked at the start pose
    # (the estimate of that run, its motion not known yet: a second ahead it may be anywhere
    # within metres). Its trend (accelerating at 6.4 m/s^2 toward the arm) runs on through the
    # pose it really turns 2 cm short of, and through every refuge, so staying and every
    # retreat meet it on the guess. The ranking picked the move whose guessed contact came
    # later, by intrusions into a prediction that wide, and the arm fled its safe parked pose
    # into the swing. It stays. (Decided with a 0.1 s reaction guess, as under load: the
    # retreat then ranked first; with other guesses stopping ranked first, at rest that is staying.)
    from rmini_drake.predictive.prediction import Trend
    _, problem = setting
    q = problem.start_q
    dut = _dut(setting, fixed_latency_s=0.1)
    swing = ScenePrediction((ObstaclePrediction(
        0, True, -0.06, np.array([1.70827, 0.00833, 0.49737]), np.array([0.58825, 0.11416, -0.00288]),
        0.00427, 0.13757, 2.72618, 10.61725, 0.01282, 3.0,
        trend=Trend(np.array([1.71048, 0.00628, 0.49719]), np.array([0.52522, 0.07189, -0.02552]),
                    np.array([-6.38063, 0.26128, -0.13804]))),))
    checker, settings = dut._checker, dut._settings
    conflict = checker.first_conflict(checker.hold(q, 0.0, 1.0), swing, settings.react_margin_m)
    assert conflict is not None and dut._surprised(0.0, swing, q, conflict)
    assert checker.nominal_contact(checker.hold(q, 0.0, settings.react_horizon_s), swing)
    simulator = _run(dut, swing, 0.01)
    kinds = [kind for _, kind, _ in dut.metrics.events]
    # Kept, and a leg is still searched for from rest (none found: "wait"). Before, a conflict
    # predicted on the parked arm at every tick left the search unreached, and an arm sat 25 s
    # without one (h2_lunge_at_start).
    assert kinds == ["keep", "wait"], kinds
    command = dut.cycle_state(simulator.get_context()).command
    np.testing.assert_allclose(command.final_position, q)
    assert not np.any(command.velocity(0.5))


@pytest.mark.parametrize("before_end_s", [0.5, 0.8, 1.1])
def test_a_surprise_late_in_a_leg_lets_the_leg_finish_rather_than_stop_in_the_obstacles_way(setting, before_end_s):
    # The first leg (start -> goal, across the cylinder's stroke) in flight when the cylinder is
    # first seen: the demo's estimate of its first swing (wide a second ahead; its trend runs on
    # through the goal pose). The leg ends sooner than any way back. Ranked against that guess,
    # the arm was braked to a stop in the stroke at once or a few ticks later (in every one of
    # these cases; in the demo's settings it was hit there in 7 of 48 runs). It finishes the leg.
    from rmini_drake.predictive.prediction import Trend
    _, problem = setting
    dut = _dut(setting, fixed_latency_s=0.1)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position_measured").FixValue(context, np.zeros(6))
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 0.3, context, Simulator(dut, context))
    leg = dut.cycle_state(context)
    assert leg.leg_active
    seen_at = leg.leg_end_s - before_end_s
    simulator.AdvanceTo(seen_at)
    swing = ScenePrediction((ObstaclePrediction(
        0, True, seen_at - 0.06, np.array([1.70827, 0.00833, 0.49737]), np.array([0.58825, 0.11416, -0.00288]),
        0.00427, 0.13757, 2.72618, 10.61725, 0.01282, 3.0,
        trend=Trend(np.array([1.71048, 0.00628, 0.49719]), np.array([0.52522, 0.07189, -0.02552]),
                    np.array([-6.38063, 0.26128, -0.13804]))),))
    _run(dut, swing, seen_at + 0.1, context, simulator)
    state = dut.cycle_state(context)
    kinds = [kind for _, kind, _ in dut.metrics.events]
    assert kinds == ["keep"] and "finishing the leg" in dut.metrics.events[0][2], dut.metrics.events
    assert state.leg_active and state.command is leg.command
    np.testing.assert_allclose(state.command.final_position, problem.goal_q)


def _falling_onto(position, made_at, *, velocity=(0.0, 0.0, -0.8)):
    """An obstacle of unknown motion (a second ahead it may be anywhere within ~2 m: a surprise)
    coming down onto `position` from 0.75 m above it: its best guess reaches there within a second."""
    above = np.asarray(position, float) + np.array([0.0, 0.0, 0.75])
    return ScenePrediction((ObstaclePrediction(0, True, made_at, above, np.array(velocity, float),
                                               0.003, 0.2, 3.0, 3.0, 0.01, 3.0),))


@pytest.fixture(scope="module")
def sphere_setting():
    return sphere_scene(0.08)


def test_a_surprise_does_not_send_the_arm_back_where_the_best_guess_has_the_obstacle_go(sphere_setting):
    # Mid-leg, a sphere of unknown motion comes down onto the start pose, where the arm last
    # rested. "Go back where the arm last came to rest" sent the arm back toward it (and a tick
    # later, re-ranked, stopped it half-way: a sphere swinging down onto the goal pose hit an arm
    # so stopped). Now the best guess vetoes going back and the options are ranked: the leg,
    # heading away, goes on. The same sphere coming down 0.6 m beside the start pose: back there.
    _, problem = sphere_setting
    for falling_on_start in (True, False):
        dut = _dut(sphere_setting)
        simulator = _run(dut, ScenePrediction.nothing_seen(1), 1.0)
        state = dut.cycle_state(simulator.get_context())
        assert state.leg_active and np.allclose(state.origin_q, problem.start_q)
        where = [0.43, 0.25, 0.42] if falling_on_start else [0.43, 0.85, 0.42]
        _run(dut, _falling_onto(where, 1.0), 1.05, simulator=simulator)
        after = dut.cycle_state(simulator.get_context()).command
        kinds = [kind for _, kind, _ in dut.metrics.events]
        assert kinds, "the conflict should be reacted to"
        if falling_on_start:
            assert set(kinds) == {"keep"}, kinds
            np.testing.assert_allclose(after.final_position, problem.goal_q, atol=1e-6)
        else:
            assert kinds == ["unsafe_retreat"], kinds
            np.testing.assert_allclose(after.final_position, problem.start_q, atol=1e-6)


def test_a_ranked_reaction_under_way_is_not_swapped_tick_to_tick_by_prediction_noise(sphere_setting):
    # A sphere, its motion known, crossing the path at 0.6 m/s toward the arm mid-leg: nothing is
    # predicted safe and the options are ranked. Measured 5 mm / 2 cm/s noisily at every tick,
    # options that intrude alike swapped with the noise (a retreat, another, then stop, stop,
    # stop: each swap brakes the arm to start the next). A reaction under way is now replaced
    # only by one with switch_gain_m more best-guess clearance.
    rng = np.random.default_rng(1)
    dut = _dut(sphere_setting)
    simulator = _run(dut, ScenePrediction.nothing_seen(1), 1.0)
    p, v = np.array([0.6, -0.6, 0.45]), np.array([0.0, 0.6, 0.0])
    for t in np.arange(1.0, 1.8, 0.02):
        at = p + v * (t - 1.0) + rng.normal(0.0, 0.005, 3)
        measured = ScenePrediction((ObstaclePrediction(0, True, t, at, v + rng.normal(0.0, 0.02, 3),
                                                       0.003, 0.03, 1.0, 1.0, 0.01, 3.0),))
        _run(dut, measured, t + 0.02, simulator=simulator)
    swaps = [kind for _, kind, _ in dut.metrics.events if kind in ("unsafe_retreat", "unsafe_stop", "retreat", "stop")]
    assert 1 <= len(swaps) <= 2, dut.metrics.events


def test_a_parked_arm_stays_while_the_best_guess_does_not_reach_it_within_the_reaction_horizon(sphere_setting):
    # (When nothing predicted-safe can take it away.) A sphere 0.6 m above the start pose
    # falling at 0.8 m/s reaches it in ~0.6 s: leave. Falling at 0.3 m/s it is still 0.2 m
    # above after 1 s: stay, and decide again as it comes (its guess a second on was poor).
    _, problem = sphere_setting
    dut = _dut(sphere_setting)
    q = problem.start_q
    for speed, stays in ((0.8, False), (0.3, True)):
        falling = ScenePrediction((ObstaclePrediction(0, True, 0.0, np.array([0.43, 0.25, 1.02]),
                                                      np.array([0.0, 0.0, -speed]), 0.003, 0.02, 1.0, 1.0,
                                                      0.01, 3.0),))
        assert dut._parked_out_of_the_guess(0.0, True, q, falling) == stays
        assert not dut._parked_out_of_the_guess(0.0, False, q, falling)  # a moving arm is ranked


def test_a_parked_arm_that_the_best_guess_runs_into_dodges_a_short_way_off_its_path(sphere_setting, monkeypatch):
    # r4_08 (tools/random_motions.py seed 2028): a sphere coming straight at the arm parked at
    # the start pose at 0.5 m/s, seen 1.2 s ahead, its reach a second on wide (it turns at
    # random corners). Nothing is predicted safe, and the guess met or grazed every option
    # (staying, stopping, a refuge 2-4 s away): the arm stayed and was hit. It now dodges: a
    # move of at most half a radian, under a second, that the guess misses.
    _, problem = sphere_setting
    q = problem.start_q
    dut = _dut(sphere_setting)
    away = np.array([0.82, 0.28, 0.42]) / np.linalg.norm([0.82, 0.28, 0.42])
    from rmini_drake.predictive.prediction import Trend
    at = np.array([0.43, 0.25, 0.42]) + 0.6 * away
    steady = Trend(at, -0.5 * away, np.zeros(3))  # straight on, unaccelerated
    coming = ScenePrediction((ObstaclePrediction(0, True, 0.0, at, -0.5 * away, 0.003, 0.05, 3.0, 1.0, 0.01, 3.0,
                                                 trend=steady),))
    checker, settings = dut._checker, dut._settings
    assert checker.first_conflict(checker.hold(q, 0.0, 1.0), coming, settings.react_margin_m) is not None
    assert checker.nominal_contact(checker.hold(q, 0.0, 2.0), coming, 2.0)
    simulator = _run(dut, coming, 0.01)
    reacted = [(kind, detail) for _, kind, detail in dut.metrics.events if kind != "wait"]
    assert reacted and reacted[0][0] == "unsafe_retreat" and "dodge" in reacted[0][1], dut.metrics.events
    command = dut.cycle_state(simulator.get_context()).command
    assert np.linalg.norm(command.final_position - q) <= 0.5 + 1e-9
    assert command.end_time < 1.2
    assert not checker.nominal_contact(checker.sample(command, 0.0, 2.0), coming, 2.0)
    # The same guess accelerating (a swing nearing its turn, which it may make short of the
    # arm): not dodged, though a dodge is there to be had.
    turning = ScenePrediction((dataclasses.replace(coming.obstacles[0], trend=dataclasses.replace(
        steady, acceleration=-2.0 * away)),))
    for bound, dodged in ((planner_module.DODGE_STEADY_ACCEL_MPS2, False), (10.0, True)):
        monkeypatch.setattr(planner_module, "DODGE_STEADY_ACCEL_MPS2", bound)
        dut = _dut(sphere_setting)
        _run(dut, turning, 0.01)
        assert any("dodge" in detail for _, _, detail in dut.metrics.events) == dodged, dut.metrics.events


def _roaming_round_the_start(tracked_s=20.0):
    """A sphere of unknown motion (its reach a second on is metres: every leg and the parked
    arm conflict with it) standing 0.6 m from the arm, whose sweep of the last seconds went
    round the start pose's tool (the random waypoint tracks of r3/r4 that ran into a parked arm
    on their first pass by it), tracked `tracked_s` without repeating."""
    sweep = np.array([0.43, 0.25, 0.42]) + 0.3 * np.array([[1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    return ScenePrediction((ObstaclePrediction(0, True, 0.0, np.array([1.0, 0.0, 0.5]), np.zeros(3), 0.003, 2.0,
                                               0.2, 0.2, 0.01, 3.0, sweep=sweep, tracked_s=tracked_s),))


def test_a_parked_arm_with_no_leg_goes_to_wait_out_of_a_roaming_obstacles_sweep(sphere_setting):
    from rmini_drake.predictive.waiting import sweep_clearance
    _, problem = sphere_setting
    description = problem.ik.kinematics.description
    roams = _roaming_round_the_start()
    dut = _dut(sphere_setting)
    simulator = _run(dut, roams, 0.01)
    moves = [detail for _, kind, detail in dut.metrics.events if kind == "retreat"]
    assert len(moves) == 1 and "roaming obstacle's sweep" in moves[0], dut.metrics.events
    assert "wait" in [kind for _, kind, _ in dut.metrics.events]  # only after a failed leg search
    assert not dut.metrics.reaction_walls  # not a reaction: what the next one assumes it takes is unchanged
    command = dut.cycle_state(simulator.get_context()).command
    here = sweep_clearance(dut._sweep_distances, problem.start_q, roams, [0], covered=True)
    there = sweep_clearance(dut._sweep_distances, command.final_position, roams, [0], covered=True)
    assert here < planner_module.WAIT_SEPARATION_M <= there and there >= here + planner_module.RELOCATE_GAIN_M
    times, q = _samples(command, 0.0, command.end_time + 0.1)
    np.testing.assert_allclose(q[0], problem.start_q)
    _assert_within_limits(times, q, description)
    assert problem.world.edge_free(problem.start_q, command.final_position)
    # Once there it stays (searching for legs from there), not bouncing back.
    _run(dut, roams, command.end_time + 2.5, simulator=simulator)
    assert len([kind for _, kind, _ in dut.metrics.events if kind == "retreat"]) == 1
    # Not roaming yet (tracked less than ROAMING_AFTER_S), or the mode's key off: the arm stays.
    for not_moved in (_dut(sphere_setting), _dut(sphere_setting, wait_out_of_sweeps=False)):
        prediction = _roaming_round_the_start(tracked_s=3.0) if not_moved._settings.wait_out_of_sweeps else roams
        simulator = _run(not_moved, prediction, 0.5)
        np.testing.assert_allclose(not_moved.cycle_state(simulator.get_context()).command.final_position,
                                   problem.start_q)


def test_a_path_timed_again_is_remembered_not_re_timed(setting, monkeypatch):
    from rmini_drake.systems import cycle_space_planner
    scenario, problem = setting
    legs = make_predictive_leg_planner(scenario, problem)
    calls = []
    real = cycle_space_planner.time_leg
    monkeypatch.setattr(cycle_space_planner, "time_leg", lambda *a, **k: calls.append(a[1]) or real(*a, **k))
    path = np.array([problem.start_q, problem.goal_q])
    first = legs.time_path(path, 0.0)
    again = legs.time_path(path.copy(), 0.0)
    assert calls == [0.0]  # timed once
    assert again.duration_s == first.duration_s and again.trajectory[0].trajectory is first.trajectory[0].trajectory
    again.trajectory.append("a caller's own list")
    assert len(legs.time_path(path, 0.0).trajectory) == len(first.trajectory)
    later = legs.time_path(path, 1.0)  # another start time is its own timing
    assert calls == [0.0, 1.0] and later.trajectory[0].t0 == pytest.approx(1.0)
    other = legs.time_path(np.array([problem.start_q, (problem.start_q + problem.goal_q) / 2]), 0.0)
    assert len(calls) == 3 and other.duration_s < first.duration_s
