"""A trial: one run of a scenario with its overrides and seed, and the id derived from them.

The id is a digest of the scenario's file name, the resolved overrides (sorted, as JSON)
and the seed, so the same trial always gets the same folder (`trials/<id>/`) and a rerun
of a sweep recognises what is finished. Edits to the scenario file's comments or to the
sweep file's order do not change ids; changing a value does (it is another trial).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Trial:
    id: str
    scenario_name: str  # the scenario's file name (the trial writes the text under this name)
    scenario_text: str  # the scenario file's text: a task needs nothing else from the client's disk
    overrides: dict  # dotted key -> value, as `rmini run --set` takes them (planner.seed included)
    seed: int
    group: dict = field(default_factory=dict)  # the grid values of this trial (what the report groups by)
    entry_s: float | None = None  # when the first moving obstacle enters the scene (for times from entry)
    label: str = ""  # a human name for the group (experiment rows)

    def describe(self) -> dict:
        """What trial.json records: everything but the scenario text."""
        return {"id": self.id, "scenario": self.scenario_name, "seed": self.seed, "group": self.group,
                "label": self.label, "overrides": self.overrides, "entry_s": self.entry_s}


def trial_id(scenario_name: str, overrides: dict, seed: int) -> str:
    material = json.dumps({"scenario": scenario_name, "overrides": overrides, "seed": seed}, sort_keys=True,
                          separators=(",", ":"), default=str)
    digest = hashlib.sha256(material.encode()).hexdigest()[:12]
    return f"s{seed}-{digest}"


def make_trial(*, scenario_name: str, scenario_text: str, overrides: dict, seed: int, group: dict,
               entry_s: float | None, label: str = "") -> Trial:
    resolved = dict(overrides)
    resolved["planner.seed"] = int(seed)
    return Trial(id=trial_id(scenario_name, resolved, seed), scenario_name=scenario_name,
                 scenario_text=scenario_text, overrides=resolved, seed=int(seed), group=dict(group),
                 entry_s=entry_s, label=label)


def iteration_phase(seed: int) -> float:
    """The obstacle phase of a seed's run: uniform in [0, pi), so an oscillating obstacle
    enters the scene in the far half of its stroke (sin >= 0), as a person placing it
    would, never on top of the arm. A lab run starts whenever it starts."""
    return float(np.random.default_rng(seed).uniform(0.0, np.pi))
