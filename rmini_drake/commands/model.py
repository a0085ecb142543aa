"""`rmini model check` and `rmini model generate`."""

from __future__ import annotations

import numpy as np

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.model_facts import jacobian_rank_report, solve_eq41_poses, wrist_axes_miss_distance
from rmini_drake.newton_ik import NewtonIk
from rmini_drake.paper import BENCHMARK_BOX_POSE, BENCHMARK_BOX_SIZE
from rmini_drake.paths import ROBOT_DESCRIPTION_YAML, ROBOT_URDF
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.poses import pose_from_paper_form
from rmini_drake.robot_description import load_robot_description
from rmini_drake.scene.shapes import ShapeSpec
from rmini_drake.urdf_generator import generate_urdf


def add_parser(subparsers):
    parser = subparsers.add_parser("model", help="check or regenerate the r_mini model")
    actions = parser.add_subparsers(dest="model_action", required=True)
    check = actions.add_parser("check", help="load the model, print its facts, solve the eq. 4.1 poses")
    check.set_defaults(func=run_check)
    generate = actions.add_parser("generate", help="regenerate the packaged r_mini.urdf from r_mini.yaml")
    generate.add_argument("--check", action="store_true",
                          help="do not write; exit 1 if the committed URDF is out of date")
    generate.set_defaults(func=run_generate)


def run_generate(args) -> int:
    text = generate_urdf(load_robot_description(ROBOT_DESCRIPTION_YAML))
    current = ROBOT_URDF.read_text() if ROBOT_URDF.exists() else ""
    if args.check:
        print(f"{ROBOT_URDF}: {'up to date' if current == text else 'OUT OF DATE'}")
        return 0 if current == text else 1
    ROBOT_URDF.write_text(text)
    print(f"wrote {ROBOT_URDF}")
    return 0


def _line(label: str, ok: bool, detail: str) -> bool:
    print(f"  [{'ok' if ok else 'FAIL'}] {label}: {detail}")
    return ok


def _fmt_q(q) -> str:
    return "[" + ", ".join(f"{v:+.4f}" for v in q) + "]"


def run_check(args) -> int:
    description = load_robot_description(ROBOT_DESCRIPTION_YAML)
    kinematics = ArmKinematics.create(ROBOT_URDF, description)
    ik = NewtonIk(kinematics)
    print(f"r_mini model check: {ROBOT_URDF} (generated from {ROBOT_DESCRIPTION_YAML.name})")
    print("  modified DH:  alpha_{i-1} [deg]   a_{i-1} [m]   d_i [m]   limits [rad]   vel [rad/s]")
    for row in description.dh:
        lim = description.joints[row.joint]
        print(f"    {row.joint}:  {np.degrees(row.alpha):8.1f}  {row.a:10.3f}  {row.d:8.3f}"
              f"   [{lim.lower:+.3f}, {lim.upper:+.3f}]   {lim.velocity:.2f}")
    results = []
    up_to_date = ROBOT_URDF.read_text() == generate_urdf(description)
    results.append(_line("URDF matches its generator", up_to_date,
                         "yes" if up_to_date else "run `rmini model generate`"))
    rank = jacobian_rank_report(kinematics)
    results.append(_line("Jacobian rank", rank.min_rank == 6,
                         f"min rank {rank.min_rank} over {rank.samples} random configurations "
                         f"(smallest singular value {rank.smallest_singular_value:.2e})"))
    rng = np.random.default_rng(1)
    misses = [wrist_axes_miss_distance(kinematics, rng.uniform(ik.lower, ik.upper))[1] for _ in range(20)]
    results.append(_line("wrist axes 4, 5, 6 meet in one point (Pieper)", max(misses) < 1e-9,
                         f"largest miss {max(misses):.1e} m over 20 configurations"))
    home = description.configurations["home"]
    solutions = solve_eq41_poses(ik, home)
    for name, result in solutions.items():
        results.append(_line(f"eq. 4.1 {name} pose reachable from home", result.converged,
                             f"residual {result.residual:.1e}, {result.iterations} iterations, "
                             f"q = {_fmt_q(result.q)}"))
    floor_only = PlanningWorld(settings=_serial())
    for name, q in description.configurations.items():
        free = floor_only.config_free(q)
        results.append(_line(f"configuration '{name}' free of self-collision and floor", free,
                             "free" if free else f"contacts {floor_only.colliding_pairs(q)}"))
    wall = PlacedObstacle("benchmark_box", ShapeSpec("box", BENCHMARK_BOX_SIZE),
                          pose_from_paper_form(BENCHMARK_BOX_POSE))
    wall_world = PlanningWorld([wall], settings=_serial())
    for name, result in solutions.items():
        free = result.converged and wall_world.config_free(result.q)
        results.append(_line(f"eq. 4.1 {name} solution free of the §4.1 box", free,
                             f"clearance {wall_world.clearance(result.q):.3f} m"))
    failed = results.count(False)
    print(f"model check: {len(results) - failed} passed, {failed} failed")
    return 0 if failed == 0 else 1


def _serial() -> CollisionSettings:
    return CollisionSettings(parallelism=False)

