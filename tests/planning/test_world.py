import numpy as np
import pytest
from pydrake.math import RigidTransform

from rmini_drake.errors import RminiUserError
from rmini_drake.planning.displacement_bound import joint_displacement_bounds
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.scene.shapes import ShapeSpec


def _shape_points(kinematics, description, q):
    """World positions of points on every link's collision shapes (corners, rims, centres)."""
    plant, context = kinematics.plant, kinematics.context
    plant.SetPositions(context, q)
    points = []
    for link in description.links[1:]:
        pose = plant.GetBodyByName(link.name, kinematics.instance).EvalPoseInWorld(context)
        for shape in link.shapes:
            from rmini_drake.urdf_generator import _rpy_to_matrix
            rotation, centre = _rpy_to_matrix(shape.rpy), np.array(shape.xyz)
            if shape.kind == "cylinder":
                r, h = shape.dims
                local = [(r * np.cos(a), r * np.sin(a), z) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)
                         for z in (-h / 2, h / 2)]
            elif shape.kind == "box":
                x, y, z = shape.dims
                local = [(sx * x / 2, sy * y / 2, sz * z / 2) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
            else:
                local = [(0, 0, 0)]
            for p in local:
                points.append(pose.multiply(centre + rotation @ np.array(p)))
    return np.array(points)


def test_displacement_bound_holds_for_every_point_of_the_arm(kinematics, description, rng):
    bounds = joint_displacement_bounds(description)
    worst_ratio = 0.0
    for _ in range(300):
        qa = rng.uniform(kinematics.lower, kinematics.upper)
        qb = qa + rng.normal(0, 0.4, 6)
        bound = bounds @ np.abs(qb - qa)
        # Displacement along the straight edge, sampled finely (the bound covers the whole edge).
        start = _shape_points(kinematics, description, qa)
        worst = max(np.linalg.norm(_shape_points(kinematics, description, qa + s * (qb - qa)) - start, axis=1).max()
                    for s in np.linspace(0.1, 1.0, 10))
        assert worst <= bound + 1e-12
        worst_ratio = max(worst_ratio, worst / bound)
    assert worst_ratio > 0.3  # the bound is not absurdly loose


def test_certified_edge_catches_a_plate_thinner_than_plain_sampling(kinematics):
    # A 2 mm plate across the forearm's sweep when joint 1 turns.
    plate = PlacedObstacle("plate", ShapeSpec("box", (0.6, 0.002, 1.0)), RigidTransform([0.4, 0.0, 0.5]))
    world = PlanningWorld([plate], settings=CollisionSettings(margin=0.01))
    qa = np.array([0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    qb = qa.copy()
    qb[0] = -0.6
    assert world.config_free(qa) and world.config_free(qb)
    assert not world.edge_free(qa, qb)
    # A plain check at a coarse joint step misses it: what certification protects against.
    world.checker.set_edge_step_size(2.0)  # endpoints only
    assert world.checker.CheckEdgeCollisionFree(world.full_configuration(qa), world.full_configuration(qb))


def test_edge_sampling_density_follows_the_margin(wall_world):
    qa, qb = np.zeros(6), np.array([1.0, 0, 0, 0, 0, 0])
    n = wall_world.edge_samples(qa, qb)
    assert n == int(np.ceil(wall_world.displacement_bounds[0] / (2 * wall_world.settings.margin)))
    # Wrist roll moves points far less per radian than the base joint: fewer samples.
    assert wall_world.edge_samples(qa, np.array([0, 0, 0, 0, 0, 1.0])) < n / 5


def test_moving_obstacle_is_part_of_the_configuration(kinematics):
    cylinder = PlacedObstacle("cylinder", ShapeSpec("cylinder", (0.1, 1.0)))
    world = PlanningWorld(moving_obstacles=[cylinder], settings=CollisionSettings(margin=0.01))
    home = np.array([0, np.pi / 2, np.pi, 0, np.pi, 0])  # wrist at about (0.39, 0, 0.49)
    assert world.config_free(home, [None])  # absent
    assert world.config_free(home, [np.array([1.5, 0, 0.5])])
    assert not world.config_free(home, [np.array([0.4, 0, 0.5])])
    # Space-time edge: the arm stands still while the cylinder sweeps through it.
    assert not world.edge_free(home, home, [np.array([1.5, 0, 0.5])], [np.array([-1.5, 0, 0.5])])
    assert world.edge_free(home, home, [np.array([1.5, 0, 0.5])], [np.array([1.2, 0, 0.5])])


def test_non_positive_margin_is_rejected():
    with pytest.raises(RminiUserError, match="margin"):
        PlanningWorld(settings=CollisionSettings(margin=0.0))


def test_screened_edge_is_sparser_and_can_miss_what_certification_catches(kinematics):
    plate = PlacedObstacle("plate", ShapeSpec("box", (0.6, 0.002, 1.0)), RigidTransform([0.4, 0.0, 0.5]))
    world = PlanningWorld([plate], settings=CollisionSettings(margin=0.01))
    qa = np.array([0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    qb = qa.copy()
    qb[0] = -0.6
    before = world.samples_checked
    assert world.edge_screen(qa, qb, coarseness=1e6)  # endpoints only: the plate slips through
    assert world.samples_checked - before == 1  # qb only: a screen takes qa as checked
    assert not world.edge_free(qa, qb)
    # A screen rejects only for a real conflict: a sample closer than the margin.
    assert not world.edge_screen(qa, qb, coarseness=1.0)
    with pytest.raises(ValueError, match="coarseness"):
        world.edge_screen(qa, qb, coarseness=0.5)


def test_screen_probes_the_middle_of_an_edge_first(kinematics):
    # The plate sits halfway along the edge: the midpoint probe rejects it at once.
    plate = PlacedObstacle("plate", ShapeSpec("box", (0.6, 0.002, 1.0)), RigidTransform([0.4, 0.0, 0.5]))
    world = PlanningWorld([plate], settings=CollisionSettings(margin=0.01))
    qa = np.array([0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    qb = qa.copy()
    qb[0] = -0.6
    assert world.edge_samples(qa, qb) > 8
    before = world.samples_checked
    assert not world.edge_screen(qa, qb, coarseness=1.5)
    assert world.samples_checked - before == 1


def test_certifying_a_screened_edge_checks_only_the_samples_the_screen_skipped(kinematics):
    plate = PlacedObstacle("plate", ShapeSpec("box", (0.6, 0.002, 1.0)), RigidTransform([0.4, 0.0, 0.5]))
    world = PlanningWorld([plate], settings=CollisionSettings(margin=0.01))
    qa = np.array([1.8, np.pi / 2, np.pi, 0, np.pi, 0])
    qb = qa.copy()
    qb[0] = -1.8
    dense = world.edge_samples(qa, qb)
    coarseness = dense / 3.0 * (1 + 1e-9)  # three intervals: too few to probe, and the plate slips between them
    assert world.edge_screen(qa, qb, coarseness=coarseness)
    before = world.samples_checked
    assert not world.edge_free(qa, qb)  # the refinement still catches the plate
    total = 3 * int(np.ceil(dense / 3))
    # qa is checked now (a screen takes its start as checked), qb and the thirds were screened.
    assert total >= dense and world.samples_checked - before == total - 2
    # The reverse edge reuses the same screen; a free screened edge is certified free.
    assert not world.edge_free(qb, qa)
    qc = qa.copy()
    qc[0] = 2.6
    assert world.edge_screen(qa, qc, coarseness=2.0) and world.edge_free(qa, qc)
