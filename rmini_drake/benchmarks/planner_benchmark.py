"""The planner benchmark (the paper's §4.1, Fig. 5): N queries per planner on a scenario.

Every query plans the scenario's initial -> goal from scratch. The initial and goal poses
are resolved to joints once (Newton IK, nearest branch; its time is reported apart), so
a query's planning time covers planning, simplification and the re-verification of the
returned path. Figures are computed in this run only, and the peer (mplib), when asked
for, plans the same joint-space query in the same run.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from rmini_drake.atomic_files import atomic_write, atomic_write_text
from rmini_drake.paper import FIG5_MEAN_PLANNING_TIME_S
from rmini_drake.planning.motion_planner import MotionPlanner, seed_ompl
from rmini_drake.planning.task_space_rrt import TASK_SPACE_RRT
from rmini_drake.planning.world import PlanningWorld
from rmini_drake.scenario.loader import LoadedScenario, PlanningProblem, build_planning_problem

CSV_COLUMNS = ("planner", "query", "solved", "planning_time_s", "path_length_rad", "waypoints",
               "collision_checks", "reason")
DEFAULT_PLANNERS = ("RRT", "RRTConnect", "PRM", "RRTstar", "KPIECE1", "BKPIECE1", "LBKPIECE1")


@dataclass
class PlannerFigures:
    planner: str
    queries: int
    solved: int
    mean_s: float | None
    median_s: float | None
    p95_s: float | None
    median_path_length_rad: float | None
    median_collision_checks: float | None
    # Solved paths with a colliding configuration when re-checked every DENSE_CHECK_STEP_RAD
    # (Euclidean joint step) without the margin, after timing: the certificate says 0.
    paths_colliding_dense: int | None = None

    @classmethod
    def from_rows(cls, planner: str, rows: list[dict]) -> PlannerFigures:
        solved = [r for r in rows if r["solved"]]
        times = np.array([r["planning_time_s"] for r in rows])
        return cls(planner, len(rows), len(solved),
                   float(times.mean()) if len(times) else None,
                   float(np.median(times)) if len(times) else None,
                   float(np.percentile(times, 95)) if len(times) else None,
                   float(np.median([r["path_length_rad"] for r in solved])) if solved else None,
                   float(np.median([r["collision_checks"] for r in rows])) if rows else None,
                   sum(1 for r in solved if r.get("dense_colliding_samples")))


@dataclass
class BenchmarkReport:
    scenario: str
    seed: int
    queries: int
    time_limit_s: float
    margin_m: float
    start_q: list[float]
    goal_q: list[float]
    goal_ik_time_s: float
    checker_configs_per_second: float
    rows: list[dict] = field(default_factory=list)
    figures: list[PlannerFigures] = field(default_factory=list)
    peer: dict | None = None


def measure_checker_throughput(problem: PlanningProblem, count: int = 4000, seed: int = 0) -> float:
    """Batched collision checks per second on random in-limit configurations of this scene."""
    world = problem.world
    rng = np.random.default_rng(seed)
    lower, upper = problem.ik.lower, problem.ik.upper
    configs = [world.full_configuration(rng.uniform(lower, upper)) for _ in range(count)]
    world.checker.CheckConfigsCollisionFree(configs[:100])  # warm up the per-thread contexts
    began = time.perf_counter()
    world.checker.CheckConfigsCollisionFree(configs)
    return count / (time.perf_counter() - began)


# The planner as it was before lazy certification, run beside ours by `--before`:
# every edge a planner looks at certified, one edge's samples spread over all cores.
BEFORE_SUFFIX = " (before: every edge certified)"
DENSE_CHECK_STEP_RAD = 0.01  # as the peer's re-check


def dense_colliding_samples(world: PlanningWorld, path: np.ndarray, step: float = DENSE_CHECK_STEP_RAD) -> int:
    """Configurations in collision (no margin) along a joint path sampled every `step` rad."""
    count = 0
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        samples = [world.full_configuration(a + (b - a) * (k / n)) for k in range(n + 1)]
        count += sum(not free for free in world.checker.CheckConfigsCollisionFree(samples))
    return count


def _before_world(world: PlanningWorld) -> PlanningWorld:
    return PlanningWorld(world.static_obstacles, world.moving_obstacles,
                         settings=dataclasses.replace(world.settings, parallel_edges=True))


def run_planner_benchmark(scenario: LoadedScenario, planners: list[str], queries: int,
                          time_limit_s: float, seed: int, progress: bool = True,
                          before: bool = False) -> BenchmarkReport:
    """Plans `queries` queries per planner; with `before`, each query is also planned, right
    after ours, by the planner as it was before lazy certification (same process, same run)."""
    seed_ompl(seed)
    problem = build_planning_problem(scenario)
    probe = MotionPlanner(problem.world, scenario.planner_settings(planners[0], time_limit_s), problem.ik)
    _, goal_ik_time = probe.resolve_goal(problem.goal, problem.start_q)
    report = BenchmarkReport(scenario=scenario.spec.name, seed=seed, queries=queries, time_limit_s=time_limit_s,
                             margin_m=problem.world.settings.margin, start_q=problem.start_q.tolist(),
                             goal_q=problem.goal_q.tolist(), goal_ik_time_s=goal_ik_time,
                             checker_configs_per_second=measure_checker_throughput(problem, seed=seed))
    bar = tqdm(total=len(planners) * queries * (2 if before else 1), desc="planning", unit="query",
               disable=not progress, leave=False)
    # (TaskSpaceRRT's 'before' plans in the world as it is: this one is for the others.)
    before_world = _before_world(problem.world) if before and any(
        n != TASK_SPACE_RRT for n in planners) else None
    static = problem.world.static_obstacles
    dense_world = PlanningWorld(static, settings=dataclasses.replace(problem.world.settings, margin=1e-9))
    for name in planners:
        settings = scenario.planner_settings(name, time_limit_s)
        variants = [(name, MotionPlanner(problem.world, settings, problem.ik))]
        if before and name == TASK_SPACE_RRT:
            # As it was: one tree (RRT, OMPL's goal bias), every edge certified, no restarts.
            as_it_was = dict(trees="single", screen_coarseness=1.0, restart_first_s=float("inf"))
            variants.append((name + BEFORE_SUFFIX, MotionPlanner(problem.world, settings, problem.ik,
                                                                 task_space_options=as_it_was)))
        elif before:
            old = dataclasses.replace(settings, screen_coarseness=1.0, screened_attempts=0)
            variants.append((name + BEFORE_SUFFIX, MotionPlanner(before_world, old, problem.ik)))
        rows: dict[str, list[dict]] = {label: [] for label, _ in variants}
        for query in range(queries):
            for label, planner in variants:
                bar.set_postfix_str(label)
                result = planner.plan(problem.start_q, problem.goal)
                rows[label].append({"planner": label, "query": query, "solved": result.solved,
                                    "planning_time_s": result.planning_time_s,
                                    "path_length_rad": result.path_length_rad if result.solved else None,
                                    "waypoints": result.waypoints, "collision_checks": result.collision_checks,
                                    "reason": result.reason, "path": result.path})
                bar.update(1)
        for label, _ in variants:
            for row in rows[label]:  # after timing: re-check every path densely, without the margin
                path = row.pop("path")
                row["dense_colliding_samples"] = dense_colliding_samples(dense_world, path) if row["solved"] else None
            report.rows += rows[label]
            report.figures.append(PlannerFigures.from_rows(label, rows[label]))
    bar.close()
    return report


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{1e3 * value:.2f}"


def format_summary(report: BenchmarkReport) -> str:
    lines = [f"# Planner benchmark: {report.scenario}", "",
             f"{report.queries} queries per planner, {report.time_limit_s:g} s limit each, seed {report.seed}. "
             f"Start and goal joints resolved once by Newton IK ({1e3 * report.goal_ik_time_s:.1f} ms): "
             f"start {np.round(report.start_q, 4).tolist()}, goal {np.round(report.goal_q, 4).tolist()}.",
             "",
             f"Collision checking: Drake SceneGraphCollisionChecker, clearance margin {report.margin_m} m; "
             f"edges certified by sampling at most {2 * report.margin_m:.3f} m of point motion apart "
             f"(no point of the arm moves more than that between samples, so no obstacle can be skipped). "
             f"Batched throughput on this scene: {report.checker_configs_per_second:,.0f} configurations/s.",
             "", "Planning time = planning + simplification + re-verification of the returned path. "
                 "Planners plan on screened edges (sampled 3x, RRT 10x, sparser than certified; a screen "
                 "rejects only for a real conflict) and only the returned path is certified; a path that "
                 "fails certification is planned again, the last attempt on certified edges.", "",
             f"Paths colliding: solved paths with a configuration in collision (no margin) when "
             f"re-checked every {DENSE_CHECK_STEP_RAD} rad after timing.", "",
             "| planner | success | mean ms | median ms | p95 ms | paper mean ms | median path rad | median checks "
             f"| paths colliding at {DENSE_CHECK_STEP_RAD} rad |",
             "|---|---|---|---|---|---|---|---|---|"]
    for f in report.figures:
        paper = FIG5_MEAN_PLANNING_TIME_S.get(f.planner)
        lines.append(f"| {f.planner} | {f.solved}/{f.queries} | {_ms(f.mean_s)} | {_ms(f.median_s)} | "
                     f"{_ms(f.p95_s)} | {_ms(paper)} | "
                     f"{'-' if f.median_path_length_rad is None else f'{f.median_path_length_rad:.2f}'} | "
                     f"{'-' if f.median_collision_checks is None else f'{f.median_collision_checks:.0f}'} | "
                     f"{'-' if f.paths_colliding_dense is None else f.paths_colliding_dense} |")
    befores = [(f, next((o for o in report.figures if o.planner + BEFORE_SUFFIX == f.planner), None))
               for f in report.figures if f.planner.endswith(BEFORE_SUFFIX)]
    if befores:
        lines += ["", "Before / after, same run (each query planned by both, one after the other; "
                      "'before' certifies every edge the planner looks at, one edge over all cores; "
                      f"{TASK_SPACE_RRT}'s is also one tree, as Algorithm 2 is written, without restarts):", ""]
        for old, new in befores:
            if new is not None and new.median_s and old.median_s:
                lines.append(f"- {new.planner}: solved {old.solved} -> {new.solved} of {new.queries}, "
                             f"median {_ms(old.median_s)} -> {_ms(new.median_s)} ms "
                             f"({old.median_s / new.median_s:.2f}x), p95 {_ms(old.p95_s)} -> {_ms(new.p95_s)} ms "
                             f"({old.p95_s / new.p95_s:.2f}x)")
    if report.peer is not None:
        lines += ["", *format_peer(report)]
    return "\n".join(lines) + "\n"


def _peer_runs(peer: dict) -> list[dict]:
    """Every peer run of the report (one per setting; a single run from an older report)."""
    return [r for r in peer.get("settings", [peer]) if not r.get("error")]


def _peer_name(peer: dict, run: dict) -> str:
    label = run.get("label")
    return f"mplib:{peer.get('planner')}" + (f" [{label}]" if label else "")


def format_peer(report: BenchmarkReport) -> list[str]:
    peer = report.peer
    lines = [f"## Peer: mplib {peer.get('mplib_version')} ({peer.get('planner')}), same queries, same run", ""]
    if peer.get("error") and not _peer_runs(peer):
        return lines + [f"Not available: {peer['error']}"]
    ours = next((f for f in report.figures if f.planner == peer.get("planner")), None)
    interleaved = peer.get("ours_interleaved")
    if interleaved:
        # Ours again, taking turns with the peer in blocks of queries: the load of a shared
        # machine changes within a run, so the ratios use these timings.
        ours = PlannerFigures(peer.get("planner"), len(interleaved["rows"]), interleaved["solved"], None,
                              interleaved["median_s"], interleaved["p95_s"], None, None)
        lines += [f"Ours ({peer.get('planner')}) and each mplib setting took turns in blocks of "
                  f"{peer.get('block_queries')} queries; ours in these turns: {ours.solved}/{ours.queries} "
                  f"solved, median {_ms(ours.median_s)} ms, p95 {_ms(ours.p95_s)} ms. The ratios below use "
                  f"these.", ""]
    lines += ["mplib's time is its `OMPLPlanner.plan` call (solve + its simplification when on, no "
              "re-verification); ours includes simplification and certification of the returned path. "
              "Ratio > 1: ours faster.", "",
              "| mplib setting | rrt_range | simplify | success | median ms | p95 ms | paths colliding at "
              f"{peer.get('dense_check_step_rad')} rad | median ratio (mplib / ours) | p95 ratio |",
              "|---|---|---|---|---|---|---|---|---|"]
    for run in peer.get("settings", [peer]):
        if run.get("error"):
            lines.append(f"| {run.get('label', '-')} | - | - | - | - | - | - | - | not available: {run['error']} |")
            continue
        solved = sum(r["solved"] for r in run["rows"])
        ratio = p95_ratio = "-"
        if ours is not None and ours.median_s and run.get("median_s"):
            ratio = f"{run['median_s'] / ours.median_s:.2f}x"
            p95_ratio = f"{run['p95_s'] / ours.p95_s:.2f}x"
        fastest = " (fastest)" if run.get("label") and run.get("label") == peer.get("fastest") else ""
        range_text = "OMPL default" if not run.get("rrt_range") else f"{run['rrt_range']:g}"
        lines.append(f"| {run.get('label', '-')}{fastest} | {range_text} | {run.get('simplify')} | "
                     f"{solved}/{len(run['rows'])} | {_ms(run['median_s'])} | {_ms(run['p95_s'])} | "
                     f"{run.get('paths_colliding_when_densely_checked')} | {ratio} | {p95_ratio} |")
    lines += ["",
              f"- mplib's resolution: OMPL's default 1 % of each joint's range per check "
              f"(up to {peer.get('resolution_max_euclidean_step_rad', float('nan')):.3f} rad Euclidean "
              f"between checks), no padding; ours: certified, <= {2 * report.margin_m:.3f} m of point "
              f"motion between checks with a {report.margin_m} m margin (0 paths can collide)."]
    if ours is not None and ours.median_s and peer.get("median_s"):
        lines.append(f"- ratio of medians (mplib / ours) against mplib's fastest setting "
                     f"({peer.get('fastest') or 'the only one'}): {peer['median_s'] / ours.median_s:.2f}x")
    return lines


def _write_csv(report: BenchmarkReport, path: Path) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=CSV_COLUMNS)
    writer.writeheader()
    for row in report.rows:
        writer.writerow({k: row[k] for k in CSV_COLUMNS})
    if report.peer:
        for run in _peer_runs(report.peer):
            for row in run["rows"]:
                writer.writerow({"planner": _peer_name(report.peer, run), "query": row["query"],
                                 "solved": row["solved"], "planning_time_s": row["planning_time_s"],
                                 "path_length_rad": row["path_length_rad"], "waypoints": row["waypoints"],
                                 "collision_checks": "", "reason": row.get("status", "")})
    atomic_write_text(path, buffer.getvalue())


def _write_plot(report: BenchmarkReport, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels, data = [], []
    for f in report.figures:
        labels.append(f.planner)
        data.append([r["planning_time_s"] for r in report.rows if r["planner"] == f.planner])
    if report.peer:
        for run in _peer_runs(report.peer):
            labels.append(_peer_name(report.peer, run))
            data.append([r["planning_time_s"] for r in run["rows"]])
    fig, ax = plt.subplots(figsize=(max(6.0, 1.1 * len(labels)), 4.5))
    ax.boxplot(data, showfliers=True)
    ax.set_xticks(range(1, len(labels) + 1), labels, rotation=30, ha="right")
    ax.set_yscale("log")
    ax.set_ylabel("planning time [s] (log)")
    ax.set_title(f"{report.scenario}: {report.queries} queries per planner")
    marked = False
    for i, label in enumerate(labels, start=1):
        if label in FIG5_MEAN_PLANNING_TIME_S:
            ax.scatter([i], [FIG5_MEAN_PLANNING_TIME_S[label]], marker="*", s=160, color="crimson", zorder=3,
                       label=None if marked else "paper Fig. 5 mean (MoveIt)")
            marked = True
    if marked:
        ax.legend(loc="upper left")
    ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=120))
    plt.close(fig)


def write_report(report: BenchmarkReport, output: Path) -> Path:
    """bench.csv, bench.json, bench.png, then summary.md (written last: the run is complete)."""
    output.mkdir(parents=True, exist_ok=True)
    _write_csv(report, output / "bench.csv")
    as_dict = {k: v for k, v in report.__dict__.items() if k != "figures"}
    as_dict["figures"] = [f.__dict__ for f in report.figures]
    atomic_write_text(output / "bench.json", json.dumps(as_dict, indent=2, default=float) + "\n")
    _write_plot(report, output / "bench.png")
    return atomic_write_text(output / "summary.md", format_summary(report))
