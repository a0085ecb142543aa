"""The one place scene geometry (floor, static and moving obstacles) enters a MultibodyPlant.

Two uses, one function (`register_scene`):

- `collision=True` (the planning world, and through it the collision monitor): every
  obstacle is a body of its own with collision and visual geometry, static ones welded
  to the world, moving ones free bodies (their pose is part of the plant's q), so
  distance queries can tell the obstacles apart from each other and from the floor.
- `collision=False` (both stations): illustration only. The floor and static obstacles
  are visual geometry on the world body; each moving obstacle is a frame of its own
  SceneGraph source, posed by a `MovingObstacle` system through `<name>.pose`. A plant
  would refuse proximity geometry it does not own (docs/DESIGN.md §3b), and contact in the
  simulated station is measured by the CollisionMonitor instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import GeometryFrame, GeometryInstance, MakePhongIllustrationProperties
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from rmini_drake.scene.obstacles import PlacedObstacle
from rmini_drake.scene.shapes import FLOOR_SIZE, ShapeSpec

OBSTACLE_COLOR = np.array([0.55, 0.25, 0.75, 0.6])
FLOOR_COLOR = np.array([0.6, 0.6, 0.6, 1.0])
FLOOR_NAME = "floor"


@dataclass
class RegisteredScene:
    """What `register_scene` added.

    obstacle_bodies: obstacle name -> body (collision=True only), static and moving.
    moving_bodies: the moving obstacles' free bodies, in the given order (collision=True).
    moving_sources: moving obstacle name -> (SourceId, FrameId) (collision=False).
    """

    obstacle_bodies: dict = field(default_factory=dict)
    moving_bodies: list = field(default_factory=list)
    moving_sources: dict = field(default_factory=dict)

    @property
    def moving_frames(self) -> dict:
        return {name: frame for name, (_source, frame) in self.moving_sources.items()}


def register_scene(plant, static_obstacles: list[PlacedObstacle], moving_obstacles: list[PlacedObstacle], *,
                   collision: bool, scene_graph=None) -> RegisteredScene:
    """Adds the floor and the obstacles to an unfinalised plant (see the module docstring).

    scene_graph: needed when collision=False and there are moving obstacles (their frames).
    """
    world = plant.world_body()
    registered = RegisteredScene()
    floor_pose = RigidTransform([0, 0, -FLOOR_SIZE[2] / 2])
    floor = ShapeSpec("box", FLOOR_SIZE).to_drake()
    if collision:
        _register(plant, world, floor_pose, floor, FLOOR_NAME, FLOOR_COLOR)
        for obstacle in static_obstacles:
            body = _add_obstacle_body(plant, obstacle, registered)
            plant.WeldFrames(world.body_frame(), body.body_frame(), obstacle.pose)
        registered.moving_bodies = [_add_obstacle_body(plant, obstacle, registered) for obstacle in moving_obstacles]
        return registered
    plant.RegisterVisualGeometry(world, floor_pose, floor, FLOOR_NAME, FLOOR_COLOR)
    for obstacle in static_obstacles:
        plant.RegisterVisualGeometry(world, obstacle.pose, obstacle.shape.to_drake(), obstacle.name, OBSTACLE_COLOR)
    if moving_obstacles and scene_graph is None:
        raise ValueError("register_scene(collision=False) needs the scene_graph for moving obstacles")
    for obstacle in moving_obstacles:
        source = scene_graph.RegisterSource(f"moving_obstacle_{obstacle.name}")
        frame = scene_graph.RegisterFrame(source, GeometryFrame(obstacle.name))
        geometry = scene_graph.RegisterGeometry(
            source, frame, GeometryInstance(RigidTransform(), obstacle.shape.to_drake(), obstacle.name))
        scene_graph.AssignRole(source, geometry, MakePhongIllustrationProperties(OBSTACLE_COLOR))
        registered.moving_sources[obstacle.name] = (source, frame)
    return registered


def _register(plant, body, pose, shape, name, color):
    plant.RegisterCollisionGeometry(body, pose, shape, name, CoulombFriction(0.5, 0.5))
    plant.RegisterVisualGeometry(body, pose, shape, name, color)


def _add_obstacle_body(plant, obstacle: PlacedObstacle, registered: RegisteredScene):
    instance = plant.AddModelInstance(obstacle.name)
    body = plant.AddRigidBody(obstacle.name, instance, SpatialInertia(1.0, np.zeros(3), UnitInertia(0.01, 0.01, 0.01)))
    _register(plant, body, RigidTransform(), obstacle.shape.to_drake(), obstacle.name, OBSTACLE_COLOR)
    registered.obstacle_bodies[obstacle.name] = body
    return body
