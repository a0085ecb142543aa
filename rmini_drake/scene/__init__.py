"""The scene: shapes, obstacle motions, placed obstacles, colours, and `register_scene`.

Imports go one way: scene <- scenario <- simulation (systems, stations); nothing here
imports from the scenario, planning, systems, station, simulation or hardware packages.
"""

from rmini_drake.scene.obstacle_motion import HarmonicMotion, ObstacleSample, WaypointMotion
from rmini_drake.scene.obstacles import ABSENT_POSITION, MovingObstacleDef, PlacedObstacle
from rmini_drake.scene.registration import FLOOR_COLOR, OBSTACLE_COLOR, RegisteredScene, register_scene
from rmini_drake.scene.shapes import FLOOR_SIZE, ShapeSpec

__all__ = ["ABSENT_POSITION", "FLOOR_COLOR", "FLOOR_SIZE", "OBSTACLE_COLOR", "HarmonicMotion", "MovingObstacleDef",
           "ObstacleSample", "PlacedObstacle", "RegisteredScene", "ShapeSpec", "WaypointMotion", "register_scene"]
