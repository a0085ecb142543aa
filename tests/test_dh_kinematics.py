import numpy as np
from pydrake.common.eigen_geometry import Quaternion

from rmini_drake.dh_kinematics import dh_forward_kinematics, dh_tool_pose_paper_form, quaternion_xyzw_from_matrix


def test_dh_fk_matches_multibodyplant_at_1000_random_configurations(description, kinematics, rng):
    worst = 0.0
    for _ in range(1000):
        q = rng.uniform(kinematics.lower - 1.0, kinematics.upper + 1.0)
        dh = dh_forward_kinematics(description, q)
        mbp = kinematics.tool_pose(q).GetAsMatrix4()
        worst = max(worst, float(np.abs(dh - mbp).max()))
    assert worst < 1e-9


def test_quaternion_is_xyzw_and_matches_drake(rng):
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        rotation = Quaternion(w=q[0], x=q[1], y=q[2], z=q[3]).rotation()
        xyzw = quaternion_xyzw_from_matrix(rotation)
        expected = np.array([q[1], q[2], q[3], q[0]]) * np.sign(q[0])
        assert np.allclose(xyzw, expected, atol=1e-12)


def test_paper_form_of_an_eq41_solution_is_the_normalised_eq41_pose(description, ik):
    from rmini_drake.paper import EQ41_INITIAL_POSE
    result = ik.solve(EQ41_INITIAL_POSE, description.configurations["home"], tolerance=1e-12)
    expected = np.array(EQ41_INITIAL_POSE, dtype=float)
    expected[:4] /= np.linalg.norm(expected[:4])
    assert np.allclose(dh_tool_pose_paper_form(description, result.q), expected, atol=1e-9)
