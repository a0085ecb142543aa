"""Re-check cost: every re-check of one predictive run replayed in variants (resolution, refinement, far samples).

    .venv/bin/python -m rmini_drake.benchmarks.recheck_ab scenarios/seed_dynamic_50.yaml --duration 60 \\
        --set perception.noise_std_m=0.005 --set perception.latency_s=0.03   # any `rmini run --set` override

Runs the scenario in predictive mode with measured latency and records the inputs of every
re-check that was not already proved by the tick before (the tick's time, the committed
command, the prediction). After the run each one is replayed on the run's own planner, the
variants taking turns re-check by re-check, each with its own cache of distances (as the
planner keeps one per committed command): `recheck_coarseness` 1 with near misses refined to
the command's end and every sample checked (the command sampled as a leg is accepted: the
behaviour before 873aaab), the default resolution so (before 8df1bdd), near misses refined
only within the reaction horizon but every sample beyond it checked (8df1bdd), the default
but with one distance kept per held pose (before the pose stacks of spacetime.POSE_CACHE_ENTRIES),
the default (every `recheck_far_stride`-th sample beyond the horizon), and the first again (the floor of
the agreement figures, and of the timing noise). Prints and writes (`--output`, default results/bench_recheck) wall
time per re-check (median, p95, p99), distance queries (median, p95, total), how often each
variant's answer (a conflict, or clear) is the first's, how often it reacts when the first
does (a conflict within the reaction horizon: what the planner acts on; one beyond it is
only watched), and how often that reaction's time is the one of the default resolution
refined to the end (the same samples). Every variant is sound (each sample keeps half its
neighbours' motion as well); a finer one answers a near miss without refining it, and one
that does not refine beyond the horizon answers a near miss there as a conflict; fewer
samples beyond it carry the arm motion of those they skip. A run's
summary reports the p95 over every tick, the ticks proved by the one before (~0 ms) and the
prediction's evaluation included: this figure, over the re-checks that did work, is the
stricter one.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from rmini_drake.benchmarks.replay_cli import build_predictive_run, replay_main
from rmini_drake.predictive import spacetime
from rmini_drake.simulation import runner

BASELINE = "as accepted, refined to the end (recheck_coarseness 1)"
REFINED_TO_THE_END = "default resolution, refined to the end"
EVERY_FAR_SAMPLE = "default resolution, refined within the horizon, every sample beyond it"
REPEAT = "as accepted, refined to the end, again (the floor)"
ONE_PER_POSE = "default, but one distance kept per held pose (before the pose stacks)"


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
    """One variant's settings and its own re-check cache (swapped into the planner to replay)."""

    def __init__(self, settings, *, refine_to_the_end: bool, pose_entries: int | None = None):
        self.settings = settings
        self.refine_to_the_end = refine_to_the_end  # near misses beyond the reaction horizon refined too
        self.pose_entries = pose_entries  # distances kept per held pose (None: spacetime's default)
        self.cache = (None, None, {})  # (command, its samples, distances), as the planner keeps them
        self.walls, self.queries, self.answers, self.decisions = [], [], [], []

    def replay(self, planner, recheck: _Recheck):
        planner._settings = self.settings
        planner._recheck_command, planner._recheck_motion, planner._recheck_cache = self.cache
        checker = planner._checker
        queries = checker.queries
        if self.refine_to_the_end:  # the re-check's own call (not its refinements') refines everywhere
            first_conflict = checker.first_conflict
            checker.first_conflict = lambda *a, **k: first_conflict(*a, **dict(k, refine_until=np.inf)) \
                if "depth" not in k else first_conflict(*a, **k)
        entries = spacetime.POSE_CACHE_ENTRIES
        if self.pose_entries is not None:
            spacetime.POSE_CACHE_ENTRIES = self.pose_entries
        began = time.perf_counter()
        try:
            conflict = planner._check_rest(recheck.t, recheck.command, recheck.prediction)
        finally:
            self.walls.append(time.perf_counter() - began)
            spacetime.POSE_CACHE_ENTRIES = entries
            if self.refine_to_the_end:
                del checker.first_conflict  # the class's method again
        self.queries.append(checker.queries - queries)
        self.answers.append(conflict is None)
        acted_on = conflict is not None and conflict.time_s - recheck.t <= self.settings.react_horizon_s
        self.decisions.append(conflict.time_s if acted_on else None)
        self.cache = (planner._recheck_command, planner._recheck_motion, planner._recheck_cache)


def run(scenario_path: str, overrides: dict, *, duration: float | None, seed: int) -> dict:
    built, overrides = build_predictive_run(scenario_path, overrides, duration=duration, seed=seed)
    planner = built.sim.planner
    check_rest = planner._check_rest
    recorded = _record(planner)
    ran = runner.run(built, progress=False)
    planner._check_rest = check_rest
    default = planner._settings
    every = dataclasses.replace(default, recheck_far_stride=1)
    accepted = dataclasses.replace(every, recheck_coarseness=1.0)
    variants = {BASELINE: _Variant(accepted, refine_to_the_end=True),
                REFINED_TO_THE_END: _Variant(every, refine_to_the_end=True),
                EVERY_FAR_SAMPLE: _Variant(every, refine_to_the_end=False),
                ONE_PER_POSE: _Variant(default, refine_to_the_end=False, pose_entries=1),
                f"default (recheck_coarseness {default.recheck_coarseness:g}, near misses refined within "
                f"{default.react_horizon_s:g} s, every {default.recheck_far_stride}th sample beyond it)":
                    _Variant(default, refine_to_the_end=False),
                REPEAT: _Variant(accepted, refine_to_the_end=True)}
    for recheck in recorded:
        for variant in variants.values():
            variant.replay(planner, recheck)
    planner._settings = default
    out = {"scenario": scenario_path, "overrides": overrides, "seed": seed,
           "simulated_s": float(ran.context.get_time()), "rechecks": len(recorded), "variants": {}}
    base, base_reacts = variants[BASELINE].answers, [d is not None for d in variants[BASELINE].decisions]
    refined = variants[REFINED_TO_THE_END].decisions
    for name, variant in variants.items():
        walls, queries = np.array(variant.walls), np.array(variant.queries)
        empty = not len(walls)
        out["variants"][name] = {
            "recheck_coarseness": variant.settings.recheck_coarseness,
            "refined_to_the_end": variant.refine_to_the_end,
            "far_stride": variant.settings.recheck_far_stride,
            "median_s": None if empty else float(np.median(walls)),
            "p95_s": None if empty else float(np.percentile(walls, 95)),
            "p99_s": None if empty else float(np.percentile(walls, 99)),
            "median_queries": None if empty else float(np.median(queries)),
            "p95_queries": None if empty else float(np.percentile(queries, 95)),
            "total_queries": int(queries.sum()),
            "same_answer_as_baseline": int(sum(a == b for a, b in zip(variant.answers, base))),
            "same_decision_as_baseline": int(sum((d is not None) == b for d, b in zip(variant.decisions, base_reacts))),
            # (The same samples: a conflict within the horizon is found at the same time, or neither has one.)
            "same_reaction_time_as_refined_to_the_end": int(sum(a == b for a, b in zip(variant.decisions, refined)))}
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
                     f"same answer as the first {f['same_answer_as_baseline']}/{out['rechecks']}, "
                     f"reacts when the first does {f['same_decision_as_baseline']}/{out['rechecks']}; "
                     f"same reaction time as '{REFINED_TO_THE_END}' "
                     f"{f['same_reaction_time_as_refined_to_the_end']}/{out['rechecks']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    return replay_main(argv, doc=__doc__, run=run, report=report, default_output="results/bench_recheck",
                       json_name="rechecks.json", default_seed=0)


if __name__ == "__main__":
    sys.exit(main())
