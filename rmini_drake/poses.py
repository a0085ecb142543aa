"""Poses in the paper's form `c_pose = [qx, qy, qz, qw, x, y, z]` (eq. 3.6, MoveIt order).

The quaternion comes first in (x, y, z, w) order, so (0, 0, 0, 1) is the identity; it is
normalised on input. Drake's `Quaternion` takes (w, x, y, z): this module is the one place
that converts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from rmini_drake.errors import RminiUserError

PosePaperForm = Sequence[float]


def pose_from_paper_form(values: PosePaperForm, what: str = "pose") -> RigidTransform:
    """[qx, qy, qz, qw, x, y, z] -> RigidTransform; the quaternion is normalised."""
    try:
        array = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise RminiUserError(
            f"{what}: expected 7 numbers [qx, qy, qz, qw, x, y, z], got {values!r}") from None
    if array.shape != (7,):
        raise RminiUserError(f"{what}: expected 7 numbers [qx, qy, qz, qw, x, y, z], got {len(array)}")
    if not np.all(np.isfinite(array)):
        raise RminiUserError(f"{what}: values must be finite, got {array.tolist()}")
    qx, qy, qz, qw = array[:4]
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if norm < 1e-9:
        raise RminiUserError(f"{what}: quaternion (qx, qy, qz, qw) must not be zero")
    quaternion = Quaternion(w=qw / norm, x=qx / norm, y=qy / norm, z=qz / norm)
    return RigidTransform(RotationMatrix(quaternion), array[4:])


def pose_to_paper_form(pose: RigidTransform) -> np.ndarray:
    """RigidTransform -> [qx, qy, qz, qw, x, y, z] with qw >= 0."""
    q = pose.rotation().ToQuaternion()
    quat = np.array([q.x(), q.y(), q.z(), q.w()])
    if quat[3] < 0:
        quat = -quat
    return np.concatenate([quat, pose.translation()])


def as_rigid_transform(pose, what: str = "pose") -> RigidTransform:
    """Accepts a RigidTransform or the paper's 7-vector form."""
    if isinstance(pose, RigidTransform):
        return pose
    return pose_from_paper_form(pose, what)


def rotation_error_vector(r_goal: np.ndarray, r_current: np.ndarray) -> np.ndarray:
    """Axis-angle vector w (world frame) with exp(w) R_current = R_goal, |w| <= pi."""
    r_err = r_goal @ r_current.T
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r_err.tolist()  # floats: cheap scalar math
    sx, sy, sz = r21 - r12, r02 - r20, r10 - r01
    angle = math.acos(min(1.0, max(-1.0, 0.5 * (r00 + r11 + r22 - 1.0))))
    if angle < 1e-7:
        return np.array([0.5 * sx, 0.5 * sy, 0.5 * sz])
    if angle > math.pi - 1e-4:
        # Near pi the skew part vanishes: take the axis from the symmetric part.
        sym = (r_err + np.eye(3)) / 2.0
        axis = sym[:, int(np.argmax(np.diag(sym)))]
        axis = axis / np.linalg.norm(axis)
        if axis @ np.array([sx, sy, sz]) < 0:
            axis = -axis
        return angle * axis
    scale = angle / (2.0 * math.sin(angle))
    return np.array([scale * sx, scale * sy, scale * sz])
