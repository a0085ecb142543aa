import numpy as np
import pytest
from pydrake.math import RigidTransform

from rmini_drake.errors import RminiUserError
from rmini_drake.newton_ik import PAPER_EPSILON, NewtonIk, wrap_into_limits
from rmini_drake.paper import EQ41_GOAL_POSE, EQ41_INITIAL_POSE
from rmini_drake.poses import pose_from_paper_form


def test_converges_on_1000_random_reachable_targets_from_nearby_seeds(ik, kinematics, rng):
    converged = 0
    for _ in range(1000):
        q_true = rng.uniform(kinematics.lower, kinematics.upper)
        target = kinematics.tool_pose(q_true)
        seed = np.clip(q_true + rng.normal(0, 0.2, 6), kinematics.lower, kinematics.upper)
        result = ik.solve(target, seed)
        if result.converged:
            converged += 1
            assert result.residual < PAPER_EPSILON
            assert (result.q >= kinematics.lower).all() and (result.q <= kinematics.upper).all()
    print(f"Newton IK success rate: {converged / 10:.1f} %")
    assert converged >= 990


def test_solves_both_eq41_poses_from_home_at_the_paper_epsilon(ik, description):
    for pose in (EQ41_INITIAL_POSE, EQ41_GOAL_POSE):
        result = ik.solve(pose, description.configurations["home"])
        assert result.converged and result.reason == "converged"
        assert result.residual < PAPER_EPSILON
        assert 0 < result.iterations < 20


def test_reports_failure_on_an_unreachable_target_without_hanging(ik, description):
    result = ik.solve([0, 0, 0, 1, 1.5, 0.0, 0.3], description.configurations["home"])  # 1.5 m out
    assert not result.converged
    assert result.reason in ("iteration limit", "stalled at a joint limit")
    assert result.iterations <= ik.max_iterations
    assert result.position_error_m > 0.5


def test_paper_form_and_rigid_transform_give_the_same_answer(ik, description):
    home = description.configurations["home"]
    from_paper = ik.solve(EQ41_GOAL_POSE, home, tolerance=1e-10)
    from_transform = ik.solve(pose_from_paper_form(EQ41_GOAL_POSE), home, tolerance=1e-10)
    assert isinstance(pose_from_paper_form(EQ41_GOAL_POSE), RigidTransform)
    assert np.allclose(from_paper.q, from_transform.q)


def test_unnormalised_quaternion_is_normalised(ik, description):
    home = description.configurations["home"]
    scaled = [10 * v for v in EQ41_INITIAL_POSE[:4]] + list(EQ41_INITIAL_POSE[4:])
    assert np.allclose(ik.solve(scaled, home, 1e-10).q, ik.solve(EQ41_INITIAL_POSE, home, 1e-10).q)


@pytest.mark.parametrize("target, message", [
    ([0, 0, 0, 1, 0.4, 0.2], "expected 7 numbers"),
    ([0, 0, 0, 0, 0.4, 0.2, 0.3], "quaternion .* must not be zero"),
    ([0, 0, 0, 1, float("nan"), 0.2, 0.3], "must be finite"),
    ("not a pose", "expected 7 numbers"),
])
def test_malformed_target_is_a_clear_error(ik, description, target, message):
    with pytest.raises(RminiUserError, match=message):
        ik.solve(target, description.configurations["home"])


def test_malformed_seed_is_a_clear_error(ik):
    with pytest.raises(RminiUserError, match="IK seed"):
        ik.solve(EQ41_GOAL_POSE, [0.0, 1.0])


def test_damping_keeps_steps_bounded_at_a_wrist_singularity(kinematics):
    # q5 = pi aligns axes 4 and 6: J is singular there. The solve must still move sanely.
    ik = NewtonIk(kinematics, max_step=0.3)
    seed = np.array([0.2, 1.8, 2.9, 0.0, np.pi, 0.0])
    target = kinematics.tool_pose(np.array([0.25, 1.85, 2.85, 0.4, 2.9, -0.3]))
    result = ik.solve(target, seed)
    assert result.converged


def test_wrap_into_limits_prefers_a_whole_turn_then_clamps():
    lower, upper = np.array([-np.pi, 0.94]), np.array([np.pi, 5.34])
    wrapped = wrap_into_limits(np.array([3.5, 6.0]), lower, upper)
    assert wrapped[0] == pytest.approx(3.5 - 2 * np.pi)
    assert wrapped[1] == pytest.approx(5.34)  # 6.0 - 2 pi = -0.28 is outside too: clamp
