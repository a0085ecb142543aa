"""CollisionMonitor in a small diagram: clearance, cut-off, first contact."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.scene.shapes import ShapeSpec
from rmini_drake.systems.collision_monitor import CollisionMonitor, ObstacleDistances

HOME = np.array([0, np.pi / 2, np.pi, 0, np.pi, 0])  # wrist at about (0.39, 0, 0.49)


def _monitor_diagram(obstacle_x):
    cylinder = PlacedObstacle("cylinder", ShapeSpec("cylinder", (0.1, 1.0)))
    world = PlanningWorld(moving_obstacles=[cylinder], settings=CollisionSettings(margin=1e-3, parallelism=False))
    builder = DiagramBuilder()
    q = builder.AddSystem(ConstantVectorSource(HOME))
    obstacle = builder.AddSystem(ConstantVectorSource([obstacle_x, 0, 0.5, 0, 0, 0, 1.0]))
    monitor = builder.AddSystem(CollisionMonitor(ObstacleDistances(world), ["cylinder"], 0.01))
    builder.Connect(q.get_output_port(), monitor.GetInputPort("position_measured"))
    builder.Connect(obstacle.get_output_port(), monitor.GetInputPort("cylinder.state"))
    return builder.Build(), monitor


def test_collision_monitor_measures_clearance_and_first_contact():
    diagram, monitor = _monitor_diagram(0.9)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.05)
    context = monitor.GetMyContextFromRoot(simulator.get_context())
    clearance = monitor.GetOutputPort("clearance").Eval(context)
    # Cylinder surface at x = 0.8; the tool flange ends near x = 0.46 and 0.49 m high.
    assert 0.25 < clearance[0] < 0.4 and clearance[0] == clearance[1]
    assert monitor.first_contact(context) == (None, None)

    diagram, monitor = _monitor_diagram(1.6)  # farther than the cut-off: reports the cut-off
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.05)
    assert monitor.GetOutputPort("clearance").Eval(monitor.GetMyContextFromRoot(simulator.get_context()))[0] == 0.5

    diagram, monitor = _monitor_diagram(0.35)
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.05)
    context = monitor.GetMyContextFromRoot(simulator.get_context())
    t, name = monitor.first_contact(context)
    assert name == "cylinder" and t == pytest.approx(0.0)
    assert monitor.min_clearance(context) < 0


def test_one_obstacle_and_several_obstacle_worlds_measure_the_same_distances():
    # The one-obstacle world takes the nearest pair; the others attribute each pair to its owner.
    cylinder = PlacedObstacle("cylinder", ShapeSpec("cylinder", (0.1, 1.0)))
    sphere = PlacedObstacle("sphere", ShapeSpec("sphere", (0.08,)))
    settings = CollisionSettings(margin=1e-3, parallelism=False)
    one = ObstacleDistances(PlanningWorld(moving_obstacles=[cylinder], settings=settings))
    two = ObstacleDistances(PlanningWorld(moving_obstacles=[cylinder, sphere], settings=settings))
    for q in (HOME, HOME + 0.3):
        for x in (0.45, 0.6, 0.9, 1.6):
            near_cylinder = one.distances(q, [np.array([x, 0.0, 0.5])])[0]
            alone, far_sphere = two.distances(q, [np.array([x, 0.0, 0.5]), None])
            assert alone == pytest.approx(near_cylinder, abs=1e-9) and far_sphere == 0.5  # absent: the cut-off
        # Each obstacle its own distance: the sphere near the wrist, the cylinder farther.
        both = two.distances(q, [np.array([1.2, 0.0, 0.5]), np.array([0.55, 0.0, 0.5])])
        assert both[1] < both[0] and both[0] == pytest.approx(one.distances(q, [np.array([1.2, 0.0, 0.5])])[0])
