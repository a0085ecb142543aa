"""Forward kinematics straight from the DH table (the paper's eqs. 3.3 and 3.5).

Modified (Craig) convention: T_{i-1,i} = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i).
This is an independent implementation of the kinematics (numpy only): tests compare it
with MultibodyPlant's kinematics of the generated URDF.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.robot_description import RobotDescription


def dh_link_transform(alpha: float, a: float, theta: float, d: float) -> np.ndarray:
    """4x4 homogeneous transform of one modified-DH row."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    ct, st = np.cos(theta), np.sin(theta)
    return np.array([[ct, -st, 0.0, a],
                     [st * ca, ct * ca, -sa, -sa * d],
                     [st * sa, ct * sa, ca, ca * d],
                     [0.0, 0.0, 0.0, 1.0]])


def dh_frames(description: RobotDescription, q) -> list[np.ndarray]:
    """World transforms of DH frames 1..6 at joint values q (base frame = world)."""
    frames, pose = [], np.eye(4)
    for row, theta in zip(description.dh, np.asarray(q, dtype=float)):
        pose = pose @ dh_link_transform(row.alpha, row.a, theta, row.d)
        frames.append(pose)
    return frames


def dh_forward_kinematics(description: RobotDescription, q) -> np.ndarray:
    """4x4 pose of the tool frame (DH frame 6) in the base frame (eq. 3.3)."""
    return dh_frames(description, q)[-1]


def quaternion_xyzw_from_matrix(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w), w >= 0, of a rotation matrix (the eq. 3.5 orientation)."""
    m = rotation
    trace = np.trace(m)
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.zeros(4)
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def dh_tool_pose_paper_form(description: RobotDescription, q) -> np.ndarray:
    """Tool pose as [qx, qy, qz, qw, x, y, z]."""
    pose = dh_forward_kinematics(description, q)
    return np.concatenate([quaternion_xyzw_from_matrix(pose[:3, :3]), pose[:3, 3]])
