"""Forward kinematics of hand topologies against hand-written compositions."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handsynth.kinematics import (
    HandKinematics,
    dq_from_rotation_translation,
    dq_to_rotation_translation,
    matrix_from_quaternion,
    random_line,
)
from handsynth.topology import Topology


def homogeneous(dq):
    q, t = dq_to_rotation_translation(dq)
    out = np.zeros((*dq.shape[:-1], 4, 4))
    out[..., :3, :3] = matrix_from_quaternion(q)
    out[..., :3, 3] = t
    out[..., 3, 3] = 1.0
    return out


def joint_matrix(kind, line, value):
    """4 x 4 displacement of one joint, written directly (rotation about a line or a slide)."""
    s, s0 = line[:3], line[3:]
    out = np.eye(4)
    if kind == "R":
        c = np.cross(s, s0)  # a point on the axis
        rot = Rotation.from_rotvec(value * s).as_matrix()
        out[:3, :3] = rot
        out[:3, 3] = c - rot @ c
    else:
        out[:3, 3] = value * s
    return out


def hand_axes(rng, kin, scale=1.0):
    axes = random_line(rng, scale, kin.n_joints)
    axes[kin.prismatic, 3:] = 0.0
    return axes


TOPOLOGIES = [
    Topology([0, 1, 1, 2, 2], [2, 1, 2, 2, 2]),
    Topology([0, 0, 0], ["RP", "2R", "PR"]),
    Topology([0, 1, 1], ["R", "RRP", "PR"]),
    Topology([0], ["RPR"]),
]


def test_joint_numbering_and_branches():
    kin = HandKinematics(Topology([0, 1, 1, 2, 2], [2, 1, 2, 2, 2]))
    assert kin.n_joints == 9
    assert kin.joint_edge == (1, 1, 2, 3, 3, 4, 4, 5, 5)
    assert kin.joint_index == (1, 2, 1, 1, 2, 1, 2, 1, 2)
    assert kin.joint_parent == (-1, 0, 1, 1, 3, 2, 5, 2, 7)
    assert kin.branch_joints == ((0, 1, 3, 4), (0, 1, 2, 5, 6), (0, 1, 2, 7, 8))
    wristless = HandKinematics(Topology([0, 0, 0], ["RP", "2R", "PR"]))
    assert wristless.joint_type == ("R", "P", "R", "R", "P", "R")
    assert wristless.joint_parent == (-1, 0, -1, 2, -1, 4)


def test_forward_numbering_ignores_edge_order():
    # edge 1 hangs from edge 3: the parent's joints come later in the numbering
    kin = HandKinematics(Topology([3, 3, 0], [2, 1, 1]))
    assert kin.joint_parent == (3, 0, 3, -1)
    assert kin.branch_joints == ((3, 0, 1), (3, 2))
    rng = np.random.default_rng(0)
    axes = hand_axes(rng, kin)
    values = rng.normal(size=4)
    disp = homogeneous(kin.displacements(axes, values))
    for i, branch in enumerate(kin.branch_joints):
        expected = np.eye(4)
        for j in branch:
            expected = expected @ joint_matrix(kin.joint_type[j], axes[j], values[j])
        np.testing.assert_allclose(disp[i], expected, atol=1e-12)


@pytest.mark.parametrize("topology", TOPOLOGIES, ids=str)
def test_displacements_match_matrix_products(topology):
    kin = HandKinematics(topology)
    rng = np.random.default_rng(1)
    axes = hand_axes(rng, kin)
    values = rng.uniform(-2, 2, size=(3, kin.n_joints))
    disp = homogeneous(kin.displacements(axes, values))
    assert disp.shape == (3, kin.n_fingertips, 4, 4)
    for k in range(3):
        for i, branch in enumerate(kin.branch_joints):
            expected = np.eye(4)
            for j in branch:
                expected = expected @ joint_matrix(kin.joint_type[j], axes[j], values[k, j])
            np.testing.assert_allclose(disp[k, i], expected, atol=1e-12)
    np.testing.assert_allclose(
        kin.displacements(axes, np.zeros(kin.n_joints))[:, 0], np.ones(kin.n_fingertips)
    )


@pytest.mark.parametrize("topology", TOPOLOGIES, ids=str)
def test_moved_axes_and_fingertip_poses(topology):
    kin = HandKinematics(topology)
    rng = np.random.default_rng(2)
    axes = hand_axes(rng, kin)
    values = rng.uniform(-2, 2, size=kin.n_joints)
    moved = kin.moved_axes(axes, values)
    for j in range(kin.n_joints):
        g = np.eye(4)
        path = []
        h = kin.joint_parent[j]
        while h >= 0:
            path.append(h)
            h = kin.joint_parent[h]
        for h in reversed(path):
            g = g @ joint_matrix(kin.joint_type[h], axes[h], values[h])
        s = g[:3, :3] @ axes[j, :3]
        np.testing.assert_allclose(moved[j, :3], s, atol=1e-12)
        if kin.joint_type[j] == "R":
            c = g[:3, :3] @ np.cross(axes[j, :3], axes[j, 3:]) + g[:3, 3]
            np.testing.assert_allclose(moved[j, 3:], np.cross(c, s), atol=1e-12)
        else:
            np.testing.assert_allclose(moved[j, 3:], 0.0)
    q = Rotation.random(kin.n_fingertips, random_state=3).as_quat(scalar_first=True)
    reference = dq_from_rotation_translation(q, rng.normal(size=(kin.n_fingertips, 3)))
    poses = homogeneous(kin.fingertip_poses(axes, values, reference))
    disp = homogeneous(kin.displacements(axes, values))
    np.testing.assert_allclose(poses, disp @ homogeneous(reference), atol=1e-12)


def spatial_twist(h_dot, h):
    """Fixed-frame twist (omega, v0) of a moving frame from dH/dt and H."""
    xi = h_dot @ np.linalg.inv(h)
    omega = np.array([xi[2, 1], xi[0, 2], xi[1, 0]])
    return np.concatenate([omega, xi[:3, 3]])


@pytest.mark.parametrize("topology", TOPOLOGIES, ids=str)
def test_twists_and_accelerations_are_time_derivatives(topology):
    kin = HandKinematics(topology)
    rng = np.random.default_rng(4)
    axes = hand_axes(rng, kin)
    v0 = rng.uniform(-2, 2, size=kin.n_joints)
    rates = rng.normal(size=kin.n_joints)
    acc = rng.normal(size=kin.n_joints)

    def values(t):
        return v0 + t * rates + 0.5 * t * t * acc

    h = 1e-5
    disp = homogeneous(kin.displacements(axes, values(0.0)))
    disp_dot = (
        homogeneous(kin.displacements(axes, values(h)))
        - homogeneous(kin.displacements(axes, values(-h)))
    ) / (2 * h)
    twists = kin.fingertip_twists(axes, values(0.0), rates)
    for i in range(kin.n_fingertips):
        np.testing.assert_allclose(twists[i], spatial_twist(disp_dot[i], disp[i]), atol=1e-7)
    twist_dot = (
        kin.fingertip_twists(axes, values(h), rates + h * acc)
        - kin.fingertip_twists(axes, values(-h), rates - h * acc)
    ) / (2 * h)
    np.testing.assert_allclose(
        kin.fingertip_accelerations(axes, values(0.0), rates, acc), twist_dot, atol=1e-7
    )


def test_point_velocity_from_twist():
    # a single revolute about z through (1, 0, 0): the origin moves with omega x (0 - c)
    kin = HandKinematics(Topology([0], ["R"]))
    axes = np.array([[0.0, 0.0, 1.0, 0.0, -1.0, 0.0]])  # s0 = c x s, c = (1, 0, 0)
    twist = kin.fingertip_twists(axes, np.zeros(1), np.array([2.0]))
    np.testing.assert_allclose(twist[0], [0, 0, 2.0, 0, -2.0, 0])
