"""Pose and rotation maths: each conversion against its definition and its inverse."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cmaplan.geometry import (
    axis_rotation,
    minimal_rotation,
    pose_matrix,
    quaternion_from_rotation,
    rotation_from_quaternion,
    rotation_from_rpy,
    rpy_from_rotation,
    translation,
    yaw_rotation,
)

RNG = np.random.default_rng(0)
ANGLES = [
    tuple(RNG.uniform([-math.pi, -math.pi / 2 + 0.01, -math.pi], [math.pi, math.pi / 2 - 0.01, math.pi]))
    for _ in range(20)
]


def _elementary(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r if axis != 1 else r.T  # about y the signs of the sines swap


def _is_rotation(r: np.ndarray) -> bool:
    return np.allclose(r @ r.T, np.eye(3), atol=1e-12) and math.isclose(np.linalg.det(r), 1.0, abs_tol=1e-12)


@pytest.mark.parametrize("rpy", ANGLES)
def test_rpy_is_the_urdf_convention_and_round_trips(rpy):
    roll, pitch, yaw = rpy
    expected = _elementary(2, yaw) @ _elementary(1, pitch) @ _elementary(0, roll)
    np.testing.assert_allclose(rotation_from_rpy(*rpy), expected, atol=1e-12)
    np.testing.assert_allclose(rpy_from_rotation(expected), rpy, atol=1e-9)


def test_rpy_at_gimbal_lock_keeps_the_rotation():
    r = rotation_from_rpy(0.3, math.pi / 2, -0.4)
    roll, pitch, yaw = rpy_from_rotation(r)
    assert roll == 0.0 and math.isclose(pitch, math.pi / 2)
    np.testing.assert_allclose(rotation_from_rpy(roll, pitch, yaw), r, atol=1e-9)


@pytest.mark.parametrize("rpy", ANGLES)
def test_quaternions_round_trip(rpy):
    r = rotation_from_rpy(*rpy)
    q = quaternion_from_rotation(r)
    assert math.isclose(np.linalg.norm(q), 1.0, abs_tol=1e-12)
    np.testing.assert_allclose(rotation_from_quaternion(q), r, atol=1e-12)
    np.testing.assert_allclose(rotation_from_quaternion(2.0 * np.asarray(q)), r, atol=1e-12)


def test_a_quaternion_is_x_y_z_w():
    half = math.sqrt(0.5)
    np.testing.assert_allclose(
        rotation_from_quaternion([0, 0, half, half]), _elementary(2, math.pi / 2), atol=1e-12
    )
    np.testing.assert_allclose(quaternion_from_rotation(np.eye(3)), (0, 0, 0, 1))


@pytest.mark.parametrize("angle", [-2.5, -0.3, 0.0, 1.0, math.pi])
def test_axis_and_yaw_rotations(angle):
    axis = np.array([0.3, -0.5, 0.8])
    r = axis_rotation(axis, angle)
    assert r.shape == (4, 4) and _is_rotation(r[:3, :3])
    np.testing.assert_allclose(r[:3, :3] @ axis, axis, atol=1e-12)  # the axis stays
    np.testing.assert_allclose(axis_rotation([0, 0, 2], angle), yaw_rotation(angle), atol=1e-12)
    np.testing.assert_allclose(yaw_rotation(angle)[:3, :3], rotation_from_rpy(0, 0, angle), atol=1e-12)


@pytest.mark.parametrize(
    "a, b",
    [
        ([1, 0, 0], [0, 1, 0]),
        ([0, 0, 1], [0.2, -0.1, 0.9]),
        ([0, 0, 1], [0, 0, 3]),
        ([1, 2, 3], [-1, -2, -3]),
    ],
)
def test_the_minimal_rotation_takes_a_onto_b(a, b):
    r = minimal_rotation(a, b)
    assert _is_rotation(r)
    np.testing.assert_allclose(
        r @ (np.asarray(a) / np.linalg.norm(a)), np.asarray(b) / np.linalg.norm(b), atol=1e-12
    )
    normal = np.cross(a, b)
    if np.linalg.norm(normal) > 1e-9:  # the turn is about a x b: that axis stays
        np.testing.assert_allclose(r @ normal, normal, atol=1e-12)


def test_translation():
    t = translation(1.0, -2.0, 0.5)
    np.testing.assert_array_equal(t[:3, :3], np.eye(3))
    np.testing.assert_array_equal(t[:3, 3], [1.0, -2.0, 0.5])


def test_pose_matrix_matches_pybullets_reading_of_its_quaternions():
    import pybullet

    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        position = rng.normal(size=3)
        m = pose_matrix(position, q)
        expected = np.reshape(pybullet.getMatrixFromQuaternion(q), (3, 3))
        np.testing.assert_allclose(m[:3, :3], expected, atol=1e-12)
        np.testing.assert_allclose(m[:3, 3], position)
        np.testing.assert_allclose(m[3], [0, 0, 0, 1])
