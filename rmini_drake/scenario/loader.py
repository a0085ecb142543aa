"""Scenario files -> validated scenario and the planning problem it poses.

`load_scenario` reads and validates a file (every error names the file and the key).
`build_planning_problem` builds the planning world of the scenario and resolves its
initial and goal targets to joints, failing with a located error when a target is
unreachable or in collision.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.errors import RminiUserError, located
from rmini_drake.lcm_conventions import validate_lcm_url
from rmini_drake.modes import MODE_NAMES
from rmini_drake.newton_ik import NewtonIk
from rmini_drake.paths import resolve_robot_model
from rmini_drake.planning.goals import GoalResolver
from rmini_drake.planning.joint_space import PlannerSettings
from rmini_drake.planning.motion_planner import check_planner_name
from rmini_drake.planning.world import CollisionSettings, PlanningWorld
from rmini_drake.poses import pose_from_paper_form
from rmini_drake.robot_description import RobotDescription, load_robot_description
from rmini_drake.scenario.overlay import load_with_overrides
from rmini_drake.scenario.schema import Scenario, TargetSpec
from rmini_drake.scene import HarmonicMotion, MovingObstacleDef, PlacedObstacle, ShapeSpec, WaypointMotion

__all__ = ["LoadedScenario", "MovingObstacleDef", "PlanningProblem", "build_planning_problem", "load_scenario"]

PLANNING_MODES = MODE_NAMES  # the registry's names (rmini_drake/modes)
LATENCY_MODELS = ("measured", "fixed")


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario. `robot_model` is the URDF; `robot` the description beside it
    (same name, .yaml): the one robot model every part of a run uses."""

    path: Path
    spec: Scenario
    robot_model: Path
    static_obstacles: tuple[PlacedObstacle, ...]
    moving_obstacles: tuple[MovingObstacleDef, ...] = ()
    robot: RobotDescription | None = None

    @property
    def description(self) -> RobotDescription:
        return self.robot if self.robot is not None else load_robot_description()

    @property
    def source(self) -> str:
        return str(self.path)

    def planner_settings(self, name: str | None = None, time_limit_s: float | None = None) -> PlannerSettings:
        p = self.spec.planner
        return PlannerSettings(name=name or p.name,
                               time_limit_s=p.time_limit_s if time_limit_s is None else time_limit_s,
                               simplify=p.simplify, rope_shortcuts=p.rope_shortcuts, range=p.range)

    def collision_settings(self) -> CollisionSettings:
        return CollisionSettings(margin=self.spec.planner.margin_m)


def _validate_target(source: str, key: str, target: TargetSpec, lower, upper) -> None:
    if bool(target.pose) == bool(target.joints):
        raise located(source, key, "give exactly one of 'pose' [qx, qy, qz, qw, x, y, z] or 'joints' (6 values)")
    if target.pose:
        pose_from_paper_form(target.pose, f"{source}: {key}.pose")
    else:
        if len(target.joints) != 6:
            raise located(source, f"{key}.joints", f"expected 6 joint values, got {len(target.joints)}")
        q = np.array(target.joints)
        outside = np.flatnonzero((q < lower) | (q > upper))
        if len(outside):
            i = int(outside[0])
            raise located(source, f"{key}.joints[{i}]",
                          f"{q[i]:.4f} rad is outside joint{i + 1}'s limits [{lower[i]:.4f}, {upper[i]:.4f}]")


def _load_robot_model(source: str, scenario_path: Path, text: str) -> tuple[Path, RobotDescription]:
    """The URDF and its description (the .yaml of the same name beside it)."""
    path = resolve_robot_model(text, scenario_path.parent)
    if path is None:
        raise located(source, "robot_model", f"model file not found: {text} (a packaged model name such as "
                      "r_mini.urdf, or a path absolute or relative to the scenario's folder)")
    description_path = path.with_suffix(".yaml")
    if not description_path.is_file():
        raise located(source, "robot_model", f"{path} has no robot description {description_path.name} beside it")
    return path, load_robot_description(description_path)


def load_scenario(path: Path | str, *, overrides: Mapping[str, object] | None = None) -> LoadedScenario:
    """Reads and validates a scenario file, with `overrides` ({dotted key: value}, as `rmini run
    --set` takes them) laid over it first (rmini_drake/scenario/overlay.py)."""
    path = Path(path)
    spec = load_with_overrides(path, Scenario, overrides)
    source = str(path)
    if not spec.name:
        spec = dataclasses.replace(spec, name=path.stem)
    model, description = _load_robot_model(source, path, spec.robot_model)
    _validate_target(source, "initial", spec.initial, description.lower_limits, description.upper_limits)
    _validate_target(source, "goal", spec.goal, description.lower_limits, description.upper_limits)
    obstacles, names = [], set()
    for i, obstacle in enumerate(spec.static_obstacles):
        key = f"static_obstacles[{i}]"
        name = obstacle.name or f"obstacle{i}"
        if name in names or name == "floor":
            raise located(source, f"{key}.name", f"duplicate or reserved obstacle name {name!r}")
        names.add(name)
        shape = ShapeSpec.parse(obstacle.shape, obstacle.size, f"{source}: {key}")
        obstacles.append(PlacedObstacle(name, shape, pose_from_paper_form(obstacle.pose, f"{source}: {key}.pose")))
    for i, target in enumerate(spec.intermediate):
        _validate_target(source, f"intermediate[{i}]", target, description.lower_limits, description.upper_limits)
    moving = []
    for i, obstacle in enumerate(spec.moving_obstacles):
        key = f"moving_obstacles[{i}]"
        name = obstacle.name or f"moving{i}"
        if name in names or name == "floor":
            raise located(source, f"{key}.name", f"duplicate or reserved obstacle name {name!r}")
        names.add(name)
        moving.append(_moving_obstacle(source, key, name, obstacle))
    _validate_run_settings(source, spec)
    planner = spec.planner
    try:
        check_planner_name(planner.name)
    except RminiUserError as error:
        raise located(source, "planner.name", str(error)) from None
    for field_name in ("time_limit_s", "margin_m"):
        if getattr(planner, field_name) <= 0:
            raise located(source, f"planner.{field_name}", f"must be positive, got {getattr(planner, field_name)}")
    if planner.range < 0:
        raise located(source, "planner.range", f"must be >= 0, got {planner.range}")
    return LoadedScenario(path=path, spec=spec, robot_model=model, static_obstacles=tuple(obstacles),
                          moving_obstacles=tuple(moving), robot=description)


def _vector3(source, key, values) -> np.ndarray:
    if len(values) != 3:
        raise located(source, key, f"expected [x, y, z], got {values}")
    return np.array(values, dtype=float)


def _moving_obstacle(source, key, name, obstacle) -> MovingObstacleDef:
    shape = ShapeSpec.parse(obstacle.shape, obstacle.size, f"{source}: {key}")
    if obstacle.appear_time_s < 0:
        raise located(source, f"{key}.appear_time_s", f"must not be negative, got {obstacle.appear_time_s}")
    if (obstacle.harmonic is None) == (obstacle.waypoints is None):
        raise located(source, key, "give exactly one motion: 'harmonic' or 'waypoints'")
    if obstacle.harmonic is not None:
        h = obstacle.harmonic
        center = _vector3(source, f"{key}.harmonic.center", h.center)
        axis = _vector3(source, f"{key}.harmonic.axis", h.axis)
        if np.linalg.norm(axis) < 1e-9:
            raise located(source, f"{key}.harmonic.axis", "must not be the zero vector")
        for field_name in ("amplitude_m", "frequency_hz"):
            if getattr(h, field_name) < 0:
                raise located(source, f"{key}.harmonic.{field_name}",
                              f"must not be negative, got {getattr(h, field_name)}")
        motion = HarmonicMotion(center, axis, h.amplitude_m, h.frequency_hz, h.phase_rad, obstacle.appear_time_s)
    else:
        w = obstacle.waypoints
        if len(w.points) < 2 or len(w.points) != len(w.times_s):
            raise located(source, f"{key}.waypoints", "need at least 2 points and one time per point")
        points = [_vector3(source, f"{key}.waypoints.points[{j}]", p) for j, p in enumerate(w.points)]
        times = np.array(w.times_s)
        if times[0] != 0 or np.any(np.diff(times) <= 0):
            raise located(source, f"{key}.waypoints.times_s", f"must start at 0 and strictly increase, got {w.times_s}")
        motion = WaypointMotion(points, times, w.loop, obstacle.appear_time_s)
    return MovingObstacleDef(name, shape, motion, obstacle.appear_time_s)


def _validate_run_settings(source: str, spec: Scenario) -> None:
    if not 0 < spec.speed_scaling <= 1:
        raise located(source, "speed_scaling",
                      f"must be in (0, 1] (a fraction of the velocity limits), got {spec.speed_scaling}")
    if spec.duration_s <= 0:
        raise located(source, "duration_s", f"must be positive, got {spec.duration_s}")
    planning = spec.planning
    if planning.mode not in PLANNING_MODES:
        raise located(source, "planning.mode",
                      f"unknown mode {planning.mode!r} (choose from {', '.join(PLANNING_MODES)})")
    if planning.latency not in LATENCY_MODELS:
        raise located(source, "planning.latency", f"unknown latency model {planning.latency!r} "
                      f"(choose from {', '.join(LATENCY_MODELS)})")
    for field_name in ("fixed_latency_s", "retry_delay_s"):
        if getattr(planning, field_name) < 0:
            raise located(source, f"planning.{field_name}",
                          f"must not be negative, got {getattr(planning, field_name)}")
    for field_name in ("time_step_s", "monitor_period_s", "planner_period_s", "log_period_s"):
        value = getattr(spec.simulation, field_name)
        if value <= 0:
            raise located(source, f"simulation.{field_name}", f"must be positive, got {value}")
    if spec.simulation.monitor_period_s > 0.01 + 1e-12:
        raise located(source, "simulation.monitor_period_s",
                      "must be at most 0.01 s (the collision metric's resolution)")
    if spec.hardware is not None:
        hw = spec.hardware
        try:
            validate_lcm_url(hw.lcm_url)  # the driver's own check: the two ends accept the same URLs
        except RminiUserError as error:
            raise located(source, "hardware.lcm_url", str(error).replace("--lcm-url ", "", 1)) from None
        for field_name in ("status_timeout_s", "startup_timeout_s"):
            if getattr(hw, field_name) <= 0:
                raise located(source, f"hardware.{field_name}", f"must be positive, got {getattr(hw, field_name)}")
        if not (hw.command_channel and hw.status_channel) or hw.command_channel == hw.status_channel:
            raise located(source, "hardware", "command_channel and status_channel must be two different names")
    _validate_perception(source, spec)
    if spec.output.replay_fps <= 0:
        raise located(source, "output.replay_fps", f"must be positive, got {spec.output.replay_fps}")


PERCEPTION_SOURCES = ("synthetic", "lcm")


def _validate_perception(source: str, spec: Scenario) -> None:
    """The perception and predictive blocks: a known source, a channel, rates and timeout positive,
    noise and latency >= 0, dropout in [0, 1)."""
    p = spec.perception
    if p.source not in PERCEPTION_SOURCES:
        raise located(source, "perception.source",
                      f"unknown source {p.source!r} (choose from {', '.join(PERCEPTION_SOURCES)})")
    if not isinstance(p.channel, str) or not p.channel.strip():
        raise located(source, "perception.channel", "must be a non-empty LCM channel name")
    if not (np.isfinite(p.timeout_s) and p.timeout_s > 0):
        raise located(source, "perception.timeout_s", f"must be a positive time in s, got {p.timeout_s}")
    if not (np.isfinite(p.rate_hz) and p.rate_hz > 0):
        raise located(source, "perception.rate_hz", f"must be a positive rate in Hz, got {p.rate_hz}")
    for field_name in ("noise_std_m", "latency_s"):
        value = getattr(p, field_name)
        if not (np.isfinite(value) and value >= 0):
            raise located(source, f"perception.{field_name}", f"must be >= 0, got {value}")
    if not (np.isfinite(p.dropout) and 0 <= p.dropout < 1):
        raise located(source, "perception.dropout", f"must be in [0, 1) (a fraction of measurements lost), "
                      f"got {p.dropout}")
    q = spec.predictive
    if q.planner:
        try:
            check_planner_name(q.planner)
        except RminiUserError as error:
            raise located(source, "predictive.planner", str(error)) from None
    for field_name in ("recheck_rate_hz", "hold_horizon_s", "confidence", "max_obstacle_speed_mps"):
        value = getattr(q, field_name)
        if not (np.isfinite(value) and value > 0):
            raise located(source, f"predictive.{field_name}", f"must be positive, got {value}")
    if not (np.isfinite(q.reaction_speed_scaling) and 0 < q.reaction_speed_scaling <= 1):
        raise located(source, "predictive.reaction_speed_scaling",
                      f"must be in (0, 1] (a fraction of the velocity limits), got {q.reaction_speed_scaling}")
    if q.recheck_rate_hz < 50:
        raise located(source, "predictive.recheck_rate_hz",
                      f"must be at least 50 Hz (how often the committed command is re-checked), "
                      f"got {q.recheck_rate_hz}")
    for field_name in ("max_wait_s", "accept_margin_m", "accept_taper_m", "react_margin_m", "min_speed_bound_mps",
                       "min_accel_bound_mps2", "max_tracking_error_rad"):
        value = getattr(q, field_name)
        if not (np.isfinite(value) and value >= 0):
            raise located(source, f"predictive.{field_name}", f"must be >= 0, got {value}")


@dataclass
class PlanningProblem:
    """A scenario's world and its start and goal, resolved to joints."""

    scenario: LoadedScenario
    world: PlanningWorld
    ik: NewtonIk
    start_q: np.ndarray  # the initial target's joints (a station's own start: StationHandles.initial_position)
    goal: object  # pose (7 values) or joints (6 values), as the scenario gave it
    goal_q: np.ndarray  # the goal joints a joint-space planner uses (nearest branch to start)
    initial_q: np.ndarray | None = None  # the initial target's joints


def _describe_contacts(world: PlanningWorld, q) -> str:
    pairs = world.colliding_pairs(q)
    if pairs:
        return "in collision: " + ", ".join(f"{a} / {b}" for a, b in pairs[:3])
    return f"closer than the {world.settings.margin} m clearance margin (planner.margin_m) to an obstacle or link"


def resolve_target(world: PlanningWorld, resolver: GoalResolver, source: str, key: str,
                   target: TargetSpec, seed_q: np.ndarray) -> np.ndarray:
    goal = target.pose if target.pose else target.joints
    resolution = resolver.resolve(goal, seed_q)
    if resolution.q is not None:
        return resolution.q
    if resolution.reason == "goal unreachable":
        raise located(source, f"{key}.pose", "unreachable: the Newton IK found no solution within the joint limits")
    if target.joints:
        raise located(source, f"{key}.joints", _describe_contacts(world, np.array(target.joints)))
    raise located(source, f"{key}.pose", f"every one of the {resolution.solutions_found} IK solutions is "
                  "in collision or within the clearance margin")


def build_planning_problem(scenario: LoadedScenario, parallelism: bool = True) -> PlanningProblem:
    """World + start/goal joints. The initial pose is solved from `home` (nearest branch)."""
    settings = dataclasses.replace(scenario.collision_settings(), parallelism=parallelism)
    description = scenario.description
    world = PlanningWorld(list(scenario.static_obstacles), [m.placed for m in scenario.moving_obstacles],
                          settings=settings, urdf_path=scenario.robot_model, description=description)
    ik = NewtonIk(ArmKinematics.create(scenario.robot_model, description))
    resolver = GoalResolver(ik, world)
    home = description.configurations["home"]
    spec = scenario.spec
    start_q = resolve_target(world, resolver, scenario.source, "initial", spec.initial, home)
    goal_q = resolve_target(world, resolver, scenario.source, "goal", spec.goal, start_q)
    goal = spec.goal.pose if spec.goal.pose else spec.goal.joints
    _check_moving_obstacles_start_clear(scenario, world, start_q)
    return PlanningProblem(scenario, world, ik, start_q, goal, goal_q, initial_q=start_q.copy())


def _check_moving_obstacles_start_clear(scenario: LoadedScenario, world: PlanningWorld, start_q) -> None:
    """A moving obstacle must not appear inside the arm (at its initial configuration)."""
    count = len(scenario.moving_obstacles)
    for i, obstacle in enumerate(scenario.moving_obstacles):
        sample = obstacle.motion.sample(obstacle.appear_time_s)
        positions = [None] * count
        positions[i] = sample.position
        touching = [pair for pair in world.colliding_pairs(start_q, positions) if any(obstacle.name in g for g in pair)]
        if touching:
            raise located(scenario.source, f"moving_obstacles[{i}]",
                          f"'{obstacle.name}' appears inside the arm at t = {obstacle.appear_time_s} s "
                          f"(position {np.round(sample.position, 3).tolist()}, touching {touching[0][0]})")
