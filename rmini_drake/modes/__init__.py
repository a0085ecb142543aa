"""Planning modes: which planner systems go into the diagram, and what obstacle knowledge feeds them.

The scenario's `planning.mode` names one entry of `MODES`. The diagram builder asks the
selected mode to add its planning systems (`PlanningMode.add_to_builder`), handing it
everything a mode may wire to: the scenario, the planning problem, the station, the
moving-obstacle systems and the station's command input it must drive. The mode
returns `PlanningHandles`, which the runner reads for summary.json and legs.json.

What each mode sees of the obstacles is its own decision, made in `add_to_builder`:
`paper` wires the obstacles' true states straight into its CycleSpacePlanner (the
paper's snapshot at each leg start). A mode that must not see the truth (a predictive
mode: sensor -> estimator -> its own planner) adds those systems between the
`obstacles` it is given and its planner, and connects nothing else to them.

The registry holds import paths, not classes, so that the scenario loader can check a
mode's name without importing any system (the import direction: scene <- scenario <-
systems/simulation).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Protocol

# name -> "module:Class"; a new mode is one line here and one module beside paper.py.
MODES = {
    "paper": "rmini_drake.modes.paper:PaperMode",
    "predictive": "rmini_drake.modes.predictive:PredictiveMode",
}
MODE_NAMES = tuple(MODES)


@dataclass
class PlanningHandles:
    """What the runner needs from a mode's systems.

    planner: the system whose `cycle_state(context)` gives legs_completed, legs_failed and
      the leg log (a tuple of LegRecord) for summary.json / legs.json.
    command: the output port driving the station's `r_mini.position` (logged as "command").
    cycle_status: an output port [legs_completed, legs_failed, legs_started, leg_active]
      (logged as "cycle").
    """

    planner: object
    command: object
    cycle_status: object


class PlanningMode(Protocol):
    name: str

    def add_to_builder(self, builder, *, scenario, problem, station, obstacles: dict, command_input,
                       position_measured, initial_position, first_target: int, start_path=None,
                       meshcat=None) -> PlanningHandles:
        """Adds the mode's planning systems to `builder` and connects them.

        station: the station system (already in the builder); obstacles: moving obstacle
        name -> MovingObstacle system (ports `state`, `geometry_pose`), in scenario order;
        command_input: the station's `r_mini.position` input, to be driven;
        position_measured: the station's measured joints output; initial_position: where
        the station's arm starts; first_target: the cycle target of the first leg;
        start_path: joint waypoints to follow before the first leg (out of the clearance
        margin), or None; meshcat: where the run is drawn (a mode may draw its own beliefs).
        """


def planning_mode(name: str) -> PlanningMode:
    """The registered mode `name` (KeyError naming the known modes otherwise)."""
    if name not in MODES:
        raise KeyError(f"unknown planning mode {name!r} (choose from {', '.join(MODE_NAMES)})")
    module, cls = MODES[name].split(":")
    return getattr(importlib.import_module(module), cls)()
