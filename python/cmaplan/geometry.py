"""Pose and rotation maths: the one implementation of each conversion the driver uses.

Rotations are (3, 3) matrices and poses (4, 4) homogeneous matrices. RPY angles follow the URDF
convention, ``R = Rz(yaw) Ry(pitch) Rx(roll)``; quaternions are ``(x, y, z, w)``, as URDF, pybullet
and the scene format write them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "axis_rotation",
    "minimal_rotation",
    "quaternion_from_rotation",
    "rotation_from_quaternion",
    "rotation_from_rpy",
    "rpy_from_rotation",
    "translation",
    "yaw_rotation",
]


def translation(x: float, y: float, z: float) -> np.ndarray:
    """A (4, 4) pure translation."""
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def pose_matrix(position: Sequence[float], quaternion: Sequence[float]) -> np.ndarray:
    """A (4, 4) pose from a position and an xyzw quaternion (pybullet's order)."""
    m = np.eye(4)
    m[:3, :3] = rotation_from_quaternion(np.asarray(quaternion, dtype=float))
    m[:3, 3] = position
    return m


def yaw_rotation(yaw: float) -> np.ndarray:
    """A (4, 4) rotation by ``yaw`` [rad] about z."""
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.eye(4)
    r[:2, :2] = [[c, -s], [s, c]]
    return r


def axis_rotation(axis: Sequence[float], angle: float) -> np.ndarray:
    """A (4, 4) rotation by ``angle`` [rad] about ``axis`` (any non-zero length; Rodrigues' formula)."""
    axis = np.asarray(axis, dtype=float)
    k = axis / np.linalg.norm(axis)
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    out = np.eye(4)
    out[:3, :3] = np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * skew @ skew
    return out


def minimal_rotation(a: Sequence[float], b: Sequence[float]) -> np.ndarray:
    """The (3, 3) rotation about a x b that takes the direction of ``a`` onto that of ``b`` (the
    smallest such turn; a half turn about an axis perpendicular to ``a`` when they are opposite)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        axis = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    k = axis / s
    skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * skew + (1 - c) * skew @ skew


def rotation_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The (3, 3) rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` [rad]."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def rpy_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] of a rotation (see :func:`rotation_from_rpy`), pitch in [-pi/2, pi/2];
    at pitch +-pi/2 (gimbal lock) roll is 0."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(math.cos(pitch)) < 1e-9:
        return 0.0, pitch, math.atan2(-r[0, 1], r[1, 1])
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def rotation_from_quaternion(q: Sequence[float]) -> np.ndarray:
    """The (3, 3) rotation of a quaternion ``(x, y, z, w)`` (normalised first)."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quaternion_from_rotation(r: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion ``(x, y, z, w)`` of a (3, 3) rotation."""
    # Shepperd's method: branch on the largest of w, x, y, z for numerical stability.
    trace = np.trace(r)
    if trace > 0:
        s = 2 * math.sqrt(1 + trace)
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4)
    elif r[0, 0] >= r[1, 1] and r[0, 0] >= r[2, 2]:
        s = 2 * math.sqrt(1 + r[0, 0] - r[1, 1] - r[2, 2])
        q = (s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
    elif r[1, 1] >= r[2, 2]:
        s = 2 * math.sqrt(1 + r[1, 1] - r[0, 0] - r[2, 2])
        q = ((r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
    else:
        s = 2 * math.sqrt(1 + r[2, 2] - r[0, 0] - r[1, 1])
        q = ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s)
    norm = math.sqrt(sum(c * c for c in q))
    return tuple(float(c / norm) for c in q)  # type: ignore[return-value]
