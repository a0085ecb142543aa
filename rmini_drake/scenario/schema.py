"""The scenario file schema (dataclasses, loaded with Drake's yaml_load_typed).

No `from __future__ import annotations` here: yaml_load_typed reads the real types.

Every field has a default, so a scenario names only what it changes. Poses are the
paper's form [qx, qy, qz, qw, x, y, z]; joint states are 6 values in rad.
"""


from dataclasses import dataclass, field


@dataclass
class TargetSpec:
    """A robot target: exactly one of `pose` (paper form) or `joints`."""

    pose: list[float] = field(default_factory=list)
    joints: list[float] = field(default_factory=list)


@dataclass
class StaticObstacleSpec:
    name: str = ""
    shape: str = "box"  # box | cylinder | sphere
    size: list[float] = field(default_factory=list)  # box [x, y, z]; cylinder [radius, length]; sphere [r]
    pose: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


@dataclass
class PlannerSpec:
    name: str = "RRTConnect"
    time_limit_s: float = 10.0
    seed: int = 0
    simplify: bool = True  # reduce vertices + partial shortcuts
    rope_shortcuts: bool = False  # also rope shortcuts: about half the path length, ~5 ms more
    range: float = 0.0  # rad; 0 keeps the planner's default
    # Clearance margin (m): planned configurations keep it from everything; edges are
    # certified collision-free by sampling at most 2 x margin of point motion apart.
    margin_m: float = 0.025


@dataclass
class Scenario:
    name: str = ""
    description: str = ""
    robot_model: str = "models/r_mini.urdf"  # relative to the repository root
    initial: TargetSpec = field(default_factory=TargetSpec)
    goal: TargetSpec = field(default_factory=TargetSpec)
    static_obstacles: list[StaticObstacleSpec] = field(default_factory=list)
    planner: PlannerSpec = field(default_factory=PlannerSpec)
