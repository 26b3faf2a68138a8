"""Dual-quaternion algebra: products, inverses, conversions, joint displacements."""

import numpy as np
import pytest

from handsynth.kinematics import (
    check_dual_quaternion,
    dq_conjugate,
    dq_from_rotation_translation,
    dq_identity,
    dq_multiply,
    dq_prismatic,
    dq_revolute,
    dq_sign_align,
    dq_to_rotation_translation,
    dq_transform_line,
    dq_transform_point,
    matrix_from_quaternion,
    plucker_line,
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_multiply,
)


def random_poses(rng, size):
    q = rng.normal(size=(size, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    t = rng.normal(scale=2.0, size=(size, 3))
    return dq_from_rotation_translation(q, t), q, t


def test_multiply_is_associative_and_has_identity():
    rng = np.random.default_rng(1)
    a, b, c = (rng.normal(size=(5, 8)) for _ in range(3))
    left = dq_multiply(dq_multiply(a, b), c)
    right = dq_multiply(a, dq_multiply(b, c))
    np.testing.assert_allclose(left, right, atol=1e-12)
    np.testing.assert_allclose(dq_multiply(dq_identity((5,)), a), a)
    np.testing.assert_allclose(dq_multiply(a, dq_identity()), a)


def test_conjugate_is_inverse_of_unit_dual_quaternion():
    rng = np.random.default_rng(2)
    poses, _, _ = random_poses(rng, 6)
    check_dual_quaternion(poses)
    np.testing.assert_allclose(
        dq_multiply(poses, dq_conjugate(poses)), dq_identity((6,)), atol=1e-12
    )
    np.testing.assert_allclose(
        dq_multiply(dq_conjugate(poses), poses), dq_identity((6,)), atol=1e-12
    )


def test_rotation_translation_round_trip_and_point_transform():
    rng = np.random.default_rng(3)
    poses, q, t = random_poses(rng, 7)
    q2, t2 = dq_to_rotation_translation(poses)
    np.testing.assert_allclose(q2, q, atol=1e-12)
    np.testing.assert_allclose(t2, t, atol=1e-12)
    p = rng.normal(size=(7, 3))
    expected = np.einsum("nij,nj->ni", matrix_from_quaternion(q), p) + t
    np.testing.assert_allclose(dq_transform_point(poses, p), expected, atol=1e-12)


def test_product_composes_displacements_like_matrices():
    rng = np.random.default_rng(4)
    a, qa, ta = random_poses(rng, 4)
    b, qb, tb = random_poses(rng, 4)
    ra, rb = matrix_from_quaternion(qa), matrix_from_quaternion(qb)
    q, t = dq_to_rotation_translation(dq_multiply(a, b))
    np.testing.assert_allclose(matrix_from_quaternion(q), ra @ rb, atol=1e-12)
    np.testing.assert_allclose(t, np.einsum("nij,nj->ni", ra, tb) + ta, atol=1e-12)


def test_quaternion_matrix_round_trip_and_axis_angle():
    rng = np.random.default_rng(5)
    q = rng.normal(size=(10, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    q *= np.sign(q[:, :1])
    np.testing.assert_allclose(quaternion_from_matrix(matrix_from_quaternion(q)), q, atol=1e-10)
    axis = np.array([0.0, 0.0, 2.0])
    qz = quaternion_from_axis_angle(axis, np.pi / 2)
    np.testing.assert_allclose(
        matrix_from_quaternion(qz), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12
    )
    np.testing.assert_allclose(quaternion_from_axis_angle([0, 0, np.pi / 2]), qz, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_axis_angle([0, 0, 1, np.pi / 2]), qz, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_axis_angle([0, 0, 0]), [1, 0, 0, 0])
    np.testing.assert_allclose(
        quaternion_multiply(qz, qz), quaternion_from_axis_angle(axis, np.pi), atol=1e-12
    )


def test_revolute_fixes_points_of_its_axis_and_rotates_by_theta():
    rng = np.random.default_rng(6)
    s = rng.normal(size=(5, 3))
    c = rng.normal(size=(5, 3))
    theta = rng.uniform(-3, 3, size=5)
    line = plucker_line(s, c)
    disp = dq_revolute(line, theta)
    check_dual_quaternion(disp)
    np.testing.assert_allclose(dq_transform_point(disp, c), c, atol=1e-12)
    np.testing.assert_allclose(
        dq_transform_point(disp, c + 2.5 * line[:, :3]), c + 2.5 * line[:, :3], atol=1e-12
    )
    q, _ = dq_to_rotation_translation(disp)
    expected = quaternion_from_axis_angle(line[:, :3], theta)
    np.testing.assert_allclose(
        matrix_from_quaternion(q), matrix_from_quaternion(expected), atol=1e-12
    )


def test_prismatic_translates_along_its_direction():
    s = np.array([0.0, 0.6, 0.8])
    disp = dq_prismatic(s, 3.0)
    np.testing.assert_allclose(dq_transform_point(disp, [1.0, 1.0, 1.0]), [1.0, 2.8, 3.4])


def test_transform_line_moves_points_and_direction():
    rng = np.random.default_rng(7)
    poses, q, _ = random_poses(rng, 5)
    s = rng.normal(size=(5, 3))
    c = rng.normal(size=(5, 3))
    moved = dq_transform_line(poses, plucker_line(s, c))
    r = matrix_from_quaternion(q)
    expected = plucker_line(np.einsum("nij,nj->ni", r, s), dq_transform_point(poses, c))
    np.testing.assert_allclose(moved, expected, atol=1e-12)


def test_sign_align_and_check():
    rng = np.random.default_rng(8)
    poses, _, _ = random_poses(rng, 3)
    np.testing.assert_allclose(dq_sign_align(-poses, poses), poses)
    np.testing.assert_allclose(dq_sign_align(poses, poses), poses)
    with pytest.raises(ValueError, match="shape"):
        check_dual_quaternion(np.zeros(7))
    with pytest.raises(ValueError, match="unit"):
        check_dual_quaternion(2 * poses)
