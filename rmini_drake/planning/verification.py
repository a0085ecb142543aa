"""Re-verification of a joint path before it is handed on.

Every segment of the final path (after simplification, whose shortcuts are new edges)
is checked again with the world's certified edge check: samples no more than
2 x margin of point motion apart, each keeping the clearance margin, so the whole
segment is proven collision-free, not just its samples. The planners' edges were
certified the same way; this second pass guards the hand-off (simplification, any
change of the scene snapshot) and is what a returned path has to pass.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.planning.world import PlanningWorld


def verify_path(world: PlanningWorld, path: np.ndarray, obstacle_positions=None) -> tuple[bool, int]:
    """(certified collision-free, configurations checked) for a joint path."""
    before = world.samples_checked
    path = np.asarray(path, dtype=float)
    ok = world.config_free(path[0], obstacle_positions) and all(
        world.edge_free(a, b, obstacle_positions, obstacle_positions) for a, b in zip(path[:-1], path[1:]))
    return ok, world.samples_checked - before
