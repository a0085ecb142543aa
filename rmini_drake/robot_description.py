"""The r_mini description (rmini_drake/models/r_mini.yaml) as typed, validated data.

This is the one source of truth for the robot: the DH table, joint limits, link masses and
shapes, named configurations. The URDF is generated from it (`urdf_generator`), and the
DH forward kinematics (`dh_kinematics`) reads the table directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from rmini_drake.errors import located
from rmini_drake.paths import ROBOT_DESCRIPTION_YAML

NUM_JOINTS = 6


@dataclass(frozen=True)
class DhRow:
    """One row of the modified-DH table: alpha_{i-1} [rad], a_{i-1} [m], d_i [m]."""

    joint: str
    alpha: float
    a: float
    d: float


@dataclass(frozen=True)
class JointLimits:
    lower: float
    upper: float
    velocity: float
    acceleration: float
    effort: float


@dataclass(frozen=True)
class Shape:
    """A primitive in its link's frame: kind is 'cylinder', 'box' or 'sphere'."""

    kind: str
    dims: tuple[float, ...]  # cylinder (radius, length), box (x, y, z), sphere (radius,)
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class Link:
    name: str
    mass: float
    color: tuple[float, float, float, float]
    shapes: tuple[Shape, ...]


@dataclass(frozen=True)
class RobotDescription:
    name: str
    tool_frame: str
    dh: tuple[DhRow, ...]
    joints: dict[str, JointLimits]
    links: tuple[Link, ...]  # base first, then one link per joint
    configurations: dict[str, np.ndarray]

    @property
    def joint_names(self) -> list[str]:
        return [row.joint for row in self.dh]

    @property
    def lower_limits(self) -> np.ndarray:
        return np.array([self.joints[n].lower for n in self.joint_names])

    @property
    def upper_limits(self) -> np.ndarray:
        return np.array([self.joints[n].upper for n in self.joint_names])

    @property
    def velocity_limits(self) -> np.ndarray:
        return np.array([self.joints[n].velocity for n in self.joint_names])

    @property
    def acceleration_limits(self) -> np.ndarray:
        return np.array([self.joints[n].acceleration for n in self.joint_names])

    @property
    def effort_limits(self) -> np.ndarray:
        return np.array([self.joints[n].effort for n in self.joint_names])


def _number(source, key, value, *, positive=False, nonnegative=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise located(source, key, f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise located(source, key, f"must be finite, got {value!r}")
    if positive and value <= 0:
        raise located(source, key, f"must be positive, got {value!r}")
    if nonnegative and value < 0:
        raise located(source, key, f"must not be negative, got {value!r}")
    return value


def _vector(source, key, value, length) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise located(source, key, f"expected a list of {length} numbers, got {value!r}")
    return tuple(_number(source, f"{key}[{i}]", v) for i, v in enumerate(value))


def _mapping(source, key, value) -> dict:
    if not isinstance(value, dict):
        raise located(source, key, f"expected a mapping, got {value!r}")
    return value


def _only_keys(source, key, mapping, allowed):
    unknown = sorted(set(mapping) - set(allowed))
    if unknown:
        raise located(source, f"{key}.{unknown[0]}" if key else unknown[0],
                      f"unknown key (expected one of {sorted(allowed)})")


def _parse_shape(source, key, raw) -> Shape:
    raw = _mapping(source, key, raw)
    kinds = [k for k in ("cylinder", "box", "sphere") if k in raw]
    if len(kinds) != 1:
        raise located(source, key, "a shape needs exactly one of cylinder, box, sphere")
    kind = kinds[0]
    _only_keys(source, key, raw, {kind, "xyz", "rpy"})
    params = _mapping(source, f"{key}.{kind}", raw[kind])
    if kind == "cylinder":
        _only_keys(source, f"{key}.{kind}", params, {"radius", "length"})
        dims = tuple(_number(source, f"{key}.{kind}.{p}", params.get(p), positive=True)
                     for p in ("radius", "length"))
    elif kind == "box":
        _only_keys(source, f"{key}.{kind}", params, {"size"})
        dims = _vector(source, f"{key}.box.size", params.get("size"), 3)
        if min(dims) <= 0:
            raise located(source, f"{key}.box.size", f"sizes must be positive, got {dims}")
    else:
        _only_keys(source, f"{key}.{kind}", params, {"radius"})
        dims = (_number(source, f"{key}.sphere.radius", params.get("radius"), positive=True),)
    return Shape(kind=kind, dims=dims,
                 xyz=_vector(source, f"{key}.xyz", raw.get("xyz", [0, 0, 0]), 3),
                 rpy=_vector(source, f"{key}.rpy", raw.get("rpy", [0, 0, 0]), 3))


def parse_robot_description(raw: dict, source: str = "") -> RobotDescription:
    """Validates the YAML tree of a robot description; errors name source and key."""
    raw = _mapping(source, "", raw)
    _only_keys(source, "", raw, {"name", "tool_frame", "dh_convention", "dh", "joints",
                                 "links", "configurations"})
    if raw.get("dh_convention") != "modified":
        raise located(source, "dh_convention", "only 'modified' (Craig) DH is supported")
    dh_raw = raw.get("dh")
    if not isinstance(dh_raw, list) or len(dh_raw) != NUM_JOINTS:
        raise located(source, "dh", f"expected {NUM_JOINTS} rows")
    dh = []
    for i, row in enumerate(dh_raw):
        key = f"dh[{i}]"
        row = _mapping(source, key, row)
        _only_keys(source, key, row, {"joint", "alpha_deg", "a", "d"})
        dh.append(DhRow(joint=str(row.get("joint")),
                        alpha=math.radians(_number(source, f"{key}.alpha_deg", row.get("alpha_deg"))),
                        a=_number(source, f"{key}.a", row.get("a")),
                        d=_number(source, f"{key}.d", row.get("d"))))
    joints_raw = _mapping(source, "joints", raw.get("joints"))
    joints = {}
    for row in dh:
        key = f"joints.{row.joint}"
        if row.joint not in joints_raw:
            raise located(source, key, "missing limits for this joint")
        lim = _mapping(source, key, joints_raw[row.joint])
        fields = ("lower", "upper", "velocity", "acceleration", "effort")
        _only_keys(source, key, lim, set(fields))
        values = {f: _number(source, f"{key}.{f}", lim.get(f), positive=f not in ("lower", "upper"))
                  for f in fields}
        if values["lower"] >= values["upper"]:
            raise located(source, key, "lower limit must be below upper limit")
        joints[row.joint] = JointLimits(**values)
    _only_keys(source, "joints", joints_raw, {row.joint for row in dh})
    links_raw = _mapping(source, "links", raw.get("links"))
    if len(links_raw) != NUM_JOINTS + 1:
        raise located(source, "links", f"expected {NUM_JOINTS + 1} links (base + one per joint)")
    links = []
    for name, link in links_raw.items():
        key = f"links.{name}"
        link = _mapping(source, key, link)
        _only_keys(source, key, link, {"mass", "color", "shapes"})
        shapes = link.get("shapes")
        if not isinstance(shapes, list) or not shapes:
            raise located(source, f"{key}.shapes", "a link needs at least one shape")
        links.append(Link(name=name,
                          mass=_number(source, f"{key}.mass", link.get("mass"), positive=True),
                          color=_vector(source, f"{key}.color", link.get("color", [0.7] * 3 + [1]), 4),
                          shapes=tuple(_parse_shape(source, f"{key}.shapes[{j}]", s)
                                       for j, s in enumerate(shapes))))
    configurations = {}
    for name, q in _mapping(source, "configurations", raw.get("configurations", {})).items():
        configurations[name] = np.array(_vector(source, f"configurations.{name}", q, NUM_JOINTS))
    return RobotDescription(name=str(raw.get("name")), tool_frame=str(raw.get("tool_frame")),
                            dh=tuple(dh), joints=joints, links=tuple(links),
                            configurations=configurations)


def load_robot_description(path: Path | str = ROBOT_DESCRIPTION_YAML) -> RobotDescription:
    """Reads and validates a robot description file."""
    path = Path(path)
    if not path.is_file():
        raise located(str(path), "", "robot description file not found")
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise located(str(path), "", f"not valid YAML ({exc.__class__.__name__})") from None
    return parse_robot_description(raw, source=str(path))
