import csv

import pytest
from helpers import REPO, run_rmini

SCENARIO = REPO / "scenarios" / "seed_benchmark.yaml"


def _run(tmp_path, name, seed=3, planners="RRTConnect,PRM"):
    out = tmp_path / name
    result = run_rmini("bench", SCENARIO, "--planners", planners, "--queries", "3", "--seed", seed,
                       "--no-progress", "--output", out)
    assert result.returncode == 0, result.stderr
    return out, result


def test_bench_writes_csv_summary_and_plot(tmp_path):
    out, result = _run(tmp_path, "a")
    rows = list(csv.DictReader((out / "bench.csv").open()))
    assert len(rows) == 6
    assert set(rows[0]) == {"planner", "query", "solved", "planning_time_s", "path_length_rad", "waypoints",
                            "collision_checks", "reason"}
    assert all(r["solved"] == "True" for r in rows)
    summary = (out / "summary.md").read_text()
    assert "| RRTConnect | 3/3 |" in summary and "| PRM | 3/3 |" in summary
    assert "configurations/s" in summary
    # Every returned path re-checked every 0.01 rad without the margin: none collides.
    import json
    report = json.loads((out / "bench.json").read_text())
    assert [r["dense_colliding_samples"] for r in report["rows"]] == [0] * 6
    assert all(f["paths_colliding_dense"] == 0 for f in report["figures"])
    assert "| paths colliding at 0.01 rad |" in summary
    assert (out / "bench.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "nanobind" not in result.stderr


def test_same_seed_gives_the_same_paths(tmp_path):
    # PRM is left out: OMPL grows its roadmap in a second thread, so it is not reproducible.
    def paths(out):
        return [(r["planner"], r["path_length_rad"], r["waypoints"], r["collision_checks"])
                for r in csv.DictReader((out / "bench.csv").open())]
    first, _ = _run(tmp_path, "first", planners="RRTConnect,RRT,KPIECE1")
    second, _ = _run(tmp_path, "second", planners="RRTConnect,RRT,KPIECE1")
    other, _ = _run(tmp_path, "other", seed=4, planners="RRTConnect,RRT,KPIECE1")
    assert paths(first) == paths(second)
    assert paths(first) != paths(other)


def test_bench_before_plans_each_query_also_as_before_lazy_certification(tmp_path):
    out = tmp_path / "before"
    result = run_rmini("bench", SCENARIO, "--planners", "RRTConnect", "--queries", "2", "--before",
                       "--no-progress", "--output", out)
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader((out / "bench.csv").open()))
    assert [r["planner"] for r in rows] == ["RRTConnect"] * 2 + ["RRTConnect (before: every edge certified)"] * 2
    assert all(r["solved"] == "True" for r in rows)
    # Certifying every edge checks more configurations than screening them.
    checks = {r["planner"]: int(r["collision_checks"]) for r in rows}
    assert checks["RRTConnect"] < checks["RRTConnect (before: every edge certified)"]
    summary = (out / "summary.md").read_text()
    assert "Before / after, same run" in summary and "- RRTConnect: solved 2 -> 2 of 2, median" in summary


def test_dense_recheck_counts_configurations_in_collision():
    import numpy as np
    from pydrake.math import RigidTransform

    from rmini_drake.benchmarks.planner_benchmark import dense_colliding_samples
    from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
    from rmini_drake.scene import ShapeSpec
    plate = PlacedObstacle("plate", ShapeSpec("box", (0.6, 0.002, 1.0)), RigidTransform([0.4, 0.0, 0.5]))
    world = PlanningWorld([plate], settings=CollisionSettings(margin=1e-9))
    qa = np.array([0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    qb = qa.copy()
    qb[0] = -0.6
    assert dense_colliding_samples(world, np.array([qa, qb])) > 0
    assert dense_colliding_samples(world, np.array([qa, qa + [0.3, 0, 0, 0, 0, 0]])) == 0


def test_leg_planning_before_after_plans_every_leg_both_ways():
    from rmini_drake.benchmarks.leg_planning_ab import run
    result = run(str(REPO / "scenarios" / "seed_dynamic_50.yaml"), legs=2, seed=7)
    assert result["after"]["solved"] == 2 and result["before"]["solved"] == 2
    assert result["after"]["median_s"] > 0 and result["before"]["p95_s"] > 0


def test_certification_ab_runs_the_three_variants_on_the_same_query():
    from rmini_drake.benchmarks.certification_ab import run
    out = run(str(SCENARIO), "RRTConnect", queries=2, seed=7)
    assert len(out) == 3 and all(f["solved"] == 2 for f in out.values())
    lazy, *certified = out.values()
    assert all(lazy["median_checks"] < f["median_checks"] for f in certified)


def test_reaction_ab_replays_every_reaction_of_a_run_with_both_rankings():
    # The close box (README) entering at 1 s, mid-crossing: the arm must react within the run.
    from rmini_drake.benchmarks.reaction_ab import BASELINE
    from rmini_drake.benchmarks.reaction_ab import run as replay_reactions
    box = {"moving_obstacles[0].shape": "box", "moving_obstacles[0].size": [0.15, 0.15, 0.15],
           "moving_obstacles[0].appear_time_s": 1.0, "moving_obstacles[0].harmonic.axis": [0.0, 1.0, 0.0],
           "moving_obstacles[0].harmonic.center": [0.6, 0.0, 0.45], "moving_obstacles[0].harmonic.amplitude_m": 0.55,
           "moving_obstacles[0].harmonic.frequency_hz": 0.2, "stop_on_first_collision": False}
    from rmini_drake.planning import motion_planner
    # OMPL takes one seed per process (motion_planner.seed_ompl): reuse whatever seeded it already.
    out = replay_reactions(str(REPO / "scenarios" / "seed_dynamic_50.yaml"), box, duration=2.0,
                           seed=motion_planner._seeded_with or 7)
    assert out["reactions"] >= 1
    full, coarse = out["variants"][BASELINE], next(v for k, v in out["variants"].items() if k != BASELINE)
    assert full["same_choice_as_baseline"] == out["reactions"]
    # Never dearer; how much cheaper depends on how many reactions reach the ranking, which a
    # 2 s run with measured latency does not fix (the planner's own test constructs one).
    assert coarse["total_queries"] <= full["total_queries"]
    assert 0 < coarse["total_s"] and 0 < full["total_s"] and len(out["variants"]) == 3


def test_check_cost_measures_both_certificates_and_they_agree():
    from rmini_drake.benchmarks.check_cost import ClearanceCertifier, run
    out = run(str(SCENARIO), queries=2, seed=7, random_configurations=40)
    assert out["solved"] == 2 and out["clearance_ball_certificate"]["paths_certified"] == 2
    assert out["sampled_certificate"]["median_samples"] > 0 and out["check_along_paths_us"] > 0
    # An edge straight through the wall is refused by both certificates.
    from rmini_drake.scenario.loader import build_planning_problem, load_scenario
    problem = build_planning_problem(load_scenario(SCENARIO), parallelism=False)
    world, start, goal = problem.world, problem.start_q, problem.goal_q
    assert not world.edge_free(start, goal)
    assert not ClearanceCertifier(world).edge_free(start, goal)
    # A short free step is certified by both.
    step = start + 0.05
    assert world.edge_free(start, step) and ClearanceCertifier(world).edge_free(start, step)


def test_planner_floor_is_a_lower_bound_of_what_the_planners_take():
    from rmini_drake.benchmarks.planner_floor import run
    out = run(str(SCENARIO), planners=("RRTConnect", "PRM"), queries=3, seed=7)
    assert out["one_check_us"] > 0 and out["one_ompl_edge_with_python_call_us"] > 0
    assert out["synthetic_edges_per_query"] > 1  # the slab made the synthetic tree grow round it
    for name, p in out["planners"].items():
        assert p["solved"] == 3 and p["median_edges"] >= 1 and p["median_certificate_samples"] > 0
        # The floor counts only what every query must pay; were it above what the queries took
        # (beyond this machine's noise between the two measurements) it would not be a floor.
        assert 0 < p["floor_median_ms"] <= 1.5 * p["median_ms"], (name, p)
        assert p["floor_over_target"] == p["floor_median_ms"] / p["target_median_ms"]


def test_recheck_ab_replays_every_recheck_of_a_run_in_each_variant():
    # The cylinder entering at 1 s: a 3 s predictive run re-checks its legs against it.
    from rmini_drake.benchmarks.recheck_ab import BASELINE, EVERY_FAR_SAMPLE, ONE_PER_POSE, REFINED_TO_THE_END, REPEAT
    from rmini_drake.benchmarks.recheck_ab import run as replay_rechecks
    from rmini_drake.planning import motion_planner
    out = replay_rechecks(str(REPO / "scenarios" / "seed_dynamic_50.yaml"),
                          {"moving_obstacles[0].appear_time_s": 1.0, "stop_on_first_collision": False},
                          duration=3.0, seed=motion_planner._seeded_with or 7)
    n = out["rechecks"]
    assert n >= 50 and out["simulated_s"] == pytest.approx(3.0)
    variants = out["variants"]
    named = {BASELINE, REFINED_TO_THE_END, EVERY_FAR_SAMPLE, REPEAT, ONE_PER_POSE}
    assert set(variants) >= named and len(variants) == 6
    # The same inputs and a cache of its own: the repeat answers as the first did, every time.
    assert variants[REPEAT]["same_answer_as_baseline"] == n
    assert variants[REPEAT]["total_queries"] == variants[BASELINE]["total_queries"]
    default = next(v for k, v in variants.items() if k not in named)
    assert default["recheck_coarseness"] < 1.0 and not default["refined_to_the_end"] and default["far_stride"] > 1
    # Both resolutions sound; they may differ only on near misses, at the edge of the react margin.
    assert default["same_decision_as_baseline"] >= 0.9 * n
    # Not refining beyond the reaction horizon changes no reaction, and costs no more queries.
    every = variants[EVERY_FAR_SAMPLE]
    assert every["same_reaction_time_as_refined_to_the_end"] == n
    assert every["total_queries"] <= variants[REFINED_TO_THE_END]["total_queries"]
    # Fewer samples beyond it: the same reactions but where the last sample within the horizon
    # now neighbours a farther one (its allowance larger).
    assert default["same_reaction_time_as_refined_to_the_end"] >= 0.97 * n
    # A held pose's stack of distances only proves more samples clear without a query: the
    # same answers as one distance per pose, for no more queries.
    one = variants[ONE_PER_POSE]
    assert one["same_answer_as_baseline"] == default["same_answer_as_baseline"]
    assert one["same_reaction_time_as_refined_to_the_end"] == default["same_reaction_time_as_refined_to_the_end"]
    assert default["total_queries"] <= one["total_queries"]
