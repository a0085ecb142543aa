"""What a station factory returns: the station diagram and the parts the runner may need."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role


@dataclass
class StationHandles:
    """A built station.

    diagram: the station Diagram; its exported ports are the same for every station
      (see rmini_drake/station/__init__.py).
    plant, scene_graph, arm: the station's plant (simulated, or geometry-only on hardware).
    obstacle_frames: moving obstacle name -> FrameId that its `<name>.pose` input poses.
    initial_position: the joints the arm starts at (6); the station set it itself.
    hardware: True for the physical arm (the run then goes at real time).
    visualizer: the MeshcatVisualizer inside the station, when built with a meshcat.
    meshcat: that Meshcat (the predictive mode draws its predicted obstacles there).
    lcm: the hardware station's DrakeLcm (its LcmInterfaceSystem pumps it): other LCM
      systems of the diagram, e.g. an obstacle tracker's subscriber, use it too.
    """

    diagram: object
    plant: object
    scene_graph: object
    arm: object
    obstacle_frames: dict
    initial_position: np.ndarray
    hardware: bool = False
    visualizer: object | None = None
    meshcat: object | None = None  # what the visualizer draws into (other systems may draw there too)
    lcm: object | None = None


def add_meshcat(builder, scene_graph, meshcat, replay_fps: float):
    """A MeshcatVisualizer of the station's illustration geometry (None without a meshcat)."""
    if meshcat is None:
        return None
    params = MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1.0 / replay_fps)
    return MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
