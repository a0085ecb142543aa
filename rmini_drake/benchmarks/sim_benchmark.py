"""Simulation benchmark: real-time factor of a scenario run, and where the wall time goes.

The real-time factor is that of a plain run; a second, profiled run (cProfile) of the
same deterministic scenario attributes its cumulative times to
the parts of the diagram: leg planning, time parameterisation, the collision monitor,
the Python systems evaluated every step, writing outputs; the rest of the simulator's
time is Drake's C++ (plant, SceneGraph, loggers, meshcat). As a baseline in the same run,
the arm station alone (plant + PD, no planner, monitor or obstacles) is simulated for
the same duration: the ratio says what the whole diagram costs over bare physics.
"""

from __future__ import annotations

import cProfile
import dataclasses
import json
import pstats
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from rmini_drake.atomic_files import atomic_write_text
from rmini_drake.scenario.loader import LoadedScenario
from rmini_drake.station.sim import make_sim_station

# (label, file suffix, function name) -> cumulative time of that function.
PARTS = [
    ("leg planning (OMPL + Drake checks)", "planning/motion_planner.py", "plan"),
    ("time parameterisation (Toppra + spline check)", "planning/leg_trajectory.py", "time_leg"),
    ("collision monitor (10 ms)", "systems/collision_monitor.py", "_update"),
    ("command follower (every step)", "systems/command_follower.py", "_calc"),
    ("moving obstacles (pose and state outputs)", "systems/moving_obstacle.py", "_calc_pose"),
    ("moving obstacles (pose and state outputs)", "systems/moving_obstacle.py", "_calc_state"),
    ("writing outputs (csv, plot, replay)", "simulation/runner.py", "_write_outputs"),
    ("set-up (IK, worlds, diagram)", "scenario/loader.py", "build_planning_problem"),
    ("set-up (IK, worlds, diagram)", "simulation/diagram_builder.py", "build_simulation"),
]


def station_baseline_s(scenario: LoadedScenario, duration: float, q0) -> float:
    """Wall time of the bare station (plant + PD) holding q0 for `duration` seconds."""
    handles = make_sim_station(static_obstacles=[], moving_obstacles=[], time_step=scenario.spec.simulation.time_step_s,
                               urdf_path=scenario.robot_model, initial_position=q0)
    builder = DiagramBuilder()
    station = builder.AddSystem(handles.diagram)
    source = builder.AddSystem(ConstantVectorSource(np.asarray(q0)))
    builder.Connect(source.get_output_port(), station.GetInputPort("r_mini.position"))
    simulator = Simulator(builder.Build())
    began = time.perf_counter()
    simulator.AdvanceTo(duration)
    return time.perf_counter() - began


def _cumulative(stats: pstats.Stats, suffix: str, name: str) -> float:
    total = 0.0
    for (filename, _line, function), (_cc, _nc, _tt, cumulative, _callers) in stats.stats.items():
        if function == name and filename.replace("\\", "/").endswith(suffix):
            total += cumulative
    return total


def run_sim_benchmark(scenario: LoadedScenario, seed: int, stop_on_collision: bool, output: Path) -> dict:
    from rmini_drake.simulation.runner import simulate

    if not stop_on_collision:
        scenario = dataclasses.replace(scenario, spec=dataclasses.replace(scenario.spec, stop_on_first_collision=False))
    profiler = cProfile.Profile()
    with tempfile.TemporaryDirectory(prefix="rmini_bench_sim_") as tmp:
        # The real-time factor comes from a plain run; a second, profiled run (cProfile slows
        # Python code) says where the time goes. Runs are deterministic (fixed latency).
        began = time.perf_counter()
        summary = simulate(scenario, seed, Path(tmp) / "plain", progress=False)
        wall = time.perf_counter() - began
        profiled_began = time.perf_counter()
        profiler.enable()
        simulate(scenario, seed, Path(tmp) / "profiled", progress=False)
        profiler.disable()
        profiled_wall = time.perf_counter() - profiled_began
    stats = pstats.Stats(profiler)
    parts: dict[str, float] = {}
    for label, suffix, name in PARTS:
        parts[label] = parts.get(label, 0.0) + _cumulative(stats, suffix, name)
    in_profile = sum(parts.values())
    parts["Drake C++ (plant, SceneGraph, loggers, meshcat) and the rest"] = max(0.0, profiled_wall - in_profile)
    from rmini_drake.scenario.loader import build_planning_problem
    baseline = station_baseline_s(scenario, summary.duration_run_s, build_planning_problem(scenario).start_q)
    report = {"scenario": scenario.spec.name, "seed": seed, "stop_on_first_collision": stop_on_collision,
              "simulated_s": summary.duration_run_s, "wall_s": wall, "real_time_factor": summary.duration_run_s / wall,
              "legs_completed": summary.legs_completed, "legs_failed": summary.legs_failed,
              "leg_planning_median_s": summary.planning_time_median_s,
              "leg_planning_p95_s": summary.planning_time_p95_s,
              "collided": summary.collided, "time_to_first_collision_s": summary.time_to_first_collision_s,
              "profiled_wall_s": profiled_wall, "parts_profiled_s": parts, "station_baseline_s": baseline,
              "ratio_full_over_station": wall / baseline if baseline > 0 else None,
              "note": "times under cProfile, which adds overhead to Python code (most to small, frequent calls)"}
    output.mkdir(parents=True, exist_ok=True)
    atomic_write_text(output / "bench_sim.json", json.dumps(report, indent=2) + "\n")
    return report


def _ms(seconds: float | None) -> str:
    return "-" if seconds is None else f"{1e3 * seconds:.1f}"


def format_report(report: dict) -> str:
    lines = [f"Simulation benchmark: {report['scenario']} (seed {report['seed']}), "
             f"{report['simulated_s']:.1f} s simulated in {report['wall_s']:.1f} s of wall time: "
             f"{report['real_time_factor']:.1f}x real time"
             + ("" if report["stop_on_first_collision"] else " (collisions do not stop the run)"),
             f"  legs completed {report['legs_completed']}, failed {report['legs_failed']}; leg planning "
             f"(wall time per leg, plain run) median {_ms(report.get('leg_planning_median_s'))} ms, "
             f"p95 {_ms(report.get('leg_planning_p95_s'))} ms", "",
             f"  where the time goes (a second run under cProfile: {report['profiled_wall_s']:.1f} s)",
             f"  {'':60s} {'s':>8s} {'share':>7s}"]
    for label, seconds in sorted(report["parts_profiled_s"].items(), key=lambda kv: -kv[1]):
        lines.append(f"  {label:60s} {seconds:8.2f} {100 * seconds / report['profiled_wall_s']:6.1f}%")
    lines += ["", f"  baseline, same run: the bare station (plant + PD) for the same {report['simulated_s']:.0f} s: "
                  f"{report['station_baseline_s']:.2f} s; full diagram / station = "
                  f"{report['ratio_full_over_station']:.1f}x", f"  ({report['note']})"]
    return "\n".join(lines)
