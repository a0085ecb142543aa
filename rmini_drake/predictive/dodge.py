"""Dodging: a short straight move off the obstacles' best-guess paths, for an arm that nothing
predicted-safe can take away.

When no reaction is predicted safe, the options are ranked by the best guess (the obstacles
following their nominal centres) first. The options were keeping the command, stopping, and
retreating to a refuge (the cycle poses, home, random free poses): each refuge is reached by a
motion of 2-4 s across the workspace, and an obstacle's best-guess line meets it on the way as
surely as it meets the arm standing still. A sphere coming at 0.5 m/s straight at an arm parked
at the start pose, seen 1.2 s ahead, met every option on its guess, and the arm stayed put and
was hit (r4_08, tools/random_motions.py seed 2028). A dodge is the nearby pose, reached in a
fraction of a second, that the best guess keeps farthest from; the planner ranks it with the
other retreats.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.planning.leg_trajectory import JointCommandTrajectory
from rmini_drake.predictive.reactions import poses_around, straight_segments

DODGE_RADII_RAD = (0.25, 0.5)  # joint-space distances tried, nearest first
DODGE_SAMPLES = 6  # random directions per distance


def dodge_segments(checker, world, q, t0: float, prediction, *, until_s: float, velocity_limit,
                   acceleration_limit, lower, upper, rng: np.random.Generator, ceiling_m: float,
                   coarseness: float = 1.0, radii=DODGE_RADII_RAD, samples: int = DODGE_SAMPLES):
    """Rest-to-rest straight segments from q (at rest at t0) to the sampled nearby pose (random
    directions from `rng`, at the distances in `radii`, within the joint limits, its straight
    edge free on `world`) whose motion, held there until `until_s`, the best guess of every
    obstacle does not touch and keeps farthest from (the first found to keep `ceiling_m`, nearest
    distance first). None: every sampled dodge meets the best guess."""
    q = np.asarray(q, dtype=float)
    best = None  # (least best-guess distance, segments)
    for candidate in poses_around(q, radii, samples, lower, upper, rng):
        segments = straight_segments([q, candidate], t0, velocity_limit, acceleration_limit)
        motion = checker.sample(JointCommandTrajectory(segments), t0, max(until_s, segments[-1].t1),
                                coarseness=coarseness)
        contact_at, least = checker.nominal_guess(motion, prediction, until_s, ceiling_m=ceiling_m)
        if contact_at < np.inf or (best is not None and least <= best[0]):
            continue
        if world.edge_free(q, candidate):  # the static scene, checked only for a new best
            best = (least, segments)
            if least >= ceiling_m:
                return segments  # clears the guess by the ceiling: none can rank higher
    return None if best is None else best[1]
