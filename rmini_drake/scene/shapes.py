"""Obstacle shapes shared by the planning world, the stations and the scenario files.

A shape is a kind ('box', 'cylinder', 'sphere') and its size: box [x, y, z],
cylinder [radius, length] (axis = local z), sphere [radius], all in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pydrake.geometry import Box, Cylinder, Sphere

from rmini_drake.errors import RminiUserError

SIZE_LENGTHS = {"box": 3, "cylinder": 2, "sphere": 1}

# The floor is a thin box, not a HalfSpace: Drake's cylinder-halfspace signed distance
# throws (docs/DESIGN.md §3b). Its top face is z = 0.
FLOOR_SIZE = (4.0, 4.0, 0.02)


@dataclass(frozen=True)
class ShapeSpec:
    kind: str
    size: tuple[float, ...]

    @classmethod
    def parse(cls, kind: str, size, where: str = "shape") -> ShapeSpec:
        if kind not in SIZE_LENGTHS:
            raise RminiUserError(f"{where}: unknown shape {kind!r} (expected one of {sorted(SIZE_LENGTHS)})")
        size = tuple(float(s) for s in size)
        if len(size) != SIZE_LENGTHS[kind]:
            layout = {"box": "[x, y, z]", "cylinder": "[radius, length]", "sphere": "[radius]"}[kind]
            raise RminiUserError(f"{where}: a {kind} needs size {layout}, got {list(size)}")
        if not all(math.isfinite(s) and s > 0 for s in size):
            raise RminiUserError(f"{where}: sizes must be positive and finite, got {list(size)}")
        return cls(kind, size)

    def to_drake(self):
        if self.kind == "box":
            return Box(*self.size)
        if self.kind == "cylinder":
            return Cylinder(*self.size)
        return Sphere(self.size[0])
