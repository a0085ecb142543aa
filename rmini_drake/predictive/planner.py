"""PredictiveCyclePlanner: the cycle kept going among moving obstacles, re-checked at >= 50 Hz.

The system's only knowledge of obstacles is the estimator's `prediction` port (wired from
the ObstacleSensor's measurements): it never sees a scripted motion or a true pose.

Every tick (`recheck_period_s`, 20 ms by default) it re-checks the committed command over
the rest of the leg plus `hold_horizon_s` of parking at its end against the latest
prediction (`spacetime`), with `react_margin_m`:

* no predicted conflict: the leg runs; at its end (or after a wait) the next leg starts;
* a predicted conflict: react, in this order of preference, each checked against the
  prediction before it is committed:
    1. replan: brake to a stop along the path, then a new leg from there to the same target
       (start delayed if that helps);
    2. stop: brake and stay, if staying there is predicted safe for `hold_horizon_s`;
    3. retreat: brake, then go (at the arm's full limits) to the refuge pose whose
       predicted clearance is largest;
  and when nothing is predicted safe, the retreat with the largest predicted slack.

A leg start (arm at rest) is a space-time search: candidate paths (the path planned
against the static scene, cached; the path planned around the obstacles' predicted
positions) each timed with Toppra, and start delays from 0 to `max_wait_s`; the earliest
arrival whose whole motion, the wait before it and `hold_horizon_s` of parking after it (one
whole period of a motion learnt periodic: `park_through_period`) keep `accept_margin_m` beyond
the predicted occupancy is committed. A target such a motion comes back to is still visited
between its passes when the next leg can leave it, clear, before the obstacle returns
(`visit_between_passes`); when that next leg has no way out either (both targets in the
sweep), it goes on from the target to a refuge the motion does not reach, committed with
the leg (`exit_to_refuge`). When a leg start finds nothing and the arm is parked in the sweep of
an obstacle that roams (tracked a while, no period learnt: it may turn onto the arm with no
time to react), the arm goes to wait at a refuge out of that sweep (`wait_out_of_sweeps`,
waiting.py). Legs accept with a larger
margin than the re-check reacts at, so a committed leg is not replaced at once.

Latency is charged: a decision made at t takes effect at t + latency (the measured wall
time of the tick, or the fixed latency); the old command runs until then, and the new
command starts from the old command's state at that time (position and velocity
continuous). A decision that took longer than it assumed is replaced by a plain brake,
except a leg start's: the leg it found is checked again for a start after the time spent,
and goes if it is still clear; and a retreat's: from rest, and during a leg, the retreat
re-timed from the late brake goes if it stays predicted-clear longer than staying would
(no shorter, in a leg: a brake ends mid-path, in the way the conflict was predicted on).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from rmini_drake.bounded_cache import NewestFirstMemo
from rmini_drake.planning.leg_trajectory import JointCommandTrajectory, TimedSegment
from rmini_drake.predictive.dodge import dodge_segments
from rmini_drake.predictive.estimator import REGION_VOXEL_M
from rmini_drake.predictive.prediction import ScenePrediction
from rmini_drake.predictive.reactions import brake, straight_segments
from rmini_drake.predictive.spacetime import MAX_SAMPLE_MOTION_M, SampledMotion, SpaceTimeChecker
from rmini_drake.predictive.step_out import step_out_pose
from rmini_drake.predictive.waiting import SweepDistances, roaming, sweep_clearance
from rmini_drake.systems.cycle_space_planner import LegPlanner, LegRecord

SURPRISE_RADIUS_M = 0.5  # a prediction this wide a reaction horizon ahead foresees nothing useful
FORESEEN_RADIUS_M = 0.25  # ... but a conflict predicted this tightly, when it comes, is foreseen all the same
FORESEEN_LEAD_S = 0.1  # ... if it comes no sooner than this: one upon the arm already says nothing of the motion
END_GHOST_MARGIN_M = 0.005  # what a route keeps from a ghost that its own start or goal pose is near
RECHECK_CACHE_LIMIT = 20000  # distances kept for the re-check of one command (then it starts afresh)
STEP_OUT_SEED = 0  # step_out_pose's directions (a fixed seed: the same route for the same sweep)
STUCK_SEARCH_S = 2.0  # a parked arm with a conflict predicted on it still searches for a leg this often
DODGE_SEED = 1  # dodge_segments' directions, with the time the dodge starts
DODGE_STEADY_ACCEL_MPS2 = 1.5  # a best guess accelerating more than this is not dodged (see _steady)
REGION_ATTEMPTS = 4  # routes around the sweep planned per (start, target, sweep); the quickest is kept
# Refuges tied on clear-until (nothing predicted safe) are told apart by their clearance from
# the best guess up to this (_refuge_order): what a 1.5 m/s obstacle covers in 0.2 s.
REFUGE_GUESS_CEILING_M = 0.3
EXIT_TRIES = 4  # refuges (the quickest reached first) an exit from a target visited between passes tries
MAX_PARK_HORIZON_S = 10.0  # a longer period is not waited through at a target (park_through_period)
WAY_OUT_SLACK_S = 0.5  # a way out from a target between passes must also work when it leaves this much later
LATE_JUDGE_S = 0.05  # a late retreat from rest is judged again within this, and leaves after it
# A parked arm this near a roaming obstacle's sweep (its geometry at any of the cells it
# visited lately; waiting.py) waits at a refuge RELOCATE_GAIN_M farther from it, judged within
# RELOCATE_JUDGE_S. 0.15 m: what a 1.5 m/s obstacle covers in 0.1 s, the warning a turn gives.
WAIT_SEPARATION_M = 0.15
RELOCATE_GAIN_M = 0.1
RELOCATE_JUDGE_S = 0.05
RELOCATE_TRIES = 5  # refuges judged at most per relocation
# ... and measured at most this often: a sweep's cover is ~150-300 poses of the obstacle, 50 ms
# of queries per arm pose here, and failed leg searches come every few tenths of a second.
RELOCATE_CHECK_S = 1.0


@dataclass(frozen=True)
class PredictiveSettings:
    recheck_period_s: float = 0.02  # 50 Hz
    # The committed command is re-checked on samples this many times as far apart as a leg is
    # accepted on (0.5: twice as fine). Finer samples carry smaller between-samples allowances,
    # so fewer fail by the allowance alone and need refining (each refinement a fresh set of
    # predicted centres and queries): the re-check's median halved on the demo's run, its
    # p95 about the same (rmini_drake.benchmarks.recheck_ab); as sound at any resolution.
    recheck_coarseness: float = 0.5
    # Beyond the reaction horizon (where a conflict is only watched) the re-check keeps every
    # this-many-th of those samples, each carrying the summed arm motion of the samples it
    # skips (sound: a bound on any arm point's motion between the two it keeps). Most of the
    # slowest re-checks walked a waiting leg's 10-15 s to a watched conflict.
    recheck_far_stride: int = 4
    hold_horizon_s: float = 1.0  # a parked arm must stay predicted-clear this long
    # ... and a leg's target, while some obstacle's motion is learnt periodic, for one whole
    # period (at most MAX_PARK_HORIZON_S): a pose inside its sweep is hit when it comes back,
    # and the way out may be blocked by then.
    park_through_period: bool = True
    # ... unless the next leg can leave it, clear, before the obstacle comes back (it is then
    # visited between passes; checked when the leg to it is accepted, from rest only).
    visit_between_passes: bool = True
    # ... or, when the next leg cannot (its own target inside the sweep too), if the arm can
    # leave the target, clear, for a refuge that stays clear through the period: the leg is
    # committed with that exit after it (a cylinder sweeping through both poses: no leg at all).
    exit_to_refuge: bool = True
    way_out_budget_s: float = 0.15  # wall time one leg-start search may spend checking ways out
    react_horizon_s: float = 1.0  # predicted conflicts closer than this in time are reacted to now
    fallback_bucket_s: float = 0.25  # when nothing is safe, clear-until times this close count as equal
    # When nothing is safe, options are ranked first by the best guess (the obstacles following
    # their nominal centres, no radius) over this horizon: no contact first, by clearance in
    # steps of nominal_step_m up to nominal_ceiling_m (beyond it, equal); then by how late the
    # contact comes (fallback_bucket_s steps). A reaction under way is replaced only by an
    # option that avoids a contact it makes, or keeps switch_gain_m more clearance, or meets
    # its contact switch_delay_s later, or intrudes switch_near_mm_s less within urgent_s.
    nominal_horizon_s: float = 2.0
    nominal_step_m: float = 0.01
    nominal_ceiling_m: float = 0.1
    switch_gain_m: float = 0.03
    switch_delay_s: float = 0.5
    switch_near_mm_s: float = 20.0
    keep_cooldown_s: float = 0.1  # after "keep the current command", re-rank no sooner than this
    search_budget_s: float = 0.05  # wall time the start-delay search of one candidate path may take
    urgent_s: float = 0.4  # a conflict closer than this skips replanning: brake, stop or retreat at once
    max_wait_s: float = 3.0  # latest start delay a leg may choose
    wait_step_s: float = 0.1
    accept_margin_m: float = 0.03  # a new leg keeps this beyond the predicted occupancy
    # ... except within this (any arm point's distance) of its start or end pose, where it
    # grows from react_margin_m (an arm nearly at a pose needs what parking there needs).
    # 0: off (the default: it bought no legs/min and cost clearance, README).
    accept_taper_m: float = 0.0
    react_margin_m: float = 0.005  # the committed command is replaced below this
    retry_delay_s: float = 0.1
    refuge_count: int = 24
    # Refuges, and the reactions to a conflict nothing avoids, are ranked on motions sampled
    # this many times more coarsely than they are checked (each sample still keeps half its
    # neighbours' motion; near misses are not refined: a clear-until time within a coarse
    # sample of the full check's). Safety is still decided at full resolution: the best
    # refuges' retreats, and whatever is committed as predicted-safe. 1: rank at full
    # resolution, refining near misses (before; scoring and ranking were 3/4 of a reaction's
    # time: rmini_drake.benchmarks.reaction_ab).
    ranking_coarseness: float = 2.0
    brake_acceleration_fraction: float = 0.9  # of the model's full acceleration limits
    # The arm farther than this behind the command (0: never checked): hold where it is. On
    # the arm a tick longer than the driver's command expiry stops it while the diagram's
    # clock catches up and the command runs on; the hold keeps the gap under the driver's jump
    # threshold (0.3 rad), which would otherwise latch.
    max_tracking_error_rad: float = 0.0
    # After a failed leg search, an arm parked in a roaming obstacle's sweep goes to wait out
    # of it (_wait_elsewhere): an obstacle that turns at random gives a parked arm in its path
    # 0.1-0.4 s of warning, too little to move away.
    wait_out_of_sweeps: bool = True


@dataclass
class ModeMetrics:
    """Append-only record of the mode's work (what summary.json reports)."""

    recheck_walls: list = field(default_factory=list)
    rechecks_reused: int = 0  # ticks whose re-check was already proved by the last one (same prediction)
    replan_walls: list = field(default_factory=list)
    reaction_walls: list = field(default_factory=list)  # the reactions among them
    events: list = field(default_factory=list)  # (t, kind, detail)
    wall_total_s: float = 0.0
    replans: int = 0
    retreats: int = 0
    stops: int = 0
    perception_hold_s: float = 0.0  # time a leg start waited for perception_ok
    tracking_stops: int = 0  # holds where the arm was, when it fell max_tracking_error_rad behind
    perception_holding: bool = False

    def __deepcopy__(self, memo):
        return self  # an append-only log shared across Drake's copies of the state


@dataclass(frozen=True)
class PredictiveState:
    command: JointCommandTrajectory
    leg_end_s: float
    next_target: int
    leg_active: bool
    retry_at_s: float = 0.0
    legs_completed: int = 0
    legs_failed: int = 0
    log: tuple = ()
    stopped_since_s: float | None = None  # at rest and waiting since (None: moving or leg running)
    # Where the arm was last at rest (a leg's start or target, a refuge, a stop): the first refuge.
    origin_q: np.ndarray | None = None

    def __deepcopy__(self, memo):
        return self


@dataclass(frozen=True)
class _Candidate:
    segments: list  # leg segments relative to the leg's start (t0 = 0)
    duration_s: float
    motion: SampledMotion  # leg samples relative to its start
    path_length_rad: float
    waypoints: int
    reason: str
    margins: np.ndarray  # per motion sample: what it keeps beyond the predicted occupancy to be accepted


def _shift(segments, dt):
    return [dataclasses.replace(s, t0=s.t0 + dt, t1=s.t1 + dt) for s in segments]


def _tried_first(order: list, motion: SampledMotion, conflict) -> list:
    """The sample indices to check first next time (SpaceTimeChecker.first_conflict's `order`):
    the one where this motion failed, then the last few that did."""
    k = int(np.searchsorted(motion.times, conflict.time_s))
    return [k] + [i for i in order if i != k][:4]


def _with_ends(path: np.ndarray, poses) -> np.ndarray:
    """path from a stepped-out pose to another, with the poses it stepped out from at its ends."""
    path = [np.asarray(q) for q in path]
    if not np.allclose(path[0], poses[0]):
        path = [np.asarray(poses[0])] + path
    if not np.allclose(path[-1], poses[1]):
        path = path + [np.asarray(poses[1])]
    return np.array(path)


def _truncate(command: JointCommandTrajectory, t: float) -> list:
    """The command's segments up to time t (what already runs stays as it is)."""
    kept = []
    for s in command.segments:
        if s.t0 >= t - 1e-12 and kept:
            break
        kept.append(dataclasses.replace(s, t1=min(s.t1, t)) if s.t1 > t else s)
    return [s for s in kept if s.t1 >= t - 10.0] or [TimedSegment(t, t, None, command.value(t))]


def _same_pose(q, other) -> bool:
    return other is not None and bool(np.allclose(q, other))


def _steady(prediction: ScenePrediction) -> bool:
    """Every obstacle seen moves nearly straight at a steady speed (its trend's acceleration
    within DODGE_STEADY_ACCEL_MPS2): a best guess worth dodging. An accelerating guess is not
    (the paper's cylinder nearing its turn, 2 cm short of the parked start pose, is guessed to
    plunge on through it: dodging it left the safe pose, and kept 4.5 mm instead of 2.1 cm)."""
    return all(o.trend is not None and float(np.linalg.norm(o.trend.acceleration)) <= DODGE_STEADY_ACCEL_MPS2
               for o in prediction.obstacles if o.present)


class PredictiveCyclePlanner(LeafSystem):
    """The predictive mode's cycle-space planner and safety monitor/reactor.

    .. pydrake_system::

        name: predictive_cycle_planner
        input_ports:
        - position_measured  (6)
        - obstacle_prediction  (abstract ScenePrediction, from ObstacleEstimator)
        - perception_ok  (1; optional: unconnected is 1. 0 (a stale or absent tracker): no leg starts)
        output_ports:
        - command_trajectory  (abstract JointCommandTrajectory)
        - cycle_status  ([legs_completed, legs_failed, legs_started, leg_active])
        - mode_status  ([replans, retreats, stops, stopped (0/1)])

    State: one abstract PredictiveState, updated every `settings.recheck_period_s`.
    While `perception_ok` is 0 the planner holds where it is (a running leg is still
    re-checked and reacted to) and records a "perception_hold" event when the hold begins
    (`ModeMetrics.perception_hold_s`: how long legs waited for it).
    """

    def __init__(self, *, leg_planner: LegPlanner, checker: SpaceTimeChecker, targets: list, q_initial,
                 obstacle_count: int, full_velocity_limit, full_acceleration_limit, refuges: list,
                 latency_model: str, fixed_latency_s: float, settings: PredictiveSettings = PredictiveSettings(),
                 first_target: int = 1, region_planner=None, start_path=None):
        super().__init__()
        self.set_name("predictive_cycle_planner")
        self._legs = leg_planner
        self._checker = checker
        self._targets = list(targets)
        self._settings = settings
        self._latency_model = latency_model
        self._fixed_latency = fixed_latency_s
        self._full_v = np.asarray(full_velocity_limit, dtype=float)
        self._brake_a = settings.brake_acceleration_fraction * np.asarray(full_acceleration_limit, dtype=float)
        self._refuges = [np.asarray(q, dtype=float) for q in refuges]
        self._static_cache = NewestFirstMemo(256)  # reactions add a start per stop point
        self._region_planner = region_planner  # a MotionPlanner whose world holds REGION_POINTS ghosts per obstacle
        self._region_cache = NewestFirstMemo(64)
        self._exit_cache = NewestFirstMemo(16)  # ways out of a target to the refuges (_exits_from)
        self._recheck_command = None  # the command whose samples _recheck_motion holds (a cache)
        self._recheck_motion = None
        # (command, prediction) whose re-check last found the rest of the command clear.
        self._proved_clear = (None, None)
        self._recheck_cache: dict = {}
        # After "nothing is better than the current command", conflicts are not re-ranked for
        # keep_cooldown_s (a cache of a decision, not dynamics: it only saves compute).
        self._quiet_until = -np.inf
        self._last_leg_search_s = -np.inf  # when _start_leg last searched
        self._sweep_distances = SweepDistances(checker)
        self._last_relocation_check_s = -np.inf  # when _wait_elsewhere last measured a sweep
        self.metrics = ModeMetrics()
        self._measured = self.DeclareVectorInputPort("position_measured", 6)
        self._prediction = self.DeclareAbstractInputPort(
            "obstacle_prediction", AbstractValue.Make(ScenePrediction.nothing_seen(obstacle_count)))
        initial = PredictiveState(command=JointCommandTrajectory.hold(q_initial, 0.0), leg_end_s=0.0,
                                  next_target=first_target % len(self._targets), leg_active=False,
                                  stopped_since_s=0.0)
        if start_path is not None:  # followed from t = 0 (out of the clearance margin); legs start at its end
            segments = straight_segments(start_path, 0.0, leg_planner.velocity_limit, leg_planner.acceleration_limit)
            initial = dataclasses.replace(initial, command=JointCommandTrajectory(segments),
                                          retry_at_s=segments[-1].t1, stopped_since_s=segments[-1].t1)
        self._state = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclareAbstractOutputPort("command_trajectory",
                                       lambda: AbstractValue.Make(JointCommandTrajectory.hold(q_initial, 0.0)),
                                       self._calc_command, prerequisites_of_calc={self.xa_ticket()})
        self.DeclareVectorOutputPort("cycle_status", 4, self._calc_status, prerequisites_of_calc={self.xa_ticket()})
        self.DeclareVectorOutputPort("mode_status", 4, self._calc_mode_status, prerequisites_of_calc={self.xa_ticket()})
        self._perception_ok = self.DeclareVectorInputPort("perception_ok", 1)
        self.DeclarePeriodicUnrestrictedUpdateEvent(settings.recheck_period_s, 0.0, self._update)

    # -- outputs -------------------------------------------------------------------------
    def cycle_state(self, context) -> PredictiveState:
        return context.get_abstract_state(self._state).get_value()

    def _calc_command(self, context, output):
        output.set_value(self.cycle_state(context).command)

    def _calc_status(self, context, output):
        s = self.cycle_state(context)
        output.SetFromVector([s.legs_completed, s.legs_failed, len(s.log), 1.0 if s.leg_active else 0.0])

    def _calc_mode_status(self, context, output):
        s, m = self.cycle_state(context), self.metrics
        output.SetFromVector([m.replans, m.retreats, m.stops, 0.0 if s.stopped_since_s is None else 1.0])

    # -- the tick ------------------------------------------------------------------------
    def _latency(self, wall: float) -> float:
        return self._fixed_latency if self._latency_model == "fixed" else wall

    def _reaction_guess(self) -> float:
        """What a reaction assumes it will take: the slowest of the recent reactions, with room."""
        if self._latency_model == "fixed":
            return self._fixed_latency
        recent = self.metrics.reaction_walls[-20:]
        return max(0.02, 1.2 * max(recent)) if recent else 0.1

    def _guess(self, walls: list) -> float:
        """The latency a decision assumes before it is made (a short guess costs a retry)."""
        if self._latency_model == "fixed":
            return self._fixed_latency
        # A guess that proves short only costs a retry next tick, so the typical wall time
        # (not the tail) is what every leg start pays.
        recent = walls[-20:]
        return max(0.02, 1.5 * float(np.median(recent))) if recent else 0.05

    def _update(self, context, state):
        began = time.perf_counter()
        t = context.get_time()
        s = self.cycle_state(context)
        prediction = self._prediction.Eval(context)
        settings = self._settings
        if settings.max_tracking_error_rad > 0:
            measured = np.asarray(self._measured.Eval(context), dtype=float)
            error = float(np.max(np.abs(s.command.value(t) - measured)))
            if error > settings.max_tracking_error_rad:
                self.metrics.tracking_stops += 1
                self.metrics.events.append((t, "tracking_stop", f"the arm is {error:.2f} rad from the command: "
                                            "holding where it is"))
                state.get_mutable_abstract_state(self._state).set_value(dataclasses.replace(
                    s, command=JointCommandTrajectory.hold(measured, t), leg_active=False,
                    retry_at_s=t + settings.retry_delay_s,
                    stopped_since_s=t if s.stopped_since_s is None else s.stopped_since_s))
                return
        conflict = self._recheck(t, s.command, prediction)
        self.metrics.recheck_walls.append(time.perf_counter() - began)
        new = None
        if t + 1e-9 >= s.command.end_time and (s.origin_q is None
                                                or not np.array_equal(s.origin_q, s.command.final_position)):
            # At rest where the command ended (a leg's target, a refuge, a stop): that is where
            # a surprise sends it back to, not where it was before, on the far side of
            # whatever it has just crossed.
            s = new = dataclasses.replace(s, origin_q=s.command.final_position.copy())
        if s.leg_active and t + 1e-9 >= s.leg_end_s:  # the leg ran to its end: the arm is at its target
            # (A leg committed with an exit to a refuge runs on there: the next leg starts from it.)
            s = dataclasses.replace(s, leg_active=False, legs_completed=s.legs_completed + 1,
                                    next_target=(s.next_target + 1) % len(self._targets),
                                    retry_at_s=max(t, s.command.end_time), stopped_since_s=t)
            new = s
        # A quiet period (a retreat running to its refuge, or "keep" just decided) holds off
        # re-ranking, except for a conflict closer than urgent_s: a retreat that was the
        # least bad when chosen is not followed into the obstacle.
        quiet = t < self._quiet_until and not (conflict is not None and conflict.time_s - t <= settings.urgent_s)
        reacted = None
        if conflict is not None and conflict.time_s - t <= settings.react_horizon_s and not quiet:
            reacted = self._react(t, s, prediction, began, conflict)
            new = reacted or new
        watched = conflict is None or conflict.time_s - t > settings.react_horizon_s or quiet
        if reacted is None and not s.leg_active and t + 1e-9 >= s.retry_at_s and (
                watched or self._at_rest(t, s) and t - self._last_leg_search_s >= STUCK_SEARCH_S):
            # At rest (a conflict beyond the reaction horizon is only watched: it is re-checked
            # next tick with fresher data): try to start the next leg, if perception is live.
            # Also when a conflict has been predicted on the parked arm, and no reaction taken
            # (none predicted safe, staying intrudes least), since the last search STUCK_SEARCH_S
            # ago: a leg found is predicted clear, and without this the arm sat 25 s without a
            # single search (h2_lunge_at_start). Not at every tick: each failed search is charged
            # as latency, and the next retry waits for it.
            if self._perception_live(context, t):
                new = self._start_leg(t, s, prediction, began)
        self.metrics.wall_total_s += time.perf_counter() - began
        if new is not None:
            state.get_mutable_abstract_state(self._state).set_value(new)

    @staticmethod
    def _at_rest(t: float, s: PredictiveState) -> bool:
        """The command has ended and holds still: the arm is parked (a target, a refuge, a stop)."""
        return t >= s.command.end_time and not np.any(s.command.velocity(t))

    def _perception_live(self, context, t: float) -> bool:
        """perception_ok (1 when unconnected); a hold is logged when it begins and timed while it lasts."""
        ok = not self._perception_ok.HasValue(context) or self._perception_ok.Eval(context)[0] > 0.5
        m = self.metrics
        if not ok:
            if not m.perception_holding:
                m.events.append((t, "perception_hold", "no fresh obstacle measurements: holding, no leg starts"))
            m.perception_hold_s += self._settings.recheck_period_s
        elif m.perception_holding:
            m.events.append((t, "perception_live", "fresh obstacle measurements again"))
        m.perception_holding = not ok
        return ok

    def _recheck(self, t: float, command: JointCommandTrajectory, prediction):
        """The committed command from t to its end, then `hold_horizon_s` parked, against the
        prediction with react_margin. The command is sampled once when committed, so successive
        ticks check the same joint samples and reuse their distances where the prediction
        moved too little to matter (the Lipschitz bound in SpaceTimeChecker)."""
        # No new measurement since the last tick (the same prediction object) and the same
        # command still moving: the last re-check proved every sample from its tick on clear,
        # and what lies between samples with them (the between-samples allowance), so the
        # rest of the command from t is clear too. (Parked after its end, the hold window
        # slides with the clock: checked again.)
        if self._proved_clear[0] is command and self._proved_clear[1] is prediction \
                and t + 1e-9 < command.end_time:
            self.metrics.rechecks_reused += 1
            return None
        conflict = self._check_rest(t, command, prediction)
        self._proved_clear = (command, prediction) if conflict is None else (None, None)
        return conflict

    def _check_rest(self, t: float, command: JointCommandTrajectory, prediction):
        """_recheck's space-time check itself (see there)."""
        settings = self._settings
        # (While the arm waits, one command is re-checked for many ticks, and the finer samples
        # around its parked end move with the clock: the cache is bounded.)
        if self._recheck_command is not command or len(self._recheck_cache) > RECHECK_CACHE_LIMIT:
            self._recheck_command = command
            self._recheck_motion = self._checker.sample(command, command.start_time, command.end_time,
                                                        coarseness=settings.recheck_coarseness)
            self._recheck_cache = {}
        motion = self._recheck_motion
        first = int(np.searchsorted(motion.times, t + 1e-9))
        horizon_end = t + settings.react_horizon_s
        # The command's samples from t: all of them up to the horizon, then every
        # recheck_far_stride-th (by index along the command, so ticks share their cached
        # distances) and its end.
        n = len(motion.times)
        split = max(first, int(np.searchsorted(motion.times, horizon_end + 1e-9)))
        far = np.arange(split, n)
        far = far[(far % max(1, settings.recheck_far_stride) == 0) | (far == n - 1)]
        kept = np.concatenate([np.arange(first, split), far]).astype(int)
        start = max(command.end_time, t)
        parked = self._checker.hold(command.final_position, start, start + settings.hold_horizon_s,
                                    coarseness=settings.recheck_coarseness)
        now_q = np.asarray(command.value(t), dtype=float)
        times = np.concatenate([[t], motion.times[kept], parked.times[1:]])
        qs = np.vstack([now_q[None, :], motion.qs[kept], np.tile(command.final_position, (len(parked.times) - 1, 1))])
        keys = ["now"] + kept.tolist() + [("parked",)] * (len(parked.times) - 1)  # one pose: one entry bounds them all
        steps = self._checker.arm_steps(qs)
        skips = np.flatnonzero(np.diff(kept) > 1)
        if len(skips):  # across skipped samples: the arm motion of every step between the two kept
            travelled = np.concatenate([[0.0], np.cumsum(motion.arm_step_m)])
            steps[1 + skips] = travelled[kept[skips + 1]] - travelled[kept[skips]]
        self._recheck_cache.pop("now", None)
        # Beyond the reaction horizon a conflict is only watched (see _update), so a near miss
        # there is not refined: it is answered as a conflict, and refined once it comes closer.
        return self._checker.first_conflict(SampledMotion(times, qs, steps, command.value), prediction,
                                            settings.react_margin_m, cache=self._recheck_cache, keys=keys,
                                            refine_until=horizon_end)

    # -- leg start -------------------------------------------------------------------------
    def _timed(self, path, result, *, toppra: bool) -> _Candidate | None:
        """The leg timed from t = 0: Toppra through a spline (cached legs), or straight
        rest-to-rest segments (legs planned on the spot: exact and ~100x cheaper)."""
        timing = None
        if toppra:
            try:
                timing = self._legs.time_path(path, 0.0)
            except RuntimeError:  # Toppra found no parameterisation (a degenerate segment)
                timing = None
        if timing is not None:
            segments, duration = timing.trajectory, timing.duration_s
        else:  # also where Toppra finds no parameterisation
            segments = straight_segments(path, 0.0, self._legs.velocity_limit, self._legs.acceleration_limit)
            duration = segments[-1].t1
        motion = self._checker.sample(JointCommandTrajectory(segments), 0.0, duration)
        return _Candidate(segments, duration, motion, result.path_length_rad, result.waypoints, result.reason,
                          self._accept_margins(motion))

    def _accept_margins(self, motion: SampledMotion) -> np.ndarray:
        """accept_margin_m along the leg, tapering to react_margin_m at its start and end poses."""
        settings = self._settings
        if settings.accept_taper_m <= 0:
            return np.full(len(motion.times), settings.accept_margin_m)
        near_end = np.minimum(self._checker.displacement_from(motion.qs[0], motion.qs),
                              self._checker.displacement_from(motion.qs[-1], motion.qs))
        share = np.clip(near_end / settings.accept_taper_m, 0.0, 1.0)
        return settings.react_margin_m + (settings.accept_margin_m - settings.react_margin_m) * share

    def _candidates(self, q_start, target_index: int, prediction: ScenePrediction, t_ready: float, *,
                    routes: bool):
        """The static-scene path (cached per start and target), then one around the predicted
        obstacles; with `routes` (a leg from rest), and only while nothing direct has fitted,
        the routes around their grown shapes and around their whole sweep. Without `routes` (a
        replan inside a reaction, from a stop point never seen before) the static path is
        timed rest-to-rest: Toppra costs 50-300 ms on a slow machine, charged while the arm
        runs on towards the conflict."""
        target = self._targets[target_index]
        static = self._static_candidate(q_start, target_index, toppra=routes)
        if static is not None:
            yield static
        centres, _ = prediction.at([t_ready])
        if any(c is not None for c in centres[0]):
            result = self._legs.planner.plan(q_start, target, centres[0])
            candidate = self._timed(result.path, result, toppra=False) if result.solved else None
            if candidate is not None:
                yield candidate
        if routes and not self._found_direct:
            inflated = self._inflated_candidate(q_start, target, prediction, t_ready)
            if inflated is not None:
                yield inflated
        if routes and not self._found_direct:
            region = self._region_candidate(q_start, target, prediction)
            if region is not None:
                yield region

    def _static_candidate(self, q_start, target_index: int, *, toppra: bool) -> _Candidate | None:
        """The leg planned against the static scene from q_start to the target, timed (Toppra,
        or rest-to-rest), cached per start, target and timing; None where none is found."""
        def plan_and_time():
            result = self._legs.planner.plan(q_start, self._targets[target_index], None)
            return self._timed(result.path, result, toppra=toppra) if result.solved else None

        return self._static_cache.get((tuple(np.round(q_start, 4)), target_index, toppra), plan_and_time)

    def _inflated_candidate(self, q_start, target, prediction, t_ready: float):
        """A route around each obstacle's predicted place at t_ready grown by what the leg must
        keep from it: the largest (capped) radius over the reaction horizon, plus
        accept_margin and half an arm step between check samples. The snapshot route hugs the
        bare shape, so next to a slow or parked obstacle whose radius is a few centimetres
        or more it never passes the space-time check. Planned on the region planner's world
        (one ghost per obstacle, grown exactly by collision padding); near the leg's ends,
        where the lead time and so the radius is small, the growth stops short of the arm.
        Cached per start, target and placement."""
        if self._region_planner is None:
            return None
        settings = self._settings
        resolution, _ = self._legs.planner.resolve_goal(target, q_start)
        if resolution.q is None:
            return None
        capped = prediction.capped(settings.react_horizon_s)
        centres, radii = capped.at(t_ready + np.linspace(0.0, settings.react_horizon_s, 5))
        ends = np.minimum(self._checker.distances(q_start, centres[0]),
                          self._checker.distances(resolution.q, centres[0]))
        per = self._region_planner.ghosts_per_obstacle
        ghosts, grow = [], []
        for j in range(len(prediction.obstacles)):
            c = centres[0][j]
            g = 0.0
            if c is not None and np.isfinite(radii[0, j]):
                g = float(np.max(radii[:, j])) + settings.accept_margin_m + 0.5 * MAX_SAMPLE_MOTION_M
                g = max(0.0, min(g, float(ends[j]) - 0.005) - self._region_planner.world.settings.margin)
            ghosts += [c] + [None] * (per - 1)
            grow += [g] + [0.0] * (per - 1)
        if all(g is None for g in ghosts):
            return None
        key = ("inflated", tuple(np.round(q_start, 3)), str(target),
               tuple(None if g is None else tuple(np.round(g / 0.03).astype(int)) for g in ghosts),
               tuple(np.round(np.array(grow) / 0.01).astype(int)))

        def plan():
            with self._region_planner.world.moving_padding(grow):
                result = self._region_planner.plan(q_start, resolution.q, ghosts)
            return self._timed(result.path, result, toppra=True) if result.solved else None
        return self._cached_route(key, plan)

    def _region_candidate(self, q_start, target, prediction):
        """A route around everywhere the obstacles have been lately (their whole sweep), cached
        while the sweep stays the same: no timing needed where the obstacle never goes."""
        if self._region_planner is None or not any(p.region is not None for p in prediction.obstacles):
            return None
        ghosts = []
        for p in prediction.obstacles:
            points = [] if p.region is None else list(p.region)
            ghosts += points + [None] * (self._region_planner.ghosts_per_obstacle - len(points))
        key = (tuple(np.round(q_start, 3)), str(target),
               tuple(None if g is None else tuple(np.floor(g / REGION_VOXEL_M).astype(int)) for g in ghosts))

        def plan():
            resolution, _ = self._legs.planner.resolve_goal(target, q_start)
            if resolution.q is None:
                return None
            poses = (q_start, resolution.q)
            world = self._region_planner.world
            touching = [i for i, g in enumerate(ghosts) if g is not None and not self._ghost_free(ghosts, i, poses)]
            # Where the sweep reaches the leg's own start or goal (the cycle poses sit 2 cm from
            # the paper's cylinder at its closest), the route first steps out, straight, to a
            # pose that keeps the full margin, and keeps it from there on (see step_out.py);
            # the space-time check times those end edges round the obstacle.
            ends = [self._stepped_out(q, ghosts) for q in poses] if touching else list(poses)
            if all(e is not None for e in ends):
                solved = [r for r in (self._region_planner.plan(ends[0], ends[1], ghosts)
                                      for _ in range(REGION_ATTEMPTS)) if r.solved]
                solved = [dataclasses.replace(r, path=_with_ends(r.path, poses)) for r in solved]
            else:
                # No pose to step out to: a ghost touching a pose keeps only END_GHOST_MARGIN_M
                # over the whole route (collision padding), and one that touches even then is
                # left out.
                shrunk = END_GHOST_MARGIN_M - world.settings.margin
                with world.moving_padding([shrunk if i in touching else 0.0 for i in range(len(ghosts))]):
                    placed = [None if i in touching and not self._ghost_free(ghosts, i, poses) else g
                              for i, g in enumerate(ghosts)]
                    solved = [r for r in (self._region_planner.plan(q_start, resolution.q, placed)
                                          for _ in range(REGION_ATTEMPTS)) if r.solved]
            if not solved:
                return None
            # Keep the quickest route, ranked by its rest-to-rest timing (~100x cheaper than
            # Toppra, which then times only the one kept).
            legs = self._legs
            best = min(solved, key=lambda r: straight_segments(r.path, 0.0, legs.velocity_limit,
                                                               legs.acceleration_limit)[-1].t1)
            return self._timed(best.path, best, toppra=True)
        return self._cached_route(key, plan)

    def _stepped_out(self, q, ghosts: list):
        """step_out_pose from q on the region world: free of every ghost at the full margin, by
        a straight edge that keeps END_GHOST_MARGIN_M from the ghosts q is that clear of (those
        it touches even then are left out of the edge's check, as of the route's). Seeded: the
        same inputs step out to the same pose."""
        world = self._region_planner.world
        shrunk = END_GHOST_MARGIN_M - world.settings.margin
        touching = [g is not None and not self._ghost_free(ghosts, i, (q,)) for i, g in enumerate(ghosts)]
        padding = [shrunk if t else 0.0 for t in touching]
        with world.moving_padding(padding):
            edge_ghosts = [None if t and not self._ghost_free(ghosts, i, (q,)) else g
                           for i, (g, t) in enumerate(zip(ghosts, touching))]
        limits = self._legs.planner.ik.kinematics.description
        return step_out_pose(world, q, ghosts, edge_ghosts=edge_ghosts, edge_padding=padding,
                             lower=limits.lower_limits, upper=limits.upper_limits,
                             rng=np.random.default_rng(STEP_OUT_SEED))

    def _ghost_free(self, ghosts: list, i: int, poses) -> bool:
        """Ghost i alone is clear of every pose in the region world (at its current padding)."""
        alone = [None] * len(ghosts)
        alone[i] = ghosts[i]
        return all(self._region_planner.world.config_free(q, alone) for q in poses)

    def _cached_route(self, key, plan):
        """plan() (a route on the region planner's world, or None) once per key; the 64 newest are kept."""
        return self._region_cache.get(key, plan)

    def _search(self, q_start, t_now: float, t_ready: float, target_index: int, prediction, prefix_motion=None,
                only: _Candidate | None = None):
        """The earliest-arriving (candidate, delay) whose motion keeps accept_margin, or None.
        only: that candidate alone (one found before, checked again for a later start)."""
        settings = self._settings
        best = None
        self.last_search_failure = None
        full, prediction = prediction, prediction.capped(settings.react_horizon_s)
        self._found_direct = False
        # The simulation waits for this search (and charges it as latency): it stops at its
        # budget with what it has; the routes around grown shapes and the whole sweep are
        # planned only from rest at a parked pose (not inside a reaction), where waiting is safe.
        park_s = self._park_horizon(prediction)
        # Only from rest (a leg start): a reaction's replan is charged while the arm runs on.
        visit = settings.visit_between_passes and prefix_motion is None and park_s > settings.hold_horizon_s
        self.last_search_way_out = None  # s the target stays clear after arrival, when a way out was needed
        self.last_search_exit = None  # (segments from arrival on to a refuge, refuge index), when that is the way out
        way_out_left = settings.way_out_budget_s
        candidates = [only] if only is not None else self._candidates(q_start, target_index, full, t_ready,
                                                                         routes=prefix_motion is None)
        for candidate in candidates:
            cache, order = {}, []
            delay = 0.0
            deadline = time.perf_counter() + settings.search_budget_s  # per candidate, after planning it
            while delay <= settings.max_wait_s + 1e-9 and time.perf_counter() < deadline:
                start = t_ready + delay
                if best is not None and start + candidate.duration_s >= best[2]:
                    break
                arrival = start + candidate.duration_s
                wait = self._checker.hold(q_start, t_ready, start) if delay > 0 else None
                parked = self._checker.hold(candidate.motion.qs[-1], arrival, arrival + park_s)
                leg = candidate.motion.shifted(start)
                part, way_out_s, exit_ = "leg", None, None
                conflict = self._checker.first_conflict(leg, prediction, candidate.margins, cache, order)
                # Waiting and parking are at rest: they need the re-check's margin, not the leg's.
                if conflict is None and wait is not None:
                    part, conflict = "wait", self._checker.first_conflict(wait, prediction, settings.react_margin_m)
                if conflict is None:
                    part, conflict = "parking", self._checker.first_conflict(parked, prediction,
                                                                             settings.react_margin_m)
                    if conflict is not None and visit and conflict.time_s - arrival >= settings.hold_horizon_s \
                            and way_out_left > 0:
                        # A periodic obstacle comes back to the target: visit it between its
                        # passes if the next leg can leave, clear, before it returns. (Its own
                        # budget: within the delay search's, it found none on this machine.)
                        checking = time.perf_counter()
                        q_target = candidate.motion.qs[-1]
                        leaves = self._way_out(q_target, target_index, arrival, conflict.time_s, prediction,
                                               park_s=park_s, deadline=checking + way_out_left)
                        if not leaves and settings.exit_to_refuge:
                            # Or on to a refuge out of the motion's reach (the next leg's own
                            # target in the sweep too).
                            exit_ = self._exit_to_refuge(q_target, arrival, conflict.time_s, prediction,
                                                         park_s=park_s, deadline=checking + way_out_left)
                            leaves = exit_ is not None
                        if leaves:
                            conflict, way_out_s = None, round(conflict.time_s - arrival, 2)
                        else:
                            part = "way_out"
                        spent = time.perf_counter() - checking
                        way_out_left -= spent
                        deadline += spent
                if conflict is None and prefix_motion is not None:
                    part, conflict = "brake", self._checker.first_conflict(prefix_motion, full,
                                                                           settings.react_margin_m)
                if conflict is not None and delay == 0.0:
                    self.last_search_failure = (part, round(conflict.time_s - t_ready, 2),
                                                round(conflict.slack_m, 3))
                if conflict is None:
                    best = (candidate, delay, arrival)
                    self.last_search_way_out = way_out_s
                    self.last_search_exit = exit_
                    self._found_direct = True
                    break
                order = _tried_first(order, leg, conflict)
                delay += settings.wait_step_s
        return best

    def _way_out(self, q_target, target_index: int, arrival_s: float, leave_by_s: float, prediction, *,
                 park_s: float, deadline: float) -> bool:
        """The leg on from q_target to the target after target_index (the static-scene path,
        cached) can leave after arrival_s, once its own decision has been made (one guess and a
        tick), and before leave_by_s, keeping accept_margin on its way and parked at its end for
        park_s (the search's park horizon; the wait at q_target before leave_by_s is clear: the caller's check);
        and so for every start up to WAY_OUT_SLACK_S later than the first (a decision at the
        target that comes late still gets out). Stops at `deadline` (wall time) with False."""
        settings = self._settings
        leg = self._static_candidate(q_target, (target_index + 1) % len(self._targets), toppra=True)
        if leg is None:
            return False
        cache, order = {}, []
        start = arrival_s + self._guess(self.metrics.replan_walls) + settings.recheck_period_s
        clear_since = None  # the first start of the current run of clear starts
        while start < leave_by_s and time.perf_counter() < deadline:
            motion = leg.motion.shifted(start)
            conflict = self._checker.first_conflict(motion, prediction, leg.margins, cache, order)
            if conflict is None:
                end = start + leg.duration_s
                conflict = self._checker.first_conflict(self._checker.hold(leg.motion.qs[-1], end, end + park_s),
                                                        prediction, settings.react_margin_m)
            else:
                order = _tried_first(order, motion, conflict)
            clear_since = None if conflict is not None else start if clear_since is None else clear_since
            if clear_since is not None and start - clear_since >= WAY_OUT_SLACK_S - 1e-9:
                return True
            start += settings.wait_step_s
        return False

    def _exit_to_refuge(self, q_target, arrival_s: float, leave_by_s: float, prediction, *, park_s: float,
                        deadline: float):
        """A way out of a target visited between passes when the next leg has none: the straight
        joint line (free of the static scene, timed at the legs' limits) from q_target to one of
        the EXIT_TRIES refuges quickest to reach, leaving after arrival_s (one tick: it is
        committed with the leg, no decision at the target) and before leave_by_s, keeping
        accept_margin on its way and parked at the refuge for park_s. (segments from arrival_s:
        the wait at the target, then the move; the refuge's index), or None. Stops at `deadline`
        (wall time)."""
        settings = self._settings
        for i, segments, move in self._exits_from(q_target)[:EXIT_TRIES]:
            q = self._refuges[i]
            margins = self._accept_margins(move)
            cache, order = {}, []
            start = arrival_s + settings.recheck_period_s
            while start < leave_by_s:
                if time.perf_counter() >= deadline:
                    return None
                motion = move.shifted(start)
                conflict = self._checker.first_conflict(motion, prediction, margins, cache, order)
                if conflict is None:
                    end = start + segments[-1].t1
                    if self._checker.first_conflict(self._checker.hold(q, end, end + park_s), prediction,
                                                    settings.react_margin_m) is None:
                        return [TimedSegment(arrival_s, start, None, q_target)] + _shift(segments, start), i
                    break  # parked there it is reached within the period: the next refuge
                order = _tried_first(order, motion, conflict)
                start += settings.wait_step_s
        return None

    def _exits_from(self, q_target) -> list:
        """(refuge index, straight segments from q_target timed at the legs' limits from t = 0, their
        samples) for every refuge whose line from q_target is free of the static scene, the quickest
        first; cached per pose (a cycle target: a handful)."""
        def plan():
            legs, world = self._legs, self._legs.planner.world
            exits = []
            for i, q in enumerate(self._refuges):
                if world.edge_free(q_target, q):
                    segments = straight_segments([q_target, q], 0.0, legs.velocity_limit, legs.acceleration_limit)
                    exits.append((i, segments, self._checker.sample(JointCommandTrajectory(segments), 0.0,
                                                                    segments[-1].t1)))
            return sorted(exits, key=lambda exit_: exit_[1][-1].t1)
        return self._exit_cache.get(tuple(np.round(q_target, 4)), plan)

    def _park_horizon(self, prediction) -> float:
        """How long a leg's target must stay predicted-clear after arrival: hold_horizon_s, or
        the longest learnt period of an obstacle seen (park_through_period)."""
        horizon = self._settings.hold_horizon_s
        if self._settings.park_through_period:
            periods = [o.periodic.period_s for o in prediction.obstacles if o.present and o.periodic is not None]
            horizon = max([horizon] + [min(p, MAX_PARK_HORIZON_S) for p in periods])
        return horizon

    def _commit_leg(self, t: float, s: PredictiveState, prefix: list, candidate, start: float, record_kw, *,
                    exit_segments: list = ()):
        """The origin (where the arm last came to rest) stays as the tick set it; only before
        the arm has first come to rest (following the start path) is it the leg's start.
        exit_segments: what follows the leg's arrival (_exit_to_refuge), part of the command."""
        segments = prefix + [TimedSegment(prefix[-1].t1, start, None, candidate.motion.qs[0])] \
            + _shift(candidate.segments, start) + list(exit_segments)
        record = LegRecord(index=len(s.log), target=s.next_target, requested_at_s=t, solved=True,
                           duration_s=candidate.duration_s, path_length_rad=candidate.path_length_rad,
                           waypoints=candidate.waypoints, **record_kw)
        return dataclasses.replace(s, command=JointCommandTrajectory(segments), leg_active=True,
                                   origin_q=candidate.motion.qs[0].copy() if s.origin_q is None else s.origin_q,
                                   leg_end_s=start + candidate.duration_s, log=s.log + (record,),
                                   stopped_since_s=None)

    def _start_leg(self, t: float, s: PredictiveState, prediction, began: float) -> PredictiveState:
        self._last_leg_search_s = t
        q_hold = s.command.final_position
        guess = self._guess(self.metrics.replan_walls)
        found = self._search(q_hold, t, t + guess, s.next_target, prediction)
        wall = time.perf_counter() - began
        latency = self._latency(wall)
        if found is not None and latency > guess + 1e-9:
            # The search took longer than guessed (a route round a sweep, after quick direct legs
            # set the guess): the leg it found is checked again for a start after the time spent
            # (and what checking it again may take), on the same prediction. Searching afresh
            # next tick instead retried one route 7 times in 1.9 s at 0.06 Hz, and a retry
            # found a route 3-6 s longer, the cylinder having moved on meanwhile.
            later = latency + guess + self._settings.search_budget_s
            again = self._search(q_hold, t, t + later, s.next_target, prediction, only=found[0])
            wall = time.perf_counter() - began
            latency = self._latency(wall)
            if again is not None:
                found, guess = again, later
        self.metrics.replan_walls.append(wall)
        centres, _ = prediction.at([t])
        kw = dict(effective_at_s=t + latency, latency_s=latency, planning_wall_s=wall,
                  snapshot=tuple(None if c is None else tuple(c) for c in centres[0]))
        if found is not None and latency <= guess + 1e-9:
            candidate, delay, _ = found
            exit_segments = ()
            if self.last_search_exit is not None:
                exit_segments, refuge = self.last_search_exit
                self.metrics.events.append((t, "visit_between_passes", "the target is clear for "
                                            f"{self.last_search_way_out:.2f} s after arrival; the arm then goes "
                                            f"on to refuge {refuge}, out of a periodic obstacle's reach, leaving "
                                            f"{exit_segments[0].t1 - exit_segments[0].t0:.2f} s after it arrives"))
            elif self.last_search_way_out is not None:
                self.metrics.events.append((t, "visit_between_passes", "the target is clear for "
                                            f"{self.last_search_way_out:.2f} s after arrival; the next leg can "
                                            "leave before a periodic obstacle comes back"))
            prefix = [TimedSegment(t, t + guess, None, q_hold)]
            return self._commit_leg(t, s, prefix, candidate, t + guess + delay, dict(kw, reason=candidate.reason),
                                    exit_segments=exit_segments)
        if found is None:
            record = LegRecord(index=len(s.log), target=s.next_target, requested_at_s=t, solved=False,
                               reason="no leg keeps clear of the predicted occupancy within max_wait_s", **kw)
            self.metrics.events.append((t, "wait", f"no predicted-safe leg yet ({self.last_search_failure})"))
            s = dataclasses.replace(s, log=s.log + (record,), legs_failed=s.legs_failed + 1)
            moved = self._wait_elsewhere(t, s, prediction, began) if self._at_rest(t, s) else None
            if moved is not None:
                return moved
        return dataclasses.replace(s, retry_at_s=t + max(latency, self._settings.retry_delay_s))

    def _wait_elsewhere(self, t: float, s: PredictiveState, prediction, began: float) -> PredictiveState | None:
        """After a failed leg search, parked within WAIT_SEPARATION_M of a roaming obstacle's
        sweep (waiting.py): go and wait at the quickest reached refuge that is RELOCATE_GAIN_M
        farther from it and out of it (WAIT_SEPARATION_M), reached by a straight edge free of the static scene whose
        motion (leaving RELOCATE_JUDGE_S after the search's wall time) stays predicted-clear no
        shorter than staying would (to within fallback_bucket_s) and meets no best-guess contact
        over nominal_horizon_s.
        The leg to the same target is searched from there. None: stay."""
        if not self._settings.wait_out_of_sweeps or not self._refuges:
            return None
        obstacles = roaming(prediction)
        if not obstacles or t - self._last_relocation_check_s < RELOCATE_CHECK_S:
            return None
        self._last_relocation_check_s = t
        settings = self._settings
        q_here = s.command.final_position
        here = sweep_clearance(self._sweep_distances, q_here, prediction, obstacles, covered=True)
        if here >= WAIT_SEPARATION_M:
            return None
        # The quickest to reach first (the way there crosses the sweep too: a move of 2.5 s
        # was run into on its way), of those far enough by the sweep's points (cheap; the
        # cover, which is checked next, is no farther).
        needed = max(here + RELOCATE_GAIN_M, WAIT_SEPARATION_M)  # (there, it is out of the sweep: it stays)
        far = [i for i, q in enumerate(self._refuges)
               if sweep_clearance(self._sweep_distances, q, prediction, obstacles, covered=False) >= needed]
        far.sort(key=lambda i: straight_segments([q_here, self._refuges[i]], 0.0, self._full_v, self._brake_a)[-1].t1)
        world = self._legs.planner.world
        leave = None
        for i in far[:RELOCATE_TRIES]:
            distance = sweep_clearance(self._sweep_distances, self._refuges[i], prediction, obstacles, covered=True)
            if distance < needed:
                continue
            leave = leave or t + (time.perf_counter() - began) + RELOCATE_JUDGE_S
            q = self._refuges[i]
            if not world.edge_free(q_here, q):
                continue
            segments = straight_segments([q_here, q], leave, self._full_v, self._brake_a)
            go, stay = self._leaving_later(q_here, segments, t, leave)
            if self._checker.nominal_contact(go, prediction, t + settings.nominal_horizon_s):
                continue
            # (Within fallback_bucket_s: a prediction that wide has both in conflict a few
            # tenths ahead, 0.29 s moving against 0.30 s staying.)
            if self._clear_until(go, prediction) < self._clear_until(stay, prediction) - settings.fallback_bucket_s:
                continue
            wall = time.perf_counter() - began
            if t + self._latency(wall) > leave:
                return None  # judged too slowly: the start it was judged for has passed
            self.metrics.retreats += 1
            # One decision with the search before it (not a reaction: its wall, a failed search
            # included, must not lengthen what the next reaction assumes it will take).
            self.metrics.replan_walls[-1] = wall
            self.metrics.events.append((t, "retreat", f"waiting out of a roaming obstacle's sweep: {here * 100:.1f} "
                                        f"cm from it here, {distance * 100:.1f} cm at refuge {i}"))
            command = JointCommandTrajectory([TimedSegment(t, leave, None, q_here)] + segments)
            self._quiet_until = segments[-1].t1
            # The refuge is where a surprise on the way sends the arm on to (origin_q): not back
            # into the sweep it is leaving (a relocation turned back by the next tick's
            # reaction left the arm where the track then ran into it).
            return dataclasses.replace(s, command=command, retry_at_s=segments[-1].t1, origin_q=q.copy(),
                                       stopped_since_s=t if s.stopped_since_s is None else s.stopped_since_s)
        return None

    # -- reactions -----------------------------------------------------------------------
    def _react(self, t: float, s: PredictiveState, prediction, began: float, conflict) -> PredictiveState | None:
        settings = self._settings
        guess = self._reaction_guess()
        t_eff = t + guess
        old = s.command
        at_rest = self._at_rest(t, s)
        reacting = not s.leg_active and t < old.end_time  # a reaction under way (a retreat, a brake)
        stop = brake(old.value(t_eff), old.velocity(t_eff), t_eff, self._brake_a)
        prefix = _truncate(old, t_eff) + ([stop.segment] if stop.segment is not None else [])
        prefix_motion = self._checker.sample(JointCommandTrajectory(prefix), t, stop.stop_time_s)
        kind = None
        hold = self._checker.hold(stop.stop_q, stop.stop_time_s, stop.stop_time_s + settings.hold_horizon_s)
        # The prefix's distances (samples and prediction the same for every motion that begins
        # with it: the stop, the retreats, their ranking) are measured once.
        prefix_distances = {}
        prefix_clear = self._checker.first_conflict(prefix_motion, prediction, settings.react_margin_m,
                                                    cache=prefix_distances) is None
        # 1. replan from the stop to the same target (skipped when the conflict is imminent:
        #    the cheap reactions come first then).
        found = None
        # A surprise (an obstacle whose motion is not known yet) skips the search: it could not
        # be foreseen safe anyway, and the time it takes is charged before the arm moves away.
        surprised = s.origin_q is not None and self._surprised(t, prediction, stop.stop_q, conflict)
        if conflict.time_s - t > settings.urgent_s and not surprised:
            found = self._search(stop.stop_q, t, stop.stop_time_s, s.next_target, prediction, prefix_motion)
            kind = "replan" if found is not None else None
        # 2. stop there, if staying is predicted safe.
        if kind is None and prefix_clear \
                and self._checker.first_conflict(hold, prediction, settings.react_margin_m) is None:
            kind = "stop"
        retreat = None
        if kind is None and surprised:
            # An obstacle whose motion is not known yet (nothing can be foreseen a reaction
            # horizon ahead): no ranking of options means anything, so go back to where the
            # arm last came to rest, or on to where the current motion ends when that is
            # sooner (a leg or a retreat nearly done). Already there or on the way: stay the
            # course until the motion is known (then a conflict is ranked like any other).
            retreat = straight_segments([stop.stop_q, s.origin_q], stop.stop_time_s, self._full_v, self._brake_a)
            heading_back = np.allclose(old.final_position, s.origin_q)  # on the way there, or there already
            # Whatever it is doing (a leg, a retreat) ends at rest sooner than going back would.
            finishing = old.end_time <= retreat[-1].t1
            # ... unless the obstacle's best-guess path runs into it there: the arm may have come
            # to rest (a stop, a late stop) in the obstacle's way, and staying is then a contact
            # on the best guess (a stopped arm waited under a falling sphere): the options are
            # ranked below like any other conflict's.
            # Nor does it go back where the best guess has the obstacle go (a sphere swinging
            # back down onto the pose the arm had left): the options are ranked then too.
            staying = finishing or heading_back
            # A leg in flight that ends sooner than going back is finished whatever the guess:
            # it arrives at a cycle pose, where the arm was planned to park, and the guess (a
            # trend extrapolated through a motion first seen half a second ago) is what a
            # surprise does not know. Ranked against it, the arm crossing the cylinder's stroke
            # as the cylinder first appeared stopped in it or turned back, and was hit in 7 of
            # 48 runs of the demo's settings (finishing: 1 of 48, an arm already at rest).
            finishing_leg = s.leg_active and finishing and not at_rest
            guess_until = t + settings.nominal_horizon_s
            if finishing_leg or staying and not self._checker.nominal_contact(
                    self._checker.sample(old, t, guess_until), prediction):
                self._quiet_until = t + settings.keep_cooldown_s
                self.metrics.replan_walls.append(time.perf_counter() - began)
                if finishing_leg:
                    why = ("the obstacle's motion is not known yet: finishing the leg in flight (it comes to "
                           "rest sooner than any way back)")
                    events = self.metrics.events
                    if not (events and events[-1][2] == why):  # once, not every tick
                        events.append((t, "keep", why))
                return None
            going_back = JointCommandTrajectory(prefix + retreat)
            kind = None if staying or self._checker.nominal_contact(
                self._checker.sample(going_back, t, max(going_back.end_time, guess_until)), prediction,
                guess_until) else "unsafe_retreat"
        surprise_retreat = kind == "unsafe_retreat"
        dodged = False
        if kind is None:
            # (The refuge of a retreat under way, else the origin, is kept unless another is
            # better by the switch gains.)
            retreat, safe, retreat_until = self._retreat(stop, prefix_motion, prediction, s.origin_q,
                                                         prefix_distances,
                                                         preferred=old.final_position if reacting else s.origin_q)
            # When the retreat leaves is known only to within one reaction guess (a slow tick
            # under load re-times it from a later brake point): it must clear the obstacles for
            # every start in that window, not just two (one timed to cross ahead of a box and one
            # timed to pass behind it both cleared; a start between them was hit). Checked at the
            # window's middle, each moving sample keeping also how far the obstacles travel in
            # half the window (d(q, c') >= d(q, c) - |c' - c|).
            window_motion, window_margins = self._start_window(stop, prefix_motion, retreat, prediction, guess)
            if safe and self._clear_until(window_motion, prediction, margin_m=window_margins) < np.inf:
                safe = False
            kind = "retreat" if safe else "unsafe_retreat"
            if not safe and self._parked_out_of_the_guess(t, at_rest, stop.stop_q, prediction):
                self._quiet_until = t + settings.keep_cooldown_s
                self.metrics.replan_walls.append(time.perf_counter() - began)
                return None
            if not safe:
                # Nothing is predicted safe. Rank keeping the current command, stopping and the
                # best retreat (the leg's origin first: the arm was parked there) by how deep and
                # how long each would intrude into the predicted occupancy of all obstacles, then
                # by how long each stays clear (buckets of `fallback_bucket_s`), then in the order
                # retreat to the origin, stop, keep, other retreats.
                # All three over the same span, until the retreat has been parked for
                # hold_horizon_s (a shorter span hides the intrusion that comes after it: a
                # stop judged over its first second beat a retreat judged over three, and a
                # slow arm stopped in the cylinder's stroke was hit).
                horizon_end = max(t + settings.react_horizon_s, retreat[-1].t1) + settings.hold_horizon_s
                coarse = settings.ranking_coarseness
                keep_motion = self._checker.sample(old, t, horizon_end, coarseness=coarse)
                if coarse > 1:  # not refined either, like the concatenated motions
                    keep_motion = dataclasses.replace(keep_motion, evaluate=None)
                stop_motion = self._concat(prefix_motion, self._checker.hold(stop.stop_q, stop.stop_time_s,
                                                                             horizon_end, coarseness=coarse))
                retreat_motion = self._concat(prefix_motion, self._checker.sample(
                    JointCommandTrajectory(retreat), stop.stop_time_s, horizon_end, coarseness=coarse))
                # (ranked over the same span as the others, as coarsely)
                window_motion, window_margins = self._start_window(stop, prefix_motion, retreat, prediction,
                                                                   guess, until=horizon_end, coarseness=coarse)
                to_origin = s.origin_q is not None and np.allclose(retreat[-1].q_hold, s.origin_q)
                bucket = settings.fallback_bucket_s

                def rank(motion, preference, margins=settings.react_margin_m, after_prefix=True):
                    # The larger clearance over nominal_horizon_s from the obstacles following
                    # their best-guess centres (no uncertainty; in steps, any contact the lowest)
                    # first: against a wide prediction staying and moving intrude alike, while the
                    # best guess tells a motion out of the obstacle's way from staying in it (and
                    # over one second it missed a sphere arriving 1.2 s later). Then less intrusion
                    # into the predicted occupancy within urgent_s (depth x time,
                    # summed over every obstacle, in 1 mm s steps) first: there the prediction is
                    # nearly certain, and far-future uncertainty must not outweigh it (a leg kept
                    # for least total intrusion drove into a conflict 0.3 s away). Then the
                    # intrusion over the whole span, later first conflict, preference. (Each
                    # check reuses the distances measured before it, the prefix's those of every check.)
                    distances = dict(prefix_distances) if after_prefix else {}
                    near = np.round(self._checker.intrusion(motion, prediction, margins, cache=distances,
                                                            until_s=t + settings.urgent_s) / 1e-3)
                    intrusion = np.round(self._checker.intrusion(motion, prediction, margins, cache=distances) / 1e-3)
                    until = self._clear_until(motion, prediction, distances, margins)
                    guess_until = t + settings.nominal_horizon_s
                    contact_at, guess = self._checker.nominal_guess(motion, prediction, guess_until, cache=distances,
                                                                    ceiling_m=settings.nominal_ceiling_m)
                    if contact_at == np.inf:
                        clear = (1, np.floor(guess / settings.nominal_step_m))
                    else:
                        clear = (0, np.floor((contact_at - t) / bucket))
                    if after_prefix:
                        prefix_distances.update((k, distances[k]) for k in range(len(prefix_motion.times))
                                                if k in distances)
                    return (clear, -near, -intrusion, np.floor(min(until, 1e6) / bucket), preference)
                keep_rank = rank(keep_motion, 1, after_prefix=False)
                stop_rank = rank(stop_motion, 2)
                retreat_rank = min(rank(retreat_motion, 3 if to_origin else 0),
                                   rank(window_motion, 3 if to_origin else 0, window_margins))
                # When no option keeps switch_gain_m from the best guess: a nearby pose off its
                # path (a refuge is seconds away, and the guess meets the arm on the way there as
                # it meets the arm standing still; a guess grazing the parked arm, < 1 cm, ranked
                # staying "clear", and a sphere coming straight at it was not left). Only then:
                # its search (~0.1 s here) is charged as latency.
                grazed = max(keep_rank[0], stop_rank[0], retreat_rank[0]) < (
                    1, round(settings.switch_gain_m / settings.nominal_step_m))
                dodge = self._dodge(stop, prediction, t + settings.nominal_horizon_s) \
                    if grazed and _steady(prediction) else None
                if dodge is not None:
                    dodge_rank = rank(self._concat(prefix_motion, self._checker.sample(
                        JointCommandTrajectory(dodge), stop.stop_time_s, horizon_end, coarseness=coarse)), 0)
                    if dodge_rank > retreat_rank:
                        retreat_rank, retreat, to_origin, dodged = dodge_rank, dodge, False, True
                # A reaction under way (a retreat running to its refuge, a brake to a stop) goes
                # on unless another is better by more than the noise moves these figures (see
                # the settings). Re-ranked at every tick, options that intrude alike swapped
                # with the noise, each swap braking the arm to start the next, and it stayed
                # where the obstacle came (a sphere swinging down onto the goal pose).
                other = max(stop_rank, retreat_rank)
                (kept, k_level), (avoids, o_level) = keep_rank[0], other[0]
                gain = settings.switch_gain_m / settings.nominal_step_m if kept else settings.switch_delay_s / bucket
                replaces = avoids > kept or (avoids == kept and (
                    o_level >= k_level + round(gain)
                    or (o_level == k_level and other[1] - keep_rank[1] >= settings.switch_near_mm_s)))
                # An arm at rest, the obstacle's motion not known yet (surprised), and every option
                # meeting its best guess: moving away only meets it elsewhere by the guess, and
                # the figures that would rank the moves are intrusions into a prediction too wide
                # to mean anything. The arm stays put (a cylinder's first swing in, guessed to run
                # on through the start pose it turns 2 cm short of: the arm fled its safe parked
                # pose in 5 of 6 runs of the demo, and was hit in 3 of 31 runs).
                meets_anyway = surprised and at_rest and not (keep_rank[0][0] or other[0][0])
                if keep_rank >= other or (reacting and not replaces) or meets_anyway:
                    self._quiet_until = t + settings.keep_cooldown_s
                    self.metrics.replan_walls.append(time.perf_counter() - began)
                    why = ("the obstacle's motion is not known yet and every option meets its best guess: "
                           "staying put") if meets_anyway and keep_rank < other else (
                        f"the current command intrudes least ({-keep_rank[1]:.0f} mm s within urgent_s, "
                        f"{-keep_rank[2]:.0f} in all)")
                    self.metrics.events.append((t, "keep", f"no predicted-safe reaction; {why}"))
                    return None
                if stop_rank >= retreat_rank:
                    kind = "unsafe_stop"
                # Already doing it (heading for that refuge, or at rest): do not brake and restart.
                if (kind == "unsafe_retreat" and np.allclose(old.final_position, retreat[-1].q_hold)) \
                        or (kind == "unsafe_stop" and at_rest):
                    self._quiet_until = t + settings.keep_cooldown_s
                    self.metrics.replan_walls.append(time.perf_counter() - began)
                    return None
        wall = time.perf_counter() - began
        self.metrics.replan_walls.append(wall)
        self.metrics.reaction_walls.append(wall)
        latency = self._latency(wall)
        late_retimed = False
        if latency > guess + 1e-9:
            # Took longer than assumed: the plan's start state is stale. Brake from where the
            # arm will really be; a retreat still goes to the refuge it chose (re-timed from
            # there: no search), anything else decides again from rest.
            t_eff = t + latency
            stop = brake(old.value(t_eff), old.velocity(t_eff), t_eff, self._brake_a)
            prefix = _truncate(old, t_eff) + ([stop.segment] if stop.segment is not None else [])
            # A retreat judged for starts up to one guess late is re-timed if it starts within
            # that; later, its timing was never judged (a slow ranking, after quick reactions
            # set the guess): brake and decide again. A surprise's retreat (back to where the
            # arm was parked, nothing foreseeable) goes regardless.
            if kind in ("retreat", "unsafe_retreat") and retreat and (surprise_retreat or latency <= 2 * guess):
                retreat = straight_segments([stop.stop_q, retreat[-1].q_hold], stop.stop_time_s, self._full_v,
                                            self._brake_a)
            elif kind in ("retreat", "unsafe_retreat") and retreat and at_rest:
                # From rest nothing about the start is stale, only its timing: braking would leave
                # the arm where the conflict was predicted. The retreat leaving LATE_JUDGE_S after
                # the decision takes effect (that long is left for judging it) goes if it stays
                # predicted-clear longer than staying would.
                leave = stop.stop_time_s + LATE_JUDGE_S
                judging = time.perf_counter()
                retimed = straight_segments([stop.stop_q, retreat[-1].q_hold], leave, self._full_v, self._brake_a)
                going, staying = self._leaving_later(stop.stop_q, retimed, t, leave)
                go, stay = self._clear_until(going, prediction), self._clear_until(staying, prediction)
                if go > stay and time.perf_counter() - judging <= LATE_JUDGE_S:
                    prefix = prefix + [TimedSegment(stop.stop_time_s, leave, None, stop.stop_q)]
                    retreat = retimed
                else:
                    kind, found, retreat = "late_stop", None, None
            elif kind in ("retreat", "unsafe_retreat") and retreat and s.leg_active:
                # In a leg, braking and deciding again from rest leaves the arm wherever the
                # brake ends: mid-path, in the way the conflict was predicted on (a cylinder
                # sweeping through both poses ran into an arm so stopped mid-crossing, in 10 of
                # 16 runs). The refuge chosen, re-timed from the late brake point, goes instead
                # if that stays predicted-clear at least as long as stopping there would.
                judging = time.perf_counter()
                retreat = self._late_retreat_in_leg(t, prefix, stop, retreat[-1].q_hold, prediction)
                # (Judged while the brake runs: with measured latency, a judgement that outlasts
                # the brake would start the retreat before it was decided.)
                if retreat is not None and self._latency_model != "fixed" \
                        and t_eff + time.perf_counter() - judging > stop.stop_time_s:
                    retreat = None
                if retreat is None:
                    kind, found = "late_stop", None
                else:
                    late_retimed = True
            else:
                kind, found, retreat = "late_stop", None, None
        how = "; a dodge off the best guess's path" if dodged and kind == "unsafe_retreat" else ""
        if late_retimed:
            how += f"; decided {latency * 1e3:.0f} ms late, it leaves from where the late brake stops the arm"
        self.metrics.events.append((t, kind, f"predicted conflict at t = {conflict.time_s:.2f} s with obstacle "
                                    f"{conflict.obstacle} (slack {conflict.slack_m * 100:.1f} cm){how}"))
        centres, _ = prediction.at([t])
        kw = dict(effective_at_s=t + latency, latency_s=latency, planning_wall_s=wall,
                  snapshot=tuple(None if c is None else tuple(c) for c in centres[0]))
        if kind == "replan":
            self.metrics.replans += 1
            candidate, _, arrival = found
            start = arrival - candidate.duration_s
            return self._commit_leg(t, s, prefix, candidate, start, dict(kw, reason="replanned"))
        stopped_since = stop.stop_time_s if s.stopped_since_s is None else s.stopped_since_s
        if kind in ("retreat", "unsafe_retreat"):
            self.metrics.retreats += 1
            segments = prefix + retreat
            # A retreat runs to its refuge: braking it at every tick to choose again would keep
            # the arm where the danger is (it is still re-checked; what follows starts there).
            self._quiet_until = segments[-1].t1
            return dataclasses.replace(s, command=JointCommandTrajectory(segments), leg_active=False,
                                       retry_at_s=segments[-1].t1, stopped_since_s=stopped_since)
        self.metrics.stops += 1
        return dataclasses.replace(s, command=JointCommandTrajectory(prefix), leg_active=False,
                                   retry_at_s=stop.stop_time_s + settings.retry_delay_s, stopped_since_s=stopped_since)

    def _late_retreat_in_leg(self, t: float, prefix: list, stop, refuge, prediction) -> list | None:
        """Segments from the late brake's stop to the refuge, or None (stop there instead): the
        joint-space line must be free of the static scene, and the prefix then the retreat
        (parked there for hold_horizon_s) must stay predicted-clear no shorter than the prefix
        then staying at the stop over the same span."""
        if not self._legs.planner.world.edge_free(stop.stop_q, refuge):
            return None
        segments = straight_segments([stop.stop_q, refuge], stop.stop_time_s, self._full_v, self._brake_a)
        braking = self._checker.sample(JointCommandTrajectory(prefix), t, stop.stop_time_s)
        going, staying = self._leaving_later(stop.stop_q, segments, t, stop.stop_time_s, lead=braking)
        return segments if self._clear_until(going, prediction) >= self._clear_until(staying, prediction) else None

    def _leaving_later(self, q, segments: list, t: float, leave: float, *, lead: SampledMotion | None = None):
        """A move from q at `leave` judged against staying there: (the lead, then `segments`
        (which start there) and their end held for hold_horizon_s; the lead, then q held over
        the same span). lead: the motion from t to `leave` (default: q held, a move from rest)."""
        end = segments[-1].t1 + self._settings.hold_horizon_s
        moving = self._checker.sample(JointCommandTrajectory(segments), leave, end)
        if lead is None:
            return self._concat(self._checker.hold(q, t, leave), moving), self._checker.hold(q, t, end)
        return self._concat(lead, moving), self._concat(lead, self._checker.hold(q, leave, end))

    def _dodge(self, stop, prediction, until_s: float):
        """dodge_segments from where the brake stops the arm (seeded by that time: deterministic)."""
        limits = self._legs.planner.ik.kinematics.description
        settings = self._settings
        return dodge_segments(self._checker, self._legs.planner.world, stop.stop_q, stop.stop_time_s, prediction,
                              until_s=until_s, velocity_limit=self._full_v, acceleration_limit=self._brake_a,
                              lower=limits.lower_limits, upper=limits.upper_limits,
                              rng=np.random.default_rng([DODGE_SEED, int(round(stop.stop_time_s * 1e3))]),
                              ceiling_m=settings.nominal_ceiling_m, coarseness=2 * settings.ranking_coarseness)

    def _parked_out_of_the_guess(self, t: float, at_rest: bool, q, prediction) -> bool:
        """An arm at rest that nothing predicted-safe can take away stays while the best guess
        does not reach it within the reaction horizon: further ahead the guess of a motion not
        learnt yet is poor (a fast cylinder's guess ran on through the start pose its swing
        turns 2 cm short of, and the arm fled into the swing), and it can still leave when the
        guessed contact comes closer."""
        return at_rest and not self._checker.nominal_contact(
            self._checker.hold(q, t, t + self._settings.react_horizon_s), prediction)

    def _start_window(self, stop, prefix_motion, retreat: list, prediction, window_s: float, until: float = -np.inf,
                      coarseness: float = 1.0):
        """The retreat leaving half of window_s late (after the prefix, parked at the stop until
        then; parked at its refuge for hold_horizon_s, or until `until`), and per-sample margins:
        react_margin plus, where the arm moves, how far each obstacle's predicted centre travels
        in half the window either way. coarseness: of the samples after the prefix (ranking)."""
        half = 0.5 * window_s
        start = stop.stop_time_s + half
        moving = self._checker.sample(JointCommandTrajectory(_shift(retreat, half)), start, retreat[-1].t1 + half,
                                      coarseness=coarseness)
        end = max(until, moving.times[-1] + self._settings.hold_horizon_s)
        parked = self._checker.hold(retreat[-1].q_hold, moving.times[-1], end, coarseness=coarseness)
        motion = self._concat(self._concat(self._concat(prefix_motion, self._checker.hold(
            stop.stop_q, stop.stop_time_s, start, coarseness=coarseness)), moving), parked)
        margins = np.full(len(motion.times), self._settings.react_margin_m)
        first = len(motion.times) - len(moving.times) - len(parked.times)
        times = moving.times
        travel = np.zeros(len(times))
        before, _ = prediction.at(times - half)
        at, _ = prediction.at(times)
        after, _ = prediction.at(times + half)
        for k in range(len(times)):
            for b, c, a in zip(before[k], at[k], after[k]):
                if c is not None:
                    travel[k] = max(travel[k], np.linalg.norm(c - b) if b is not None else 0.0,
                                    np.linalg.norm(a - c) if a is not None else 0.0)
        margins[first:first + len(times)] += travel
        return motion, margins

    def _surprised(self, t: float, prediction, q, conflict) -> bool:
        """Some obstacle's predicted radius one reaction horizon ahead exceeds its distance
        from the arm: its motion is not known well enough for any plan to be foreseen safe.
        Not when the conflict itself is predicted with a radius within FORESEEN_RADIUS_M: an
        obstacle whose acceleration is not learnt yet is wide a second ahead, yet it is known
        to be heading into the arm in the next few tenths (holding still for it was hit). A
        conflict less than FORESEEN_LEAD_S ahead is tight because it is now, not because the
        motion is known: an obstacle appearing on the arm (ranking the options against its
        first, wide prediction stopped a slow arm in the cylinder's stroke, where it was hit)."""
        centres, radii = prediction.at([t, t + self._settings.react_horizon_s, max(t, conflict.time_s)])
        if not len(radii[0]) or (radii[2][conflict.obstacle] <= FORESEEN_RADIUS_M
                                 and conflict.time_s - t >= FORESEEN_LEAD_S):
            return False
        now = self._checker.distances(q, centres[0])
        return bool(np.any(np.isfinite(radii[1]) & (radii[1] > SURPRISE_RADIUS_M) & (now < radii[1])))

    def _clear_until(self, motion: SampledMotion, prediction, cache: dict | None = None, margin_m=None) -> float:
        """When the motion first comes within react_margin (or margin_m: one, or one per sample)
        of the predicted occupancy (inf: never).
        cache: distances already measured on these samples (SpaceTimeChecker.first_conflict's)."""
        margin_m = self._settings.react_margin_m if margin_m is None else margin_m
        conflict = self._checker.first_conflict(motion, prediction, margin_m, cache=cache)
        return np.inf if conflict is None else conflict.time_s

    @staticmethod
    def _concat(a: SampledMotion, b: SampledMotion) -> SampledMotion:
        gap = np.zeros(1)
        return SampledMotion(np.concatenate([a.times, b.times]), np.vstack([a.qs, b.qs]),
                             np.concatenate([a.arm_step_m, gap, b.arm_step_m]))  # not refinable

    def _refuge_order(self, untils: list, poses: list, t0: float, prediction, preferred=None) -> list:
        """Sort keys of refuges parked from t0 that stay predicted-clear `untils` (larger first).
        Some clear for good: all equal (list order: the origin first). Otherwise by clear-until
        in fallback_bucket_s steps, and within the latest step by the best guess (_guess_key).
        An obstacle first seen is predicted ~0.5-1 m wide a second ahead: that radius reaches
        most refuges in the same tenth of a second, whichever side of it they lie on. By list
        order the tie went to a cycle pose, and a cylinder sweeping through both poses ran the
        arm down there (its best guess was heading that way). preferred: a pose replaced only by
        one better by the switch gains (_clear_level, _guess_key)."""
        settings = self._settings
        incumbents = [_same_pose(q, preferred) for q in poses]
        levels = [self._clear_level(until, t0, incumbent=inc) for until, inc in zip(untils, incumbents)]
        top = max(levels, default=np.inf)
        if top == np.inf:
            return [(level, (0, 0.0)) for level in levels]
        guess_until = t0 + settings.nominal_horizon_s
        return [(level, self._guess_key(self._checker.hold(q, t0, guess_until, coarseness=settings.ranking_coarseness),
                                        prediction, guess_until, incumbent=inc))
                if level == top else (level, (-1, 0.0)) for level, q, inc in zip(levels, poses, incumbents)]

    def _clear_level(self, until: float, t0: float, *, incumbent: bool = False) -> float:
        """Clear-until from t0 in fallback_bucket_s steps (inf: clear for good); the incumbent
        (the preferred pose) switch_delay_s later, as _react's ranking keeps a reaction under way."""
        if until == np.inf:
            return np.inf
        return float(np.floor((until + (self._settings.switch_delay_s if incumbent else 0.0) - t0)
                              / self._settings.fallback_bucket_s))

    def _guess_key(self, motion: SampledMotion, prediction, until_s: float, *, incumbent: bool = False) -> tuple:
        """How the motion fares against the best guess up to until_s, larger better: (1, its
        clearance in nominal_step_m steps up to REFUGE_GUESS_CEILING_M) with no contact, else
        (0, when it first touches). incumbent (the preferred pose): switch_gain_m more
        clearance, or its contact switch_delay_s later, as _react's ranking keeps a reaction
        under way. Without it the guess, moving a few centimetres with the noise, swapped
        refuges tick to tick, and a first retreat away from the origin was followed by the
        surprise rule's retreat back to it, then a stop (three reactions in 0.64 s)."""
        settings = self._settings
        contact_at, least = self._checker.nominal_guess(motion, prediction, until_s, ceiling_m=REFUGE_GUESS_CEILING_M)
        if contact_at == np.inf:
            gain = round(settings.switch_gain_m / settings.nominal_step_m) if incumbent else 0
            return (1, float(np.floor(least / settings.nominal_step_m)) + gain)
        return (0, contact_at + (settings.switch_delay_s if incumbent else 0.0))

    def _retreat(self, stop, prefix_motion, prediction, origin_q=None, prefix_distances=None, preferred=None):
        """Segments to the refuge that stays predicted-clear longest (none for good: the best
        guess tells apart those clear about as long, _refuge_order); whether it is safe; until when it is clear.
        prefix_distances: the prefix's distances measured so far (first_conflict's cache, same prediction).
        preferred: kept unless another refuge is better by the switch gains (see _refuge_order)."""
        settings = self._settings
        world = self._legs.planner.world
        horizon = stop.stop_time_s + np.arange(0.0, 2.0 + settings.hold_horizon_s, 0.1)
        # Where the leg started comes first among equals: the arm was parked there safely.
        poses = ([origin_q] if origin_q is not None else []) + self._refuges
        untils = self._checker.parked_clear_until(poses, horizon[0], horizon[-1], prediction,
                                                  settings.react_margin_m, coarseness=settings.ranking_coarseness,
                                                  refine=settings.ranking_coarseness <= 1)
        keys = self._refuge_order(untils, poses, horizon[0], prediction, preferred)
        ranked = [q for _, q in sorted(zip(keys, poses), key=lambda item: item[0], reverse=True)]  # stable
        prefix_until = self._clear_until(prefix_motion, prediction, prefix_distances)
        best = None
        for q in ranked[:4]:
            if not world.edge_free(stop.stop_q, q):
                continue
            segments = straight_segments([stop.stop_q, q], stop.stop_time_s, self._full_v, self._brake_a)
            motion = self._checker.sample(JointCommandTrajectory(segments), stop.stop_time_s,
                                          segments[-1].t1 + settings.hold_horizon_s)
            # Compared by how long each stays clear after the brake: the brake is the same for all,
            # and a brake already in conflict made them all tie, so the origin (first) was chosen
            # even where the obstacle was heading (a sphere swinging down onto the pose).
            # Not clear for good: by clear-until in fallback_bucket_s steps, then the best guess
            # (the retreat clear longest swung the arm back through a cylinder's path, where the
            # guess had it come).
            until = self._clear_until(motion, prediction)
            incumbent = _same_pose(q, preferred)
            key = (np.inf,) if until == np.inf else (
                self._clear_level(until, stop.stop_time_s, incumbent=incumbent),
                self._guess_key(motion, prediction, stop.stop_time_s + settings.nominal_horizon_s,
                                incumbent=incumbent))
            if best is None or key > best[0]:
                best = (key, segments, until)
            if until == np.inf:
                break
        if best is None:
            return [TimedSegment(stop.stop_time_s, stop.stop_time_s, None, stop.stop_q)], False, -np.inf
        until = min(prefix_until, best[2])
        return best[1], until == np.inf, until
