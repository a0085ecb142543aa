"""IK benchmark: the Newton solver vs Drake's optimisation-based InverseKinematics.

Both solve the same random reachable targets from the same nearby seeds. A solve counts
as a success only when the returned joints put the tool within the Newton solver's
combined error norm (|[w; dp]| < epsilon) of the target, whatever the solver says, so
"equal success" means the same thing on both sides. Throughput is solves per second of
wall time, measured in the same run, and reported as a ratio.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.newton_ik import PAPER_EPSILON, NewtonIk
from rmini_drake.poses import rotation_error_vector


@dataclass(frozen=True)
class SolverFigures:
    solver: str
    targets: int
    successes: int
    success_rate: float
    solves_per_second: float
    median_solve_ms: float


def pose_error_norm(kinematics: ArmKinematics, q, target) -> float:
    pose = kinematics.tool_pose(q)
    error = np.concatenate([rotation_error_vector(target.rotation().matrix(), pose.rotation().matrix()),
                            target.translation() - pose.translation()])
    return float(np.linalg.norm(error))


def make_targets(kinematics: ArmKinematics, count: int, seed: int, seed_noise: float = 0.2):
    """Random reachable targets (FK of random joints) and seeds near their joints."""
    rng = np.random.default_rng(seed)
    targets, seeds = [], []
    for _ in range(count):
        q = rng.uniform(kinematics.lower, kinematics.upper)
        targets.append(kinematics.tool_pose(q))
        seeds.append(np.clip(q + rng.normal(0.0, seed_noise, 6), kinematics.lower, kinematics.upper))
    return targets, seeds


class DrakeOptimizationIk:
    """Drake's InverseKinematics with bounds that imply the Newton solver's epsilon."""

    def __init__(self, kinematics: ArmKinematics, epsilon: float):
        self.kinematics = kinematics
        # Per-axis position box and orientation cone chosen so that any feasible answer
        # has |[w; dp]| <= sqrt(3 b^2 + b^2) = 2 b = 0.8 epsilon.
        self.bound = 0.4 * epsilon

    def solve(self, target, seed) -> np.ndarray:
        kin = self.kinematics
        ik = InverseKinematics(kin.plant)
        p = target.translation()
        ik.AddPositionConstraint(kin.tool_frame, np.zeros(3), kin.world_frame, p - self.bound, p + self.bound)
        ik.AddOrientationConstraint(kin.world_frame, target.rotation(), kin.tool_frame, RotationMatrix(),
                                    self.bound)
        prog = ik.get_mutable_prog()
        prog.SetInitialGuess(ik.q(), seed)
        result = Solve(prog)
        return result.GetSolution(ik.q())


def run_ik_benchmark(targets: int = 1000, optimisation_targets: int = 200, rounds: int = 3,
                     seed: int = 0, epsilon: float = PAPER_EPSILON) -> dict:
    """Runs both solvers on the same targets in alternating rounds, in one process.

    Each round times the Newton solver over all targets, then the optimisation-based
    solver over a prefix (it is much slower); alternating rounds spread the machine's
    noise over both. Solves per second = solves / summed wall time over all rounds.
    """
    kinematics = ArmKinematics.create()
    newton = NewtonIk(kinematics, tolerance=epsilon)
    drake_ik = DrakeOptimizationIk(kinematics, epsilon)
    solvers = {"newton_raphson": (lambda t, s: newton.solve(t, s).q, targets),
               "drake_inverse_kinematics": (drake_ik.solve, min(optimisation_targets, targets))}
    poses, seeds = make_targets(kinematics, targets, seed)
    durations = {name: [] for name in solvers}
    answers = {}
    for _ in range(rounds):
        for name, (solve, count) in solvers.items():
            round_answers = []
            for target, start_q in zip(poses[:count], seeds[:count]):
                start = time.perf_counter()
                round_answers.append(solve(target, start_q))
                durations[name].append(time.perf_counter() - start)
            answers[name] = round_answers  # deterministic solvers: every round answers alike
    figures = []
    for name, (_, count) in solvers.items():
        successes = sum(pose_error_norm(kinematics, q, t) < epsilon for q, t in zip(answers[name], poses))
        d = durations[name]
        figures.append(SolverFigures(name, count, int(successes), successes / count, len(d) / sum(d),
                                     1e3 * float(np.median(d))))
    return {"epsilon": epsilon, "seed": seed, "seed_noise_rad": 0.2, "rounds": rounds,
            "solvers": [asdict(f) for f in figures],
            "speedup_newton_over_drake": figures[0].solves_per_second / figures[1].solves_per_second}


def format_report(report: dict) -> str:
    lines = [f"IK benchmark: random reachable targets, seeds within N(0, {report['seed_noise_rad']} rad) "
             f"of the true joints, success = |[w; dp]| < {report['epsilon']}",
             f"{'solver':28s} {'targets':>8s} {'success':>9s} {'solves/s':>10s} {'median ms':>10s}"]
    for s in report["solvers"]:
        lines.append(f"{s['solver']:28s} {s['targets']:8d} {100 * s['success_rate']:8.1f}% "
                     f"{s['solves_per_second']:10.0f} {s['median_solve_ms']:10.3f}")
    lines.append(f"speed-up (Newton / Drake IK, solves per second, same run): "
                 f"{report['speedup_newton_over_drake']:.1f}x")
    return "\n".join(lines)


def write_report(report: dict, output_dir: Path) -> Path:
    output_dir.mkdir(parents=True, exist_ok=True)
    path = output_dir / "ik_bench.json"
    path.write_text(json.dumps(report, indent=2) + "\n")
    (output_dir / "ik_bench.txt").write_text(format_report(report) + "\n")
    return path
