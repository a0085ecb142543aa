"""Running a scenario: simulate, then write summary.json, timeseries.csv, joints.png, replay.html.

Results are written into a temporary folder beside the output folder and moved into
place only when every file is complete, so an interrupted run never leaves a folder that
looks finished.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator, SimulatorStatus
from pydrake.systems.framework import EventStatus
from tqdm import tqdm

from rmini_drake.lcm_conventions import STATION_FAULT_NONE, STATION_FAULT_STALE
from rmini_drake.planning.motion_planner import seed_ompl
from rmini_drake.planning.start_state import escape_path
from rmini_drake.scenario.loader import LoadedScenario, build_planning_problem
from rmini_drake.simulation.collision_cause import collision_cause
from rmini_drake.simulation.diagram_builder import SimulationDiagram, build_simulation
from rmini_drake.simulation.realtime_pacing import CHUNK_S as PACED_CHUNK_S
from rmini_drake.simulation.realtime_pacing import NoCatchUp
from rmini_drake.simulation.run_outputs import write_events, write_joint_plot, write_timeseries
from rmini_drake.station import make_station

CHUNK_S = 0.1  # simulate in chunks: progress bar updates and the stop-on-collision check


@dataclass
class RunSummary:
    scenario: str
    seed: int
    mode: str
    speed_scaling: float
    planner: str
    latency_model: str
    duration_requested_s: float
    duration_run_s: float
    collided: bool
    time_to_first_collision_s: float | None
    first_collision_with: str | None
    collision_cause: str | None
    station_fault: str | None
    min_clearance_m: float
    legs_completed: int
    legs_failed: int
    planning_time_median_s: float | None
    planning_time_p95_s: float | None
    wall_time_s: float
    real_time_factor: float
    wall_time_breakdown_s: dict
    legs_per_minute: float = 0.0
    time_below_2cm_s: float = 0.0  # arm-obstacle clearance (true geometry, the monitor's log) under 2 cm
    time_stopped_s: float = 0.0  # the position command held still (waiting, stopped, parked)
    replans: int = 0  # predictive mode: legs replaced mid-way by a new plan
    retreats: int = 0  # predictive mode: moves to a refuge pose
    stops: int = 0  # predictive mode: brakes to a stop that was predicted safe to stay at
    recheck_latency_p95_s: float | None = None  # predictive mode: one re-check of the committed command
    rechecks_reused: int = 0  # predictive mode: ticks whose re-check the last one had proved (no new measurement)
    replan_latency_p95_s: float | None = None  # leg starts and reactions (paper mode: its leg planning)
    mode_compute_share: float | None = None  # the mode's wall time / simulated time
    perception_hold_s: float = 0.0  # predictive mode: time legs waited for fresh measurements (tracker)
    tracking_stops: int = 0  # predictive mode: holds where the arm was, when it fell behind the command
    # The contact's warning: seconds from the obstacle's last change no measurement could foresee
    # (its appearance, a corner of its waypoint track) to the contact (None: no contact, or not
    # with a scripted moving obstacle). This arm's tool needs ~0.26 s to move 10 cm from rest
    # (~3 m/s^2 at the joints' acceleration limits), and a turn takes ~0.1 s to show in 30 Hz
    # measurements delivered 30 ms late: a contact with less warning than that cannot be evaded.
    collision_warning_s: float | None = None

    def paragraph(self) -> str:
        warning = "" if self.collision_warning_s is None else \
            f"; {self.collision_warning_s:.2f} s after it appeared or last turned"
        outcome = (f"collided with {self.first_collision_with} at t = {self.time_to_first_collision_s:.2f} s "
                   f"({self.collision_cause}{warning})"
                   if self.collided else f"did not collide in {self.duration_run_s:.0f} s")
        clearance = (f"minimum clearance {self.min_clearance_m:.3f} m" if np.isfinite(self.min_clearance_m)
                     else "no obstacle was present")
        if self.station_fault:
            outcome = f"stopped at t = {self.duration_run_s:.2f} s on a station fault: {self.station_fault}"
        return (f"{self.scenario} (seed {self.seed}, {self.mode} mode, {self.planner}, speed {self.speed_scaling:g}): "
                f"the arm {outcome}; {clearance}; {self.legs_completed} legs "
                f"completed, {self.legs_failed} failed; planning median "
                f"{_fmt_ms(self.planning_time_median_s)}, p95 {_fmt_ms(self.planning_time_p95_s)}; "
                f"{self.legs_per_minute:.1f} legs/min"
                + (f"; {self.replans} replans, {self.stops} stops, {self.retreats} retreats; re-check p95 "
                   f"{_fmt_ms(self.recheck_latency_p95_s)}" if self.mode == "predictive" else "")
                + (f"; held {self.perception_hold_s:.1f} s for fresh obstacle measurements"
                   if self.perception_hold_s > 0 else "")
                + f". Simulated {self.duration_run_s:.1f} s in {self.wall_time_s:.1f} s of wall time "
                f"({self.real_time_factor:.1f}x real time).")


def _fault_text(code: float) -> str | None:
    if code == STATION_FAULT_NONE:
        return None
    if code == STATION_FAULT_STALE:
        return "arm status went stale (driver, serial link or arm lost): commands stopped, the driver holds the arm"
    return ("the driver reported a fault (robot_mode not idle/move; its log names which): commands stopped, "
            "the arm holds")


def _fmt_ms(value):
    return "-" if value is None else f"{1e3 * value:.1f} ms"


@dataclass
class _Built:
    sim: SimulationDiagram
    problem: object
    realtime_rate: float
    setup_s: float
    hardware: bool = False


@dataclass
class _Ran:
    context: object
    simulate_s: float
    fault_code: float


def _start(problem, station) -> tuple[int, np.ndarray | None]:
    """The first leg's target and the way out of the clearance margin (None: not needed).

    First target 0 when the station's arm starts away from the initial pose (it goes there
    first), else 1. A physical arm starts wherever it was left: a start inside the margin
    but touching nothing first moves out of it (planning/start_state.py); contact is refused.
    """
    q0 = station.initial_position
    escape = escape_path(problem.world, q0, problem.initial_q) if station.hardware else None
    if escape is not None:
        print(f"rmini: the arm starts {problem.world.clearance(q0):.3f} m from the scene, inside the "
              f"{problem.world.settings.margin} m clearance margin: moving out of it first, toward the initial pose",
              file=sys.stderr)
    return (1 if np.allclose(q0, problem.initial_q, atol=0.02) else 0), escape


def build(scenario: LoadedScenario, *, seed: int, meshcat: Meshcat | None, hardware: bool,
          realtime_rate: float) -> _Built:
    """The planning problem, the station (sim or hardware) and the diagram around them."""
    spec = scenario.spec
    seed_ompl(seed)
    began = time.perf_counter()
    problem = build_planning_problem(scenario)
    if meshcat is None and spec.output.replay:
        meshcat = Meshcat()
    station = make_station(scenario, hardware=hardware, meshcat=meshcat, initial_position=problem.initial_q)
    first_target, escape = _start(problem, station)
    sim = build_simulation(scenario, problem, station=station, first_target=first_target, start_path=escape)
    sim.meshcat = meshcat
    return _Built(sim, problem, 1.0 if hardware else realtime_rate, time.perf_counter() - began, hardware)


def run(built: _Built, *, progress: bool) -> _Ran:
    """Simulates to the scenario's duration, the first contact (if it says so) or a station fault."""
    sim, spec = built.sim, built.problem.scenario.spec
    simulator = Simulator(sim.diagram)
    simulator.set_target_realtime_rate(built.realtime_rate)
    if sim.visualizer is not None:
        # Positional: the keyword was renamed between drake 1.51 and 1.58.
        sim.visualizer.StartRecording(built.realtime_rate > 0)
    simulator.Initialize()
    context = simulator.get_context()
    fault_port = sim.station.GetOutputPort("r_mini.fault")

    # Stop at the step that records the first contact (the paper's metric), not a chunk
    # later; and at once on a station fault (the hardware path fails safe).
    def stop_conditions(root_context):
        if spec.stop_on_first_collision and \
                sim.monitor.first_contact(sim.monitor.GetMyContextFromRoot(root_context))[0] is not None:
            return EventStatus.ReachedTermination(sim.monitor, "first contact")
        if fault_port.Eval(sim.station.GetMyContextFromRoot(root_context))[0] != STATION_FAULT_NONE:
            return EventStatus.ReachedTermination(sim.station, "station fault")
        return EventStatus.Succeeded()
    simulator.set_monitor(stop_conditions)
    began = time.perf_counter()
    end = spec.duration_s
    bar = tqdm(total=round(end, 3), desc=spec.name, unit="sim s", disable=not progress, leave=False,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.0f} sim s [{elapsed}<{remaining}]")
    pacing = NoCatchUp(simulator, rate=built.realtime_rate) if built.hardware else None
    chunk = PACED_CHUNK_S if built.hardware else CHUNK_S
    t = 0.0
    while t < end - 1e-9:
        step_end = min(end, t + chunk)
        status = simulator.AdvanceTo(step_end)
        bar.update(step_end - t)
        t = step_end
        if pacing is not None:
            pacing.after_chunk()
        if status.reason() == SimulatorStatus.ReturnReason.kReachedTerminationCondition:
            break
    bar.close()
    paused = pacing.summary() if pacing is not None else None
    if paused:
        print(paused, file=sys.stderr)
    fault_code = float(fault_port.Eval(sim.station.GetMyContextFromRoot(context))[0])
    return _Ran(context, time.perf_counter() - began, fault_code)


def summarise(built: _Built, ran: _Ran, *, seed: int) -> tuple[RunSummary, object]:
    """The run's summary (wall time and real-time factor filled in by `write`) and its cycle state."""
    sim, scenario = built.sim, built.problem.scenario
    spec, context = scenario.spec, ran.context
    monitor_context = sim.monitor.GetMyContextFromRoot(context)
    planner_state = sim.planner.cycle_state(sim.planner.GetMyContextFromRoot(context))
    contact_time, contact_with = sim.monitor.first_contact(monitor_context)
    run_s = contact_time if (spec.stop_on_first_collision and contact_time is not None) else context.get_time()
    run_s = min(run_s, context.get_time())
    planning_walls = [leg.planning_wall_s for leg in planner_state.log]
    cause = None
    if contact_time is not None:
        before = contact_time - 2 * spec.simulation.log_period_s
        cause = collision_cause(contact_time, contact_with, planner_state.log,
                                moving_names=[m.name for m in scenario.moving_obstacles],
                                measured_q=_logged_at(sim, context, "measured", contact_time),
                                commanded_q=_logged_at(sim, context, "command", contact_time),
                                distances=sim.monitor.distances.by_name,
                                commanded_moving=not np.allclose(_logged_at(sim, context, "command", contact_time),
                                                                 _logged_at(sim, context, "command", before)))
    warning = _contact_warning(scenario.moving_obstacles, contact_time, contact_with)
    summary = RunSummary(
        scenario=spec.name, seed=seed, mode=spec.planning.mode, speed_scaling=spec.speed_scaling,
        planner=_planner_name(spec),
        latency_model=spec.planning.latency, duration_requested_s=spec.duration_s,
        duration_run_s=float(run_s), collided=contact_time is not None, time_to_first_collision_s=contact_time,
        first_collision_with=contact_with, collision_cause=cause, station_fault=_fault_text(ran.fault_code),
        min_clearance_m=sim.monitor.min_clearance(monitor_context),
        legs_completed=planner_state.legs_completed, legs_failed=planner_state.legs_failed,
        planning_time_median_s=float(np.median(planning_walls)) if planning_walls else None,
        planning_time_p95_s=float(np.percentile(planning_walls, 95)) if planning_walls else None,
        wall_time_s=0.0, real_time_factor=0.0,
        wall_time_breakdown_s={"setup": built.setup_s, "simulate": ran.simulate_s,
                               "of_which_planning": float(sum(planning_walls))},
        collision_warning_s=warning,
        **_mode_figures(sim, context, planning_walls, float(run_s), planner_state.legs_completed))
    return summary, planner_state


def _contact_warning(moving_obstacles, contact_time: float | None, contact_with: str | None) -> float | None:
    """Seconds from the contacted obstacle's last unforeseeable change to the contact (None: no
    contact, or not with a scripted moving obstacle)."""
    if contact_time is None:
        return None
    for obstacle in moving_obstacles:
        if obstacle.name == contact_with:
            change = obstacle.motion.last_sudden_change(contact_time)
            return None if change is None else float(contact_time - change)
    return None


def _planner_name(spec) -> str:
    if spec.planning.mode == "predictive":
        return spec.predictive.planner or spec.planner.name
    return spec.planner.name


def _p95(values) -> float | None:
    return float(np.percentile(values, 95)) if len(values) else None


def _mode_figures(sim: SimulationDiagram, context, planning_walls, run_s: float, legs: int) -> dict:
    """The cycle-rate, clearance and compute figures of a run, for either mode."""
    command = sim.loggers["command"].FindLog(context)
    times, q = command.sample_times(), command.data()
    keep = times <= run_s + 1e-9
    steps = np.diff(times[keep])
    still = np.max(np.abs(np.diff(q[:, keep], axis=1)), axis=0) < 1e-7 if keep.sum() > 1 else np.zeros(0, bool)
    clearance = sim.loggers["clearance"].FindLog(context)
    c_keep = clearance.sample_times() <= run_s + 1e-9
    c_steps = np.diff(clearance.sample_times()[c_keep], append=clearance.sample_times()[c_keep][-1:]) \
        if c_keep.any() else np.zeros(0)
    below = clearance.data()[0, c_keep] < 0.02 if c_keep.any() else np.zeros(0, bool)
    figures = dict(legs_per_minute=60.0 * legs / run_s if run_s > 0 else 0.0,
                   time_below_2cm_s=float(np.sum(c_steps[below])), time_stopped_s=float(np.sum(steps[still])),
                   replan_latency_p95_s=_p95(planning_walls),
                   mode_compute_share=float(sum(planning_walls)) / run_s if run_s > 0 else None)
    metrics = getattr(sim.planner, "metrics", None)  # the predictive planner's record
    if metrics is not None:
        figures.update(replans=metrics.replans, retreats=metrics.retreats, stops=metrics.stops,
                       recheck_latency_p95_s=_p95(metrics.recheck_walls), rechecks_reused=metrics.rechecks_reused,
                       replan_latency_p95_s=_p95(metrics.replan_walls),
                       mode_compute_share=metrics.wall_total_s / run_s if run_s > 0 else None,
                       perception_hold_s=metrics.perception_hold_s, tracking_stops=metrics.tracking_stops)
    return figures


def _logged_at(sim: SimulationDiagram, context, key: str, t: float) -> np.ndarray:
    """A logged signal's last sample at or before time t."""
    log = sim.loggers[key].FindLog(context)
    times = log.sample_times()
    index = max(0, int(np.searchsorted(times, t + 1e-9, side="right")) - 1)
    return log.data()[:, index]


def simulate(scenario: LoadedScenario, seed: int, output: Path, *, meshcat: Meshcat | None = None,
             progress: bool = True, realtime_rate: float = 0.0, hardware: bool = False) -> RunSummary:
    """Runs the scenario and writes its results into `output` (replaced atomically).

    build -> run -> summarise -> write. hardware=True swaps the simulated station for the
    hardware station (the physical arm through `rmini driver`), runs at real time, and
    ends the run on a station fault.
    """
    began = time.perf_counter()
    built = build(scenario, seed=seed, meshcat=meshcat, hardware=hardware, realtime_rate=realtime_rate)
    ran = run(built, progress=progress)
    summary, planner_state = summarise(built, ran, seed=seed)
    _write_outputs(built.sim, ran.context, summary, planner_state, output, summary.duration_run_s, began)
    return summary


def _write_outputs(sim: SimulationDiagram, context, summary: RunSummary, planner_state, output: Path,
                   run_s: float, began: float) -> None:
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{output.name}.partial-", dir=output.parent))
    try:
        write_began = time.perf_counter()
        write_timeseries(sim, context, staging / "timeseries.csv", run_s)
        write_joint_plot(sim, context, staging / "joints.png", run_s, summary)
        if sim.visualizer is not None:
            sim.visualizer.PublishRecording()
            (staging / "replay.html").write_text(sim.meshcat.StaticHtml())
        legs = [dataclasses.asdict(leg) for leg in planner_state.log]
        (staging / "legs.json").write_text(json.dumps(legs, indent=1, default=_json_default) + "\n")
        write_events(sim, staging / "events.json")
        summary.wall_time_breakdown_s["write_outputs"] = time.perf_counter() - write_began
        summary.wall_time_s = time.perf_counter() - began
        summary.real_time_factor = summary.duration_run_s / max(summary.wall_time_s, 1e-9)
        (staging / "summary.json").write_text(json.dumps(_finite_or_none(dataclasses.asdict(summary)), indent=2,
                                                         default=_json_default, allow_nan=False) + "\n")
        if output.exists():
            retired = Path(tempfile.mkdtemp(prefix=f".{output.name}.old-", dir=output.parent))
            output.rename(retired / output.name)
            staging.rename(output)
            shutil.rmtree(retired, ignore_errors=True)
        else:
            staging.rename(output)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def _finite_or_none(value):
    """JSON has no infinity: an unmeasured clearance (no obstacle ever present) becomes null."""
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value)}")
