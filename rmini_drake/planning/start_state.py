"""Start-state fixing (as MoveIt does it): a measured start inside the clearance margin.

A physical arm starts wherever it was left. The planners only accept starts that keep the
clearance margin, so a start that is inside the margin but touches nothing is first moved
out of it: straight in joint space toward a target (the initial pose), up to the first
configuration that keeps the margin, every sample on the way clear of contact. Only real
contact (or no way out along that line) is refused.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.errors import RminiUserError
from rmini_drake.planning.world import PlanningWorld

ESCAPE_STEP_RAD = 0.01  # joint-space step between the checked samples of the way out


def escape_path(world: PlanningWorld, q_start, toward) -> np.ndarray | None:
    """Waypoints [q_start, q_clear] out of the margin, or None when q_start keeps it already."""
    q_start, toward = np.asarray(q_start, dtype=float), np.asarray(toward, dtype=float)
    if world.config_free(q_start):
        return None
    shown = np.round(q_start, 3).tolist()
    if world.clearance(q_start) < 0.0:
        pairs = ", ".join(f"{a} / {b}" for a, b in world.colliding_pairs(q_start)[:3])
        raise RminiUserError(f"the arm's measured pose {shown} is in contact in the scenario ({pairs}): "
                             "move it clear first")
    steps = max(1, int(np.ceil(np.max(np.abs(toward - q_start)) / ESCAPE_STEP_RAD)))
    for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
        q = q_start + s * (toward - q_start)
        if world.clearance(q) < 0.0:
            break
        if world.config_free(q):
            return np.array([q_start, q])
    raise RminiUserError(f"the arm's measured pose {shown} is inside the clearance margin and no straight way "
                         "toward the initial pose leaves it without contact: move it clear first")
