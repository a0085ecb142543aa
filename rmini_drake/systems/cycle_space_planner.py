"""CycleSpacePlanner: the paper's Algorithm 3 as a Drake system, and the leg planner it uses.

The arm repeats initial -> goal -> initial (through any intermediate poses). When a leg
ends, the system takes a snapshot of the obstacles, plans the next leg with the planning
issue's planner against it, times it (leg_trajectory) and commits the result. The plan
takes effect only after its planning latency has passed in simulated time: the command
holds the current position from the request time t until t + latency (measured wall time
of planning + timing, or a fixed value), while the obstacles keep moving. A leg that
cannot be planned holds position and is retried after `retry_delay_s`; the failure is
recorded.

Nothing is re-checked while a leg runs (the paper's mode, rmini_drake/modes/paper.py);
a mode that re-checks or predicts brings its own planner system (rmini_drake/modes/).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from rmini_drake.bounded_cache import NewestFirstMemo
from rmini_drake.planning.leg_trajectory import JointCommandTrajectory, TimedSegment, time_leg
from rmini_drake.planning.motion_planner import MotionPlanner
from rmini_drake.systems.moving_obstacle import unpack_state

TIMED_PATHS = 128  # LegPlanner.time_path remembers this many timings


@dataclass(frozen=True)
class LegRecord:
    index: int
    target: int  # index into the cycle's targets
    requested_at_s: float
    effective_at_s: float
    latency_s: float
    planning_wall_s: float  # planning + time parameterisation, measured
    solved: bool
    reason: str
    duration_s: float = 0.0
    path_length_rad: float = 0.0
    waypoints: int = 0
    snapshot: tuple = ()  # obstacle positions used (None = absent)
    snapshot_velocity: tuple = ()  # obstacle velocities at the snapshot (None = absent)
    measured_deviation_rad: float = 0.0  # |q_measured - q_hold| at the request


@dataclass(frozen=True)
class CycleState:
    command: JointCommandTrajectory
    leg_end_s: float  # when the current leg (or the wait after a failure) ends
    next_target: int
    leg_active: bool
    legs_completed: int = 0
    legs_failed: int = 0
    log: tuple = field(default_factory=tuple)

    def __deepcopy__(self, memo):
        # Drake copies abstract state on every update; a CycleState is never mutated (updates
        # build a new one), so sharing it is safe and keeps each 10 ms tick cheap.
        return self


class LegPlanner:
    """Plans and times one leg from a held position to a target, against an obstacle snapshot."""

    def __init__(self, planner: MotionPlanner, plant, velocity_limit, acceleration_limit):
        self.planner = planner
        self.plant = plant
        self.velocity_limit = np.asarray(velocity_limit, dtype=float)
        self.acceleration_limit = np.asarray(acceleration_limit, dtype=float)
        self._timings = NewestFirstMemo(TIMED_PATHS)  # (t0, waypoints) -> LegTiming or the RuntimeError it raised

    def time_path(self, waypoints, t0: float):
        """A path timed from rest at t0 (a straight two-point path needs no collision re-check).

        Remembered per (t0, waypoints), the TIMED_PATHS newest: the predictive mode re-plans
        its routes whenever the obstacles' placement changes, often to the very same path (a
        straight leg where the grown obstacle is not in the way), and timing it again cost
        0.1-0.17 s each, charged as latency (one 30 s run timed one path 50 times). Toppra is
        deterministic, so the answer is the same; a failure is remembered as well."""
        waypoints = np.asarray(waypoints, dtype=float)

        def timing_or_failure():
            try:
                return time_leg(waypoints, t0, plant=self.plant, velocity_limit=self.velocity_limit,
                                acceleration_limit=self.acceleration_limit, world=self.planner.world)
            except RuntimeError as error:
                return error

        timing = self._timings.get((float(t0), waypoints.shape, waypoints.tobytes()), timing_or_failure)
        if isinstance(timing, RuntimeError):
            raise RuntimeError(str(timing))
        return dataclasses.replace(timing, trajectory=list(timing.trajectory))  # the caller's own list

    def plan(self, q_start, target, snapshot, t_effective: float):
        result = self.planner.plan(q_start, target, snapshot)
        if not result.solved:
            return result, None
        timing = time_leg(result.path, t_effective, plant=self.plant, velocity_limit=self.velocity_limit,
                          acceleration_limit=self.acceleration_limit, world=self.planner.world, obstacles=snapshot)
        return result, timing


class CycleSpacePlanner(LeafSystem):
    """The cycle-space planner (Algorithm 3).

    .. pydrake_system::

        name: cycle_space_planner
        input_ports:
        - position_measured
        - <name>.state
        output_ports:
        - command_trajectory
        - cycle_status

    position_measured: measured joints (6), recorded at each leg request.
    <name>.state: one per moving obstacle, [x, y, z, vx, vy, vz, present] (7).
    command_trajectory: the committed JointCommandTrajectory (abstract).
    cycle_status: [legs_completed, legs_failed, legs_started, leg_active] (4).
    State: one abstract CycleState, updated every `period_s` (an unrestricted update).
    `leg_planner` needs a `plan(q_start, target, snapshot, t_effective)` method returning
    (result with .solved/.reason/.path_length_rad/.waypoints, timing or None), and, with a
    `start_path` (followed from t = 0 before the first leg), `time_path(waypoints, t0)`.
    """

    def __init__(self, *, leg_planner: LegPlanner, targets: list, q_initial, obstacle_names: list[str],
                 latency_model: str, fixed_latency_s: float, retry_delay_s: float, period_s: float,
                 first_target: int = 1, start_path=None):
        super().__init__()
        self.set_name("cycle_space_planner")
        self._leg_planner = leg_planner
        self._targets = list(targets)
        self._latency_model = latency_model
        self._fixed_latency = fixed_latency_s
        self._retry_delay = retry_delay_s
        self._measured = self.DeclareVectorInputPort("position_measured", 6)
        self._obstacle_ports = [self.DeclareVectorInputPort(f"{name}.state", 7) for name in obstacle_names]
        initial = CycleState(command=JointCommandTrajectory.hold(q_initial, 0.0), leg_end_s=0.0,
                             next_target=first_target % len(self._targets), leg_active=False)
        if start_path is not None:  # follow it from t = 0; the first leg is planned where it ends
            timing = leg_planner.time_path(start_path, 0.0)
            initial = dataclasses.replace(initial, command=JointCommandTrajectory(timing.trajectory),
                                          leg_end_s=timing.duration_s)
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(initial))
        # Outputs depend on the abstract state only: declaring that lets Drake's cache serve
        # every later evaluation in a step instead of calling back into Python.
        self.DeclareAbstractOutputPort("command_trajectory",
                                       lambda: AbstractValue.Make(JointCommandTrajectory.hold(q_initial, 0.0)),
                                       self._calc_command, prerequisites_of_calc={self.xa_ticket()})
        self.DeclareVectorOutputPort("cycle_status", 4, self._calc_status, prerequisites_of_calc={self.xa_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._update)

    def cycle_state(self, context) -> CycleState:
        return context.get_abstract_state(self._state_index).get_value()

    def _calc_command(self, context, output):
        output.set_value(self.cycle_state(context).command)

    def _calc_status(self, context, output):
        s = self.cycle_state(context)
        output.SetFromVector([s.legs_completed, s.legs_failed, len(s.log), 1.0 if s.leg_active else 0.0])

    def _snapshot(self, context) -> tuple[list, list]:
        positions, velocities = [], []
        for port in self._obstacle_ports:
            present, position, velocity = unpack_state(port.Eval(context))
            positions.append(position.copy() if present else None)
            velocities.append(velocity.copy() if present else None)
        return positions, velocities

    def _update(self, context, state):
        t = context.get_time()
        current = self.cycle_state(context)
        if t + 1e-9 < current.leg_end_s:
            return  # the leg (or the wait after a failure) is still running
        if current.leg_active:  # the leg ran to its end
            current = dataclasses.replace(current, leg_active=False, legs_completed=current.legs_completed + 1,
                                          next_target=(current.next_target + 1) % len(self._targets))
        state.get_mutable_abstract_state(self._state_index).set_value(self._start_leg(context, t, current))

    def _start_leg(self, context, t: float, current: CycleState) -> CycleState:
        q_hold = current.command.final_position
        snapshot, velocities = self._snapshot(context)
        deviation = float(np.max(np.abs(self._measured.Eval(context) - q_hold)))
        target = self._targets[current.next_target]
        began = time.perf_counter()
        # The leg is timed from t + latency; with a measured latency that is only known
        # afterwards, so it is timed from t and shifted.
        guess = self._fixed_latency if self._latency_model == "fixed" else 0.0
        result, timing = self._leg_planner.plan(q_hold, target, snapshot, t + guess)
        wall = time.perf_counter() - began
        latency = self._fixed_latency if self._latency_model == "fixed" else wall
        shift = latency - guess
        record = LegRecord(index=len(current.log), target=current.next_target, requested_at_s=t,
                           effective_at_s=t + latency, latency_s=latency, planning_wall_s=wall,
                           solved=timing is not None, reason=result.reason,
                           snapshot=tuple(None if p is None else tuple(p) for p in snapshot),
                           snapshot_velocity=tuple(None if v is None else tuple(v) for v in velocities),
                           measured_deviation_rad=deviation)
        hold = TimedSegment(t, t + latency, None, q_hold)
        if timing is None:
            retry = t + max(latency, self._retry_delay)
            return dataclasses.replace(current, command=JointCommandTrajectory([dataclasses.replace(hold, t1=retry)]),
                                       leg_end_s=retry, leg_active=False, legs_failed=current.legs_failed + 1,
                                       log=current.log + (record,))
        segments = [hold] + [dataclasses.replace(s, t0=s.t0 + shift, t1=s.t1 + shift) for s in timing.trajectory]
        record = dataclasses.replace(record, duration_s=timing.duration_s, path_length_rad=result.path_length_rad,
                                     waypoints=result.waypoints)
        return dataclasses.replace(current, command=JointCommandTrajectory(segments),
                                   leg_end_s=t + latency + timing.duration_s, leg_active=True,
                                   log=current.log + (record,))
