"""Sweep files: a scenario, seeds and a grid of overrides -> a list of trials.

```yaml
name: table5_fidelity
scenario: seed_dynamic_50.yaml      # relative to the sweep file
seeds: {first: 1, count: 20}        # or a list: [1, 2, 3]
duration_s: 300                     # optional override for every trial
grid:                               # dotted keys as `rmini run --set` takes them
  moving_obstacles[0].harmonic.frequency_hz: [0.06, 0.6]
  speed_scaling: [0.5, 0.1]
set:                                # optional: fixed overrides for every trial
  planner.name: RRT
random_obstacle_phase: false        # optional: each seed starts the obstacles at a phase drawn from it
```

Trials are the grid's product x seeds, in a fixed order. Every trial is validated (its
scenario loaded with its overrides) before anything runs, so a bad key or value is a
one-line error naming the sweep file and the key.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from rmini_drake.errors import RminiUserError, located
from rmini_drake.sweep.trials import Trial, iteration_phase, make_trial

KEYS = ("name", "scenario", "seeds", "duration_s", "grid", "set", "random_obstacle_phase")


@dataclass(frozen=True)
class SweepSpec:
    name: str
    scenario: Path
    seeds: tuple[int, ...]
    duration_s: float | None = None
    grid: dict[str, list] = field(default_factory=dict)
    fixed: dict[str, object] = field(default_factory=dict)
    random_obstacle_phase: bool = False


def load_sweep(path: Path | str) -> SweepSpec:
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise located(source, "", "file not found")
    try:
        raw = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise located(source, "", "not valid YAML" + (f" at line {mark.line + 1}" if mark else "")) from None
    if not isinstance(raw, dict):
        raise located(source, "", f"expected a mapping of {', '.join(KEYS)}")
    for key in raw:
        if key not in KEYS:
            raise located(source, str(key), f"unknown key (expected one of: {', '.join(KEYS)})")
    if not isinstance(raw.get("scenario"), str) or not raw["scenario"]:
        raise located(source, "scenario", "give the scenario file (relative to the sweep file)")
    scenario = (path.parent / raw["scenario"]).resolve()
    if not scenario.is_file():
        raise located(source, "scenario", f"scenario file not found: {scenario}")
    name = raw.get("name") or path.stem
    if not isinstance(name, str):
        raise located(source, "name", f"expected text, got {name!r}")
    duration = raw.get("duration_s")
    if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float))
                                 or not math.isfinite(duration) or duration <= 0):
        raise located(source, "duration_s", f"must be a positive number of seconds, got {duration!r}")
    grid = raw.get("grid") or {}
    if not isinstance(grid, dict):
        raise located(source, "grid", "expected a mapping of dotted keys to lists of values")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise located(source, f"grid.{key}", f"expected a non-empty list of values, got {values!r}")
    fixed = raw.get("set") or {}
    if not isinstance(fixed, dict):
        raise located(source, "set", "expected a mapping of dotted keys to values")
    phase = raw.get("random_obstacle_phase", False)
    if not isinstance(phase, bool):
        raise located(source, "random_obstacle_phase", f"expected true or false, got {phase!r}")
    return SweepSpec(name=name, scenario=scenario, seeds=_seeds(source, raw.get("seeds")),
                     duration_s=None if duration is None else float(duration),
                     grid={str(k): v for k, v in grid.items()}, fixed={str(k): v for k, v in fixed.items()},
                     random_obstacle_phase=phase)


def _seeds(source: str, raw) -> tuple[int, ...]:
    def whole(value):
        return isinstance(value, int) and not isinstance(value, bool)
    if isinstance(raw, list):
        if not raw or not all(whole(s) for s in raw):
            raise located(source, "seeds", f"expected a non-empty list of whole numbers, got {raw!r}")
        if len(set(raw)) != len(raw):
            raise located(source, "seeds", f"seeds repeat: {raw!r}")
        return tuple(raw)
    if isinstance(raw, dict):
        unknown = set(raw) - {"first", "count"}
        if unknown:
            raise located(source, f"seeds.{sorted(unknown)[0]}", "unknown key (expected first, count)")
        first, count = raw.get("first", 1), raw.get("count")
        if not whole(first):
            raise located(source, "seeds.first", f"expected a whole number, got {first!r}")
        if not whole(count) or count <= 0:
            raise located(source, "seeds.count", f"expected a positive whole number, got {count!r}")
        return tuple(range(first, first + count))
    raise located(source, "seeds", f"give {{first: 1, count: N}} or a list of seeds, got {raw!r}")


def expand(spec: SweepSpec, source: str) -> list[Trial]:
    """Every trial of the sweep (grid product x seeds), each validated against its scenario."""
    from rmini_drake.scenario.loader import load_scenario

    text = spec.scenario.read_text()
    keys = list(spec.grid)
    trials = []
    for values in itertools.product(*(spec.grid[k] for k in keys)):
        group = dict(zip(keys, values))
        base = dict(spec.fixed)
        if spec.duration_s is not None:
            base["duration_s"] = spec.duration_s
        base.update(group)
        try:
            loaded = load_scenario(spec.scenario, overrides=base)
        except RminiUserError as error:
            where = ", ".join(f"{k}={v!r}" for k, v in group.items()) or "the fixed overrides"
            raise RminiUserError(f"{source}: grid ({where}): {error}") from None
        for seed in spec.seeds:
            overrides = dict(base)
            if spec.random_obstacle_phase:
                phase = iteration_phase(seed)
                overrides.update({f"moving_obstacles[{i}].harmonic.phase_rad": phase
                                  for i, o in enumerate(loaded.spec.moving_obstacles) if o.harmonic is not None})
            trials.append(make_trial(scenario_name=spec.scenario.name, scenario_text=text, overrides=overrides,
                                     seed=seed, group=group,
                                     entry_s=min((o.appear_time_s for o in loaded.spec.moving_obstacles),
                                                 default=None)))
    return trials
