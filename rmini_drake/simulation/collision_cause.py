"""Why a run's first collision happened, read from its leg log (the paper's §5.2 question).

The leg running at the moment of contact was planned on a snapshot of the obstacles.
The cause says what that snapshot missed: the obstacle was not in the scene yet, or it
was there but has since come closer to the robot (an outdated snapshot: the paper's
reason), or it was where the arm hit it already (the planner itself failed).
"""

from __future__ import annotations

import numpy as np

ABSENT = "leg planned before the obstacle was in the scene"
APPROACHED = "leg planned on an outdated snapshot: the obstacle came closer to the robot after planning"
WAS_THERE = "obstacle already that close in the snapshot (the plan itself was unsafe)"
HOLDING = "arm holding still while the obstacle ran into it"


def collision_cause(contact_time: float | None, obstacle_index: int | None, contact_position, legs) -> str | None:
    """legs: LegRecord-like objects (attributes) or dicts (from legs.json)."""
    if contact_time is None:
        return None

    def get(leg, key):
        return leg[key] if isinstance(leg, dict) else getattr(leg, key)
    running = [leg for leg in legs if get(leg, "solved") and get(leg, "effective_at_s") <= contact_time
               < get(leg, "effective_at_s") + get(leg, "duration_s") + 1e-9]
    if not running:
        return HOLDING
    snapshot = get(running[-1], "snapshot")
    if obstacle_index is None or obstacle_index >= len(snapshot):
        return WAS_THERE  # a static obstacle: always in the snapshot
    if snapshot[obstacle_index] is None:
        return ABSENT
    # Distance from the robot's base axis (xy) at planning time and at contact.
    then = float(np.linalg.norm(np.asarray(snapshot[obstacle_index])[:2]))
    now = float(np.linalg.norm(np.asarray(contact_position)[:2]))
    return APPROACHED if now < then - 0.02 else WAS_THERE
