"""The three facts of docs/DESIGN.md §2, each of which the wrong DH reading would fail."""

import numpy as np

from rmini_drake.dh_kinematics import dh_link_transform
from rmini_drake.model_facts import jacobian_rank_report, solve_eq41_poses, wrist_axes_miss_distance
from rmini_drake.paper import EQ41_GOAL_POSE, EQ41_INITIAL_POSE
from rmini_drake.poses import pose_from_paper_form


def test_jacobian_has_rank_6_at_random_configurations(kinematics):
    report = jacobian_rank_report(kinematics, samples=300, seed=7)
    assert report.min_rank == 6


def test_standard_dh_reading_of_table_1_is_rank_deficient():
    # The paper's own eq. 3.2 (standard DH, Table 1 as printed): joints 1 and 2 coaxial.
    a = [0, 0, -0.373, -0.08, 0, 0]
    alpha = np.radians([0, -90, 0, -90, -90, -90])
    d = [0.196, 0, 0, 0, 0.391, 0]

    def tool(q):
        pose = np.eye(4)
        for i in range(6):
            ct, st, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(alpha[i]), np.sin(alpha[i])
            pose = pose @ np.array([[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st],
                                    [0, sa, ca, d[i]], [0, 0, 0, 1]])
        return pose

    q = np.array([0.3, 0.7, -0.4, 0.9, 1.1, -0.5])
    columns = []
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = 1e-6
        delta = (tool(q + dq) - tool(q - dq)) / 2e-6
        columns.append(np.concatenate([delta[:3, 3], delta[:3, :3].ravel()]))
    assert np.linalg.matrix_rank(np.array(columns).T, tol=1e-6) == 5


def test_modified_dh_row_transform_order():
    # Rx(alpha) Tx(a) Rz(theta) Tz(d): the origin lands at Rx(alpha) (a, 0, d).
    t = dh_link_transform(np.radians(-90), -0.08, 0.3, 0.391)
    assert np.allclose(t[:3, 3], [-0.08, 0.391, 0.0])


def test_wrist_axes_meet_in_one_point(kinematics, rng):
    for _ in range(50):
        q = rng.uniform(kinematics.lower, kinematics.upper)
        point, miss = wrist_axes_miss_distance(kinematics, q)
        assert miss < 1e-9
        # ... and that point is the tool frame origin (tool frame = DH frame 6).
        assert np.allclose(point, kinematics.tool_pose(q).translation(), atol=1e-9)


def test_both_eq41_poses_are_reachable_exactly_from_home(ik, kinematics, description):
    results = solve_eq41_poses(ik, description.configurations["home"])
    for name, pose in (("initial", EQ41_INITIAL_POSE), ("goal", EQ41_GOAL_POSE)):
        result = results[name]
        assert result.converged, name
        assert result.residual < 1e-9
        reached = kinematics.tool_pose(result.q)
        target = pose_from_paper_form(pose)
        assert np.allclose(reached.translation(), target.translation(), atol=1e-9)
        assert np.allclose(reached.rotation().matrix(), target.rotation().matrix(), atol=1e-9)
