"""Reaction cost: the predictive mode's reactions replayed with full-resolution and coarse ranking, one run.

    .venv/bin/python -m rmini_drake.benchmarks.reaction_ab scenarios/seed_dynamic_50.yaml --duration 25 \\
        --set moving_obstacles[0].shape=box ...      # any `rmini run --set` override

Runs the scenario in predictive mode with measured latency and records the inputs of every
reaction (the tick's time, the cycle state, the prediction, the conflict answered and the
latency guess). After the run each one is replayed on the run's own planner (its caches
warm), the variants taking turns reaction by reaction: `ranking_coarseness` 1 (refuges
scored and options ranked at the re-check's resolution, near misses refined: the behaviour
before it), the default, and the first again. Prints and writes (`--output`, default
results/bench_reactions) wall time per reaction (median, p95, total), distance queries (median, total),
and how often each variant chose what the first did (keeping the command counts as one
choice, however it is reached; the repeat's figure is the floor: a decision also depends on
wall time). A reaction's wall time is the latency it is charged (measured latency): the
ratio is the figure.
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from rmini_drake.benchmarks.replay_cli import build_predictive_run, replay_main
from rmini_drake.simulation import runner

BASELINE = "full resolution (ranking_coarseness 1)"
REPEAT = "full resolution again (the agreement floor)"


@dataclasses.dataclass(frozen=True)
class _Reaction:
    t: float
    state: object
    prediction: object
    conflict: object
    guess: float


def _record(planner) -> list[_Reaction]:
    """Wraps the planner's _react so each call's inputs are kept (the run itself is unchanged)."""
    recorded = []
    react = planner._react

    def recording(t, s, prediction, began, conflict):
        recorded.append(_Reaction(t, s, prediction, conflict, planner._reaction_guess()))
        return react(t, s, prediction, began, conflict)
    planner._react = recording
    return recorded


def _replay(planner, reaction: _Reaction, settings) -> tuple[float, int, str]:
    """One reaction decided again with `settings`: wall time, distance queries, what it chose."""
    planner._settings = settings
    planner._reaction_guess = lambda: reaction.guess
    events, queries = len(planner.metrics.events), planner._checker.queries
    began = time.perf_counter()
    result = planner._react(reaction.t, reaction.state, reaction.prediction, began, reaction.conflict)
    wall = time.perf_counter() - began
    new_events = planner.metrics.events[events:]
    # No new command ("keep", or already doing what was chosen, or a surprise staying the course) is one choice.
    kind = new_events[-1][1] if new_events and result is not None else "keep"
    return wall, planner._checker.queries - queries, kind


def run(scenario_path: str, overrides: dict, *, duration: float | None, seed: int) -> dict:
    built, overrides = build_predictive_run(scenario_path, overrides, duration=duration, seed=seed)
    planner = built.sim.planner
    react, guess = planner._react, planner._reaction_guess
    recorded = _record(planner)
    runner.run(built, progress=False)
    planner._react = react
    default = planner._settings
    # The baseline twice: how often it agrees with itself is the floor of the agreement figure
    # (a decision depends on wall time too: a reaction later than its guess brakes instead).
    variants = {BASELINE: dataclasses.replace(default, ranking_coarseness=1.0),
                f"coarse ranking (ranking_coarseness {default.ranking_coarseness:g}, default)": default,
                REPEAT: dataclasses.replace(default, ranking_coarseness=1.0)}
    rows = {name: [] for name in variants}
    for reaction in recorded:
        for name, settings in variants.items():
            rows[name].append(_replay(planner, reaction, settings))
    planner._settings, planner._reaction_guess = default, guess
    out = {"scenario": scenario_path, "overrides": overrides, "seed": seed, "reactions": len(recorded),
           "variants": {}}
    base_kinds = [kind for _, _, kind in rows[BASELINE]]
    for name, values in rows.items():
        walls = np.array([w for w, _, _ in values])
        out["variants"][name] = {
            "median_s": float(np.median(walls)) if len(walls) else None,
            "p95_s": float(np.percentile(walls, 95)) if len(walls) else None,
            "total_s": float(np.sum(walls)),
            "median_queries": float(np.median([q for _, q, _ in values])) if values else None,
            "total_queries": int(sum(q for _, q, _ in values)),
            "same_choice_as_baseline": sum(k == b for (_, _, k), b in zip(values, base_kinds))}
    return out


def report(out: dict) -> str:
    base = out["variants"][BASELINE]
    lines = [f"{out['reactions']} reactions of {out['scenario']} (seed {out['seed']}), each replayed once per variant:"]
    for name, f in out["variants"].items():
        if f["median_s"] is None:
            lines.append(f"  {name}: no reactions")
            continue
        lines.append(f"  {name}: median {1e3 * f['median_s']:.1f} ms ({f['median_s'] / base['median_s']:.2f}x), "
                     f"p95 {1e3 * f['p95_s']:.1f} ms ({f['p95_s'] / base['p95_s']:.2f}x), "
                     f"total {f['total_s']:.2f} s, distance queries median {f['median_queries']:.0f} "
                     f"total {f['total_queries']}, "
                     f"same choice as full resolution {f['same_choice_as_baseline']}/{out['reactions']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    return replay_main(argv, doc=__doc__, run=run, report=report, default_output="results/bench_reactions",
                       json_name="reactions.json", default_seed=1)


if __name__ == "__main__":
    sys.exit(main())
