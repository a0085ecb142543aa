"""How far any point of r_mini can move for a given joint motion: the basis of certified edges.

For joint k, r_k bounds the distance from axis k to every point of the links it moves
(links k..6, their collision shapes included), over all configurations: the distance
from the frame-k origin to the frame-l origin is at most the sum of the DH offsets in
between, plus the farthest extent of link l's shapes from its own frame. Moving the
joints by dq along a straight joint-space segment then moves every point of the arm, and
every point of any link relative to any other link, by at most  sum_k r_k |dq_k|.
"""

from __future__ import annotations

import math

import numpy as np

from rmini_drake.robot_description import RobotDescription, Shape


def _shape_extent(shape: Shape) -> float:
    """Farthest distance from the link frame origin to a point of the shape."""
    if shape.kind == "box":
        half_diagonal = 0.5 * math.sqrt(sum(s * s for s in shape.dims))
    elif shape.kind == "cylinder":
        half_diagonal = math.hypot(shape.dims[0], 0.5 * shape.dims[1])
    else:
        half_diagonal = shape.dims[0]
    return float(np.linalg.norm(shape.xyz)) + half_diagonal


def link_displacement_bounds(description: RobotDescription) -> np.ndarray:
    """R[k, l] (m per rad): how far any point of link l + 1 can be from the axis of joint
    k + 1 (zero where the joint does not move the link, l < k). A straight joint motion dq
    moves every point of link l + 1 by at most sum_k R[k, l] |dq_k|."""
    links = description.links[1:]  # link k is moved by joints 1..k
    extents = [max(_shape_extent(s) for s in link.shapes) for link in links]
    offsets = [math.hypot(row.a, row.d) for row in description.dh]  # frame k in frame k-1
    bounds = np.zeros((len(links), len(links)))
    for k in range(len(links)):
        reach = 0.0
        for link in range(k, len(links)):
            if link > k:
                reach += offsets[link]
            bounds[k, link] = reach + extents[link]
    return bounds


def joint_displacement_bounds(description: RobotDescription) -> np.ndarray:
    """r_k (m per rad) for the six joints: the largest over the links each moves."""
    return link_displacement_bounds(description).max(axis=1)
