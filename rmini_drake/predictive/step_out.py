"""Stepping out of a sweep: the nearest pose from which a route round an obstacle's sweep can
keep its full margin, when a cycle pose itself lies next to the sweep.

The route round the whole sweep is planned on a world of ghosts (the obstacle's shape where it
has been lately). A cycle pose next to the sweep (the paper's start and goal keep 2.1 and 2.55 cm
from the cylinder at its closest) touches a ghost at the route's margin. Shrinking that ghost for
the whole route lets the shortest route hug the sweep's end for over a second, and the space-time
check then found no start delay at which the leg passes the obstacle there (in every search of
a 40 s run). Instead the route steps out first: a short straight edge from the pose to a nearby
pose free of every ghost at the full margin (that edge is timed round the obstacle by the
space-time check, like any leg), and the rest of the route keeps the full margin.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.predictive.reactions import poses_around

STEP_OUT_RADII_RAD = tuple(np.round(np.arange(0.1, 1.01, 0.1), 2))  # joint-space distances tried, nearest first
STEP_OUT_SAMPLES = 48  # random directions per distance


def step_out_pose(world, q, ghosts: list, *, edge_ghosts: list, edge_padding: list, lower, upper,
                  rng: np.random.Generator, radii=STEP_OUT_RADII_RAD, samples: int = STEP_OUT_SAMPLES):
    """q itself when it is free of `ghosts` on `world` (at the world's current padding), else the
    first sampled pose at the smallest distance in `radii` (joint space, random directions from
    `rng`, within the joint limits) that is free of `ghosts` and whose straight edge from q is
    free of `edge_ghosts` under `edge_padding` (the ghosts q itself is clear of, as near as q
    may come to them). None: none found."""
    q = np.asarray(q, dtype=float)
    if world.config_free(q, ghosts):
        return q
    for candidate in poses_around(q, radii, samples, lower, upper, rng):
        if not world.config_free(candidate, ghosts):
            continue
        with world.moving_padding(edge_padding):
            if world.edge_free(q, candidate, edge_ghosts, edge_ghosts):
                return candidate
    return None
