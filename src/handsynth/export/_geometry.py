"""Geometry of a kinematic design for drawings and robot descriptions.

A design is joint axes (Plücker lines at the reference configuration, task pose 1) and
joint values at every pose. To draw it or to describe it as links and joints, every
joint gets an *anchor*: the point of its axis nearest to the anchor of the joint before
it (the root joints: nearest to the fixed origin; a prismatic joint: its parent's anchor,
since only its direction is defined). The link after joint ``j`` is the segment from
``j``'s anchor to the anchors of the joints that follow it, or to the fingertip frame's
origin at the end of a fingertip edge.

Every point is in the fixed (root) frame. A link after joint ``j`` moves with the product
of the exponentials of the joints up to and including ``j``; all positions are carried
by the one forward-kinematics builder, :class:`handsynth.kinematics.HandKinematics`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handsynth.kinematics import (
    HandKinematics,
    dq_to_rotation_translation,
    dq_transform_point,
    matrix_from_quaternion,
)
from handsynth.topology import Topology


def joint_anchors(kinematics: HandKinematics, axes: np.ndarray) -> np.ndarray:
    """Anchor point of every joint axis at the reference configuration, shape (n, 3).

    Parameters
    ----------
    kinematics : HandKinematics
        The hand's forward-kinematics builder (gives the joint order and parents).
    axes : ndarray, shape (n, 6)
        Plücker lines ``(s, s0)`` in the fixed frame; prismatic joints use ``s`` only.
    """
    axes = np.asarray(axes, dtype=float)
    anchors = np.zeros((kinematics.n_joints, 3))
    for j in range(kinematics.n_joints):  # parents come before children in joint order
        parent = kinematics.joint_parent[j]
        previous = anchors[parent] if parent >= 0 else np.zeros(3)
        if kinematics.joint_type[j] == "P":
            anchors[j] = previous
            continue
        s, s0 = axes[j, :3], axes[j, 3:]
        s = s / np.linalg.norm(s)
        foot = np.cross(s, s0)  # the point of the line nearest to the origin
        anchors[j] = foot + np.dot(previous - foot, s) * s
    return anchors


@dataclass(frozen=True)
class HandDrawing:
    """Polylines of a design at a sequence of configurations, fixed frame.

    Attributes
    ----------
    links : ndarray, shape (F, L, 2, 3)
        Segment end points of every link at every frame.
    axes : ndarray, shape (F, n, 2, 3)
        A short segment along every joint axis, centred on its anchor.
    fingertips : ndarray, shape (F, b, 4, 3)
        Fingertip frame origin and the tips of its x, y, z unit axes (scaled).
    targets : ndarray, shape (m, b, 4, 3)
        The task's fingertip frames at every pose, same layout.
    joint_types : tuple of str
        ``"R"`` or ``"P"`` per joint.
    pose_of_frame : ndarray, shape (F,)
        Fractional task pose (0-based) each frame shows.
    scale : float
        Size of the design (used for axis and frame lengths).
    """

    links: np.ndarray
    axes: np.ndarray
    fingertips: np.ndarray
    targets: np.ndarray
    joint_types: tuple[str, ...]
    pose_of_frame: np.ndarray
    scale: float


def _frame_points(poses: np.ndarray, size: float) -> np.ndarray:
    """(..., 8) poses -> (..., 4, 3): origin and the ends of its scaled x, y, z axes."""
    q, t = dq_to_rotation_translation(poses)
    rot = matrix_from_quaternion(q)
    tips = t[..., None, :] + size * np.swapaxes(rot, -1, -2)
    return np.concatenate([t[..., None, :], tips], axis=-2)


def hand_drawing(
    topology: Topology,
    axes: np.ndarray,
    values: np.ndarray,
    task_poses: np.ndarray,
    *,
    steps: int = 12,
) -> HandDrawing:
    """Sample a design along its task motion for drawing.

    Parameters
    ----------
    topology : Topology
    axes : ndarray, shape (n, 6)
        Joint axes at the reference configuration (fixed frame).
    values : ndarray, shape (n, m)
        Joint values at every task pose (column 0 is zero).
    task_poses : ndarray, shape (b, m, 8)
        The task's fingertip poses, in ``topology.fingertips`` order.
    steps : int
        Frames between consecutive poses (joint values interpolated linearly).
    """
    kin = HandKinematics(topology)
    axes = np.asarray(axes, dtype=float)
    values = np.asarray(values, dtype=float)
    task_poses = np.asarray(task_poses, dtype=float)
    m = values.shape[1]
    fractions = np.linspace(0.0, m - 1, (m - 1) * steps + 1)
    lower = np.minimum(np.floor(fractions).astype(int), m - 1)
    upper = np.minimum(lower + 1, m - 1)
    w = (fractions - lower)[:, None]
    frame_values = (1 - w) * values[:, lower].T + w * values[:, upper].T  # (F, n)

    anchors = joint_anchors(kin, axes)
    reference = task_poses[:, 0, :]
    ref_tips = dq_to_rotation_translation(reference)[1]
    targets = dq_to_rotation_translation(task_poses)[1].reshape(-1, 3)
    span = np.concatenate([anchors, ref_tips, targets, np.zeros((1, 3))], axis=0)
    scale = float(np.ptp(span, axis=0).max()) or 1.0

    last_joint = {}
    for j in range(kin.n_joints):
        last_joint[kin.joint_edge[j]] = j
    segments = []  # (joint whose link carries it, start point, end point) at reference
    for j in range(kin.n_joints):
        parent = kin.joint_parent[j]
        start = anchors[parent] if parent >= 0 else np.zeros(3)
        segments.append((parent, start, anchors[j]))
    for i, edge in enumerate(topology.fingertips):
        j = last_joint[edge]
        segments.append((j, anchors[j], ref_tips[i]))

    frames = kin.joint_displacements(axes, frame_values)  # (F, n, 8)
    n_frames = frame_values.shape[0]
    links = np.empty((n_frames, len(segments), 2, 3))
    for k, (carrier, start, end) in enumerate(segments):
        if carrier < 0:
            links[:, k, 0] = start
            links[:, k, 1] = end
        else:
            links[:, k, 0] = dq_transform_point(frames[:, carrier], start)
            links[:, k, 1] = dq_transform_point(frames[:, carrier], end)

    half = 0.08 * scale
    axis_pts = np.empty((n_frames, kin.n_joints, 2, 3))
    moved = kin.moved_axes(axes, frame_values)  # (F, n, 6)
    for j in range(kin.n_joints):
        parent = kin.joint_parent[j]
        if parent >= 0:
            centre = dq_transform_point(frames[:, parent], anchors[j])
        else:
            centre = np.broadcast_to(anchors[j], (n_frames, 3))
        s = moved[:, j, :3] / np.linalg.norm(moved[:, j, :3], axis=-1, keepdims=True)
        axis_pts[:, j, 0] = centre - half * s
        axis_pts[:, j, 1] = centre + half * s

    tip_poses = kin.fingertip_poses(axes, frame_values, reference)  # (F, b, 8)
    size = 0.06 * scale
    return HandDrawing(
        links=links,
        axes=axis_pts,
        fingertips=_frame_points(tip_poses, size),
        targets=_frame_points(np.swapaxes(task_poses, 0, 1), size),
        joint_types=kin.joint_type,
        pose_of_frame=fractions,
        scale=scale,
    )
