"""Re-check cost: every re-check of one predictive run replayed at two sampling resolutions, one run.

    .venv/bin/python -m rmini_drake.benchmarks.recheck_ab scenarios/seed_dynamic_50.yaml --duration 60 \\
        --set perception.noise_std_m=0.005 --set perception.latency_s=0.03   # any `rmini run --set` override

Runs the scenario in predictive mode with measured latency and records the inputs of every
re-check that was not already proved by the tick before (the tick's time, the committed
command, the prediction). After the run each one is replayed on the run's own planner, the
variants taking turns re-check by re-check, each with its own cache of distances (as the
planner keeps one per committed command): `recheck_coarseness` 1 (the command sampled as a
leg is accepted: the behaviour before), the default, and the first again (the floor of the
agreement figure, and of the timing noise). Prints and writes (`--output`, default
results/bench_recheck) wall time per re-check (median, p95, p99), distance queries (median,
p95, total), and how often each variant's answer (a conflict, or clear) is the first's.
Both resolutions are sound (each sample keeps half its neighbours' motion as well); a finer
one answers a near miss without refining it. A run's summary reports the p95 over every
tick, the ticks proved by the one before (~0 ms) and the prediction's evaluation included:
this figure, over the re-checks that did work, is the stricter one.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from rmini_drake.benchmarks.replay_cli import build_predictive_run, replay_main
from rmini_drake.simulation import runner

BASELINE = "as accepted (recheck_coarseness 1)"
REPEAT = "as accepted again (the floor)"


@dataclasses.dataclass(frozen=True)
class _Recheck:
    t: float
    command: object
    prediction: object


def _record(planner) -> list[_Recheck]:
    """Wraps the planner's _check_rest so each call's inputs are kept (the run itself is unchanged)."""
    recorded = []
    check_rest = planner._check_rest

    def recording(t, command, prediction):
        recorded.append(_Recheck(t, command, prediction))
        return check_rest(t, command, prediction)
    planner._check_rest = recording
    return recorded


class _Variant:
    """One resolution's settings and its own re-check cache (swapped into the planner to replay)."""

    def __init__(self, settings):
        self.settings = settings
        self.cache = (None, None, {})  # (command, its samples, distances), as the planner keeps them
        self.walls, self.queries, self.answers = [], [], []

    def replay(self, planner, recheck: _Recheck):
        planner._settings = self.settings
        planner._recheck_command, planner._recheck_motion, planner._recheck_cache = self.cache
        queries = planner._checker.queries
        began = time.perf_counter()
        conflict = planner._check_rest(recheck.t, recheck.command, recheck.prediction)
        self.walls.append(time.perf_counter() - began)
        self.queries.append(planner._checker.queries - queries)
        self.answers.append(conflict is None)
        self.cache = (planner._recheck_command, planner._recheck_motion, planner._recheck_cache)


def run(scenario_path: str, overrides: dict, *, duration: float | None, seed: int) -> dict:
    built, overrides = build_predictive_run(scenario_path, overrides, duration=duration, seed=seed)
    planner = built.sim.planner
    check_rest = planner._check_rest
    recorded = _record(planner)
    ran = runner.run(built, progress=False)
    planner._check_rest = check_rest
    default = planner._settings
    variants = {BASELINE: _Variant(dataclasses.replace(default, recheck_coarseness=1.0)),
                f"default (recheck_coarseness {default.recheck_coarseness:g})": _Variant(default),
                REPEAT: _Variant(dataclasses.replace(default, recheck_coarseness=1.0))}
    for recheck in recorded:
        for variant in variants.values():
            variant.replay(planner, recheck)
    planner._settings = default
    out = {"scenario": scenario_path, "overrides": overrides, "seed": seed,
           "simulated_s": float(ran.context.get_time()), "rechecks": len(recorded), "variants": {}}
    base = variants[BASELINE].answers
    for name, variant in variants.items():
        walls, queries = np.array(variant.walls), np.array(variant.queries)
        empty = not len(walls)
        out["variants"][name] = {
            "recheck_coarseness": variant.settings.recheck_coarseness,
            "median_s": None if empty else float(np.median(walls)),
            "p95_s": None if empty else float(np.percentile(walls, 95)),
            "p99_s": None if empty else float(np.percentile(walls, 99)),
            "median_queries": None if empty else float(np.median(queries)),
            "p95_queries": None if empty else float(np.percentile(queries, 95)),
            "total_queries": int(queries.sum()),
            "same_answer_as_baseline": int(sum(a == b for a, b in zip(variant.answers, base)))}
    return out


def report(out: dict) -> str:
    base = out["variants"][BASELINE]
    lines = [f"{out['rechecks']} re-checks of {out['scenario']} (seed {out['seed']}, "
             f"{out['simulated_s']:.1f} s simulated), each replayed once per variant:"]
    for name, f in out["variants"].items():
        if f["median_s"] is None:
            lines.append(f"  {name}: no re-checks")
            continue
        lines.append(f"  {name}: median {1e3 * f['median_s']:.2f} ms ({f['median_s'] / base['median_s']:.2f}x), "
                     f"p95 {1e3 * f['p95_s']:.2f} ms ({f['p95_s'] / base['p95_s']:.2f}x), "
                     f"p99 {1e3 * f['p99_s']:.2f} ms; distance queries median {f['median_queries']:.0f} "
                     f"p95 {f['p95_queries']:.0f} total {f['total_queries']}; "
                     f"same answer as the first {f['same_answer_as_baseline']}/{out['rechecks']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    return replay_main(argv, doc=__doc__, run=run, report=report, default_output="results/bench_recheck",
                       json_name="rechecks.json", default_seed=0)


if __name__ == "__main__":
    sys.exit(main())
