"""Why the structured 2R-wrist task above its own m is not solved: three measurements.

A ``2-(4,4)`` hand with a 2R wrist (intersecting, perpendicular axes) and two
abduction-flexion fingers reaches a general task up to ``m = 9``; a task of ``m = 10``
made by such a hand (``random_task(..., structure=...)``) is consistent but
overdetermined. For one such task this script prints

1. **the whole system**: starts of the multistart on the whole structured problem that
   converge (and the best residual);
2. **the palm fit**: the palm's motion from the abduction-flexion fingers alone. Each
   finger sees only its abduction line ``u`` and flexion direction ``v``: per pose
   ``(R_W u) . (Q_k v) = 0`` and ``(Q_k v) . (p_k - W_k o) = v . (p_1 - o)`` (``W_k`` the
   wrist's displacement, ``(Q_k, p_k)`` the fingertip's rotation relative to pose 1 and
   position, ``o`` a point of ``u``): 34 parameters (48 unknowns less the lines' and the
   structure's conditions) and 36 equations at ``m = 10``. It
   prints the fit's residual at the true hand, the check of the second stage (every
   finger rebuilt from the true palm alone: abduction and flexion sum from the rotations,
   three flexion axes placed in the flexion plane, the first on ``u``, their angles by
   planar inverse kinematics, then verified through the forward kinematics and the
   structure), and how many random starts of the fit converge (no projection of the
   iterates; with it none converged even from the true hand moved by 0.1), and the same
   with every position eliminated by linear least squares (36 unknowns, 27 parameters:
   the directions and the wrist values);
3. **a pose subset**: ``m_sub`` (the largest ``m`` at which the structured Jacobian at a
   random structured hand has full rank), designs solved on the first ``m_sub`` poses by
   the multistart, and the best inverse-kinematics residual of each at the other poses
   (from every subset pose's values and 20 random ones): whether a subset design
   extends.

Usage: ``python benchmarks/diagnose_wrist.py [--poses M] [--seed S] [--starts N]
[--palm-starts N] [--subset-starts N]``
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, replace

import numpy as np

from _common import machine
from handsynth.kinematics import (
    HandKinematics,
    cross,
    dq_conjugate,
    dq_identity,
    dq_multiply,
    dq_revolute,
    dq_sign_align,
    dq_to_rotation_translation,
    matrix_from_quaternion,
    normalize_line,
    plucker_line,
    quaternion_from_axis_angle,
    wrap_angle,
)
from handsynth.synthesis import (
    AxisStructure,
    DesignVariables,
    design_problem,
    random_task,
    solve,
    verify,
)
from handsynth.synthesis.solvers._lm import LMOptions, levenberg_marquardt, single_threaded_blas
from handsynth.synthesis.solvers._multistart import MULTISTART_OPTIONS, multistart_attempt
from handsynth.task import ResolvedStructure
from handsynth.topology import Topology, parse_topology

WRIST = AxisStructure(
    intersecting=(("edge1_joint1", "edge1_joint2"),),
    perpendicular=(("edge1_joint1", "edge1_joint2"),),
    finger=((2, "abduction-flexion"), (3, "abduction-flexion")),
)
WRIST_ONLY = AxisStructure(
    intersecting=(("edge1_joint1", "edge1_joint2"),),
    perpendicular=(("edge1_joint1", "edge1_joint2"),),
)
PALM_OPTIONS = replace(
    MULTISTART_OPTIONS, tolerance=1e-12, max_iterations=400, geodesic_acceleration=False
)
IK_OPTIONS = LMOptions(tolerance=1e-13, max_iterations=80, stall_window=20, initial_damping=1e-3)
ABDUCTION = (2, 6)  # joints of the two fingers' abduction axes
FLEXION = (3, 7)  # their first flexion axes

_STEP = 1e-7


@dataclass(frozen=True)
class PalmMotion:
    """The palm's displacement at every pose: ``x -> rotations[k] @ x + translations[k]``."""

    rotations: np.ndarray  # (m, 3, 3)
    translations: np.ndarray  # (m, 3)


def _rodrigues(s: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Rotation matrices (k, 3, 3) by ``theta`` (k,) about the direction ``s`` (3,)."""
    theta = np.asarray(theta, dtype=float)
    axis = np.broadcast_to(s, (*theta.shape, 3))
    return matrix_from_quaternion(quaternion_from_axis_angle(axis, theta))


def palm_motion(axes: np.ndarray, values: np.ndarray) -> PalmMotion:
    """The wrist's displacement at every pose, from its joints' axes (n, 6) at the
    reference pose and values (n, m): the product of exponentials, root side first."""
    d = dq_identity((values.shape[1],))
    for line, theta in zip(axes, values, strict=True):
        d = dq_multiply(d, dq_revolute(normalize_line(line)[None], theta))
    q, t = dq_to_rotation_translation(d)
    return PalmMotion(matrix_from_quaternion(q), t)


class PalmFit:
    """The palm-fit equations (module docstring) of a wrist and its abduction-flexion
    fingers.

    Parameters
    ----------
    poses : ndarray (b, m, 8)
        The fingertip poses (dual quaternions) of the fingers taken, in their order.
    wrist_structure : ResolvedStructure
        The wrist's own structure (joints in the wrist's order).
    length_scale : float
        Lengths in the residual are divided by it (as in the design equations).
    """

    def __init__(
        self, poses: np.ndarray, wrist_structure: ResolvedStructure, length_scale: float
    ) -> None:
        poses = np.asarray(poses, dtype=float)
        self.n_fingers, self.n_poses = poses.shape[0], poses.shape[1]
        self.n_wrist = wrist_structure.n_joints
        self.wrist_structure = wrist_structure
        self.length_scale = float(length_scale)
        q, t = dq_to_rotation_translation(poses)
        rot = matrix_from_quaternion(q)  # (b, m, 3, 3)
        self.relative = np.einsum("bkij,blj->bkil", rot, rot[:, 0])  # Q_k = R_k R_1^T
        self.positions = t  # (b, m, 3)
        nw, nf, m = self.n_wrist, self.n_fingers, self.n_poses
        self.n_unknowns = 6 * nw + 9 * nf + nw * (m - 1)
        self.n_residuals = 2 * nf * (m - 1) + 2 * nw + 4 * nf + wrist_structure.n_rows

    # -- layout ------------------------------------------------------------------------
    def split(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``z`` -> wrist axes (nw, 6), ``u`` lines (nf, 6), ``v`` directions (nf, 3),
        wrist values (nw, m) (pose 1 zero)."""
        nw, nf, m = self.n_wrist, self.n_fingers, self.n_poses
        axes = z[: 6 * nw].reshape(nw, 6)
        fingers = z[6 * nw : 6 * nw + 9 * nf].reshape(nf, 9)
        values = np.zeros((nw, m))
        values[:, 1:] = z[6 * nw + 9 * nf :].reshape(nw, m - 1)
        return axes, fingers[:, :6], fingers[:, 6:], values

    def join(
        self, axes: np.ndarray, u: np.ndarray, v: np.ndarray, values: np.ndarray
    ) -> np.ndarray:
        """The inverse of :meth:`split`."""
        fingers = np.concatenate([u, v], axis=1)
        return np.concatenate([axes.ravel(), fingers.ravel(), values[:, 1:].ravel()])

    # -- equations ---------------------------------------------------------------------
    def pose_rows(
        self,
        axes: np.ndarray,
        u: np.ndarray,
        v: np.ndarray,
        values: np.ndarray,
        poses: np.ndarray,
    ) -> np.ndarray:
        """The two conditions of every finger (M, 2 nf) for wrist values (nw, M) at the
        task poses ``poses`` (M,) (0-based)."""
        motion = palm_motion(axes, values)
        rw, tw = motion.rotations, motion.translations  # (M, 3, 3), (M, 3)
        us = u[:, :3]
        o = cross(us, u[:, 3:])  # (nf, 3): a point of each u (exact for unit us)
        qv = np.einsum("bkij,bj->bki", self.relative[:, poses], v)  # (nf, M, 3)
        ru = np.einsum("kij,bj->bki", rw, us)
        rot_rows = np.sum(ru * qv, axis=-1)
        wo = np.einsum("kij,bj->bki", rw, o) + tw[None]
        height = np.sum(v * (self.positions[:, 0] - o), axis=-1)
        pos_rows = np.sum(qv * (self.positions[:, poses] - wo), axis=-1) - height[:, None]
        return np.concatenate([rot_rows, pos_rows / self.length_scale]).T

    def residual(self, z: np.ndarray) -> np.ndarray:
        """The two conditions per finger and pose 2..m, then the lines' Plücker
        conditions, ``|v| = 1``, ``u . v = 0`` and the wrist's structure rows."""
        ell = self.length_scale
        axes, u, v, values = self.split(z)
        rows = self.pose_rows(axes, u, v, values[:, 1:], np.arange(1, self.n_poses))
        s, us = axes[:, :3], u[:, :3]
        return np.concatenate(
            [
                rows.T.ravel(),
                np.sum(s * s, axis=-1) - 1.0,
                np.sum(s * axes[:, 3:], axis=-1) / ell,
                np.sum(us * us, axis=-1) - 1.0,
                np.sum(us * u[:, 3:], axis=-1) / ell,
                np.sum(v * v, axis=-1) - 1.0,
                np.sum(us * v, axis=-1),
                self.wrist_structure.residual(axes, ell),
            ]
        )

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        """Forward differences of :meth:`residual`."""
        z = np.asarray(z, dtype=float)
        r0 = self.residual(z)
        out = np.empty((r0.shape[0], z.shape[0]))
        for i in range(z.shape[0]):
            step = _STEP * max(1.0, abs(float(z[i])))
            zi = z.copy()
            zi[i] += step
            out[:, i] = (self.residual(zi) - r0) / step
        return out

    def project(self, z: np.ndarray) -> np.ndarray:
        """Unit directions, lines on the Plücker quadric, ``v`` at right angles to ``u``."""
        axes, u, v, values = self.split(np.asarray(z, dtype=float))
        axes = _on_quadric(axes)
        u = _on_quadric(u)
        v = v - np.sum(v * u[:, :3], axis=-1, keepdims=True) * u[:, :3]
        v = v / np.linalg.norm(v, axis=-1, keepdims=True)
        values = (values + np.pi) % (2.0 * np.pi) - np.pi
        return self.join(axes, u, v, values)


def _on_quadric(lines: np.ndarray) -> np.ndarray:
    s = lines[:, :3] / np.linalg.norm(lines[:, :3], axis=-1, keepdims=True)
    point = cross(lines[:, :3], lines[:, 3:]) / np.sum(lines[:, :3] ** 2, axis=-1)[:, None]
    return np.concatenate([s, cross(point, s)], axis=1)


def finger_angles(
    relative: np.ndarray, rotations: np.ndarray, u: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The abduction angle ``c`` and the flexion sum ``d`` (each (m,)) of a finger with
    palm-frame rotations ``X_k = R_W^T Q_k = Rot(u, c) Rot(v, d)``."""
    x = np.einsum("kji,kjl->kil", rotations, relative)  # R_W^T Q
    xv = x @ v
    c = np.arctan2(cross(v, xv) @ u, xv @ v)
    w = cross(u, v)
    back = _rodrigues(u, -c) @ x  # Rot(v, d)
    bw = back @ w
    d = np.arctan2(cross(w, bw) @ v, bw @ w)
    return c, d


def _abduction_flexion_finger(
    u: np.ndarray,
    v: np.ndarray,
    relative: np.ndarray,
    positions: np.ndarray,
    rot_w: np.ndarray,
    trans_w: np.ndarray,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Axes (4, 6) and values (4, m) of an abduction-flexion finger whose palm-frame
    motion the palm fit fixed (module docstring, stage 2)."""
    su = u[:3] / np.linalg.norm(u[:3])
    o = cross(su, u[3:] / np.linalg.norm(u[:3]))
    v = v - (v @ su) * su
    v = v / np.linalg.norm(v)
    c, d = finger_angles(relative, rot_w, su, v)
    # the fingertip's point of pose 1 carried to each pose in the palm's frame, the
    # abduction undone: a planar path about lines along v
    moved = np.einsum("kji,kj->ki", rot_w, positions - trans_w)  # W_k^-1 p_k
    rot_back = _rodrigues(su, -c)
    flat = np.einsum("kij,kj->ki", rot_back, moved - o) + o  # H_k(p1)
    e1 = su
    e2 = cross(v, e1)

    def plane(x: np.ndarray) -> np.ndarray:
        return np.stack([(x - o) @ e1, (x - o) @ e2], axis=-1)

    def space(y: np.ndarray) -> np.ndarray:
        return o + y[..., 0, None] * e1 + y[..., 1, None] * e2

    tips = plane(flat)  # (m, 2)
    centre = tips.mean(axis=0)
    spread = float(np.max(np.linalg.norm(tips - centre, axis=-1))) + 1e-3
    k1 = np.array([centre[0] + spread * rng.normal(scale=0.25), 0.0])  # on the u line
    lam = rng.uniform(0.55, 0.9)
    k3_home = k1 + lam * (tips[0] - k1)
    # the planar motion of pose k maps k3_home to: rotation by d about the path's points
    rot2 = np.stack([np.cos(d), -np.sin(d), np.sin(d), np.cos(d)], -1).reshape(-1, 2, 2)
    k3_path = tips + np.einsum("kij,j->ki", rot2, k3_home - tips[0])
    reach = np.linalg.norm(k3_path - k1, axis=-1)
    half = 0.5 * float(np.linalg.norm(k3_home - k1))
    length = max(0.5 * float(reach.max()) * rng.uniform(1.05, 1.4), half * 1.0001)
    normal = np.array([-(k3_home - k1)[1], (k3_home - k1)[0]]) / max(2.0 * half, 1e-12)
    side = 1.0 if rng.random() < 0.5 else -1.0
    k2 = 0.5 * (k1 + k3_home) + side * np.sqrt(max(length**2 - half**2, 0.0)) * normal
    t1, t2 = _planar_two_joint(k1, k2, k3_home, k3_path)
    t3 = wrap_angle(d - t1 - t2)
    axes = np.stack(
        [
            np.concatenate([su, u[3:] / np.linalg.norm(u[:3])]),
            plucker_line(v, space(k1)),
            plucker_line(v, space(k2)),
            plucker_line(v, space(k3_home)),
        ]
    )
    values = np.stack([wrap_angle(c), t1, t2, t3])
    values[:, 0] = 0.0
    return axes, values


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed angles (k,) from 2D vectors a to b."""
    return np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], np.sum(a * b, axis=-1))


def _planar_two_joint(
    k1: np.ndarray, k2: np.ndarray, home: np.ndarray, targets: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Angles of the joints at ``k1`` and ``k2`` carrying ``home`` to each target (the
    elbow of pose 1 kept; targets out of reach clipped)."""
    a, b = k2 - k1, home - k2
    l1, l2 = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    alpha = float(_angle(a, b))
    reach2 = np.sum((targets - k1) ** 2, axis=-1)
    kappa = np.clip((reach2 - l1**2 - l2**2) / (2.0 * l1 * l2), -1.0, 1.0)
    sign = 1.0 if alpha >= 0 else -1.0
    t2 = wrap_angle(sign * np.arccos(kappa) - alpha)
    rot = np.stack([np.cos(t2), -np.sin(t2), np.sin(t2), np.cos(t2)], -1).reshape(-1, 2, 2)
    carried = k2 + np.einsum("kij,j->ki", rot, b)
    t1 = _angle(carried - k1, targets - k1)
    t1[0], t2[0] = 0.0, 0.0
    return wrap_angle(t1), t2


# -- the three measurements -------------------------------------------------------------------
def whole_system(problem, starts: int) -> str:
    t = time.monotonic()
    result = solve(problem, method="multistart", n_solutions=1, time_limit=3600, max_starts=starts)
    found = len(result.solutions)
    return (
        f"whole system: {found} of {result.n_starts} multistart starts solved it "
        f"(best residual {result.best_residual:.3g}), {time.monotonic() - t:.1f} s"
    )


def palm_fit(topology, task, truth, problem, starts: int) -> list[str]:
    lines = []
    fit = PalmFit(np.asarray(task.poses), _wrist_structure(), problem.length_scale)
    z = fit.join(
        truth.axes[[0, 1]],
        truth.axes[list(ABDUCTION)],
        truth.axes[list(FLEXION), :3],
        truth.values[[0, 1]],
    )
    lines.append(
        f"palm fit: {fit.n_unknowns} unknowns, {fit.n_residuals} rows; "
        f"largest residual at the true hand {np.max(np.abs(fit.residual(z))):.2g}"
    )
    motion = palm_motion(truth.axes[[0, 1]], truth.values[[0, 1]])
    axes, values = truth.axes.copy(), truth.values.copy()
    rng = np.random.default_rng(0)
    for k, first in enumerate(ABDUCTION):
        joints = list(range(first, first + 4))
        axes[joints], values[joints] = _abduction_flexion_finger(
            truth.axes[first],
            truth.axes[first + 1, :3],
            fit.relative[k],
            fit.positions[k],
            motion.rotations,
            motion.translations,
            rng,
        )
    rebuilt = DesignVariables(axes, values)
    moved = float(np.max(np.abs(rebuilt.axes - truth.axes)))
    lines.append(
        f"fingers rebuilt from the true palm: verified residual "
        f"{verify(topology, task, rebuilt):.2g}, structure violation "
        f"{problem.structure_violation(rebuilt):.2g} (axes moved by up to {moved:.2g}: "
        "another member of the family)"
    )
    t = time.monotonic()
    converged, residuals = 0, []
    for k in range(starts):
        start = problem.unpack(problem.random_start(np.random.default_rng(k)))
        z0 = fit.join(
            start.axes[[0, 1]],
            start.axes[list(ABDUCTION)],
            start.axes[list(FLEXION), :3],
            start.values[[0, 1]],
        )
        result = levenberg_marquardt(fit.residual, fit.jacobian, z0, options=PALM_OPTIONS)
        final = float(np.max(np.abs(fit.residual(fit.project(result.x)))))
        converged += final < 1e-10
        residuals.append(final)
    lines.append(
        f"palm fit from random starts: {converged} of {starts} converged (median residual "
        f"{np.median(residuals):.3g}), {time.monotonic() - t:.1f} s"
    )
    return lines


def palm_fit_linear_positions(topology, task, truth, problem, starts: int) -> list[str]:
    """The palm fit with every position eliminated: given the directions and the wrist
    values, the conditions on positions are linear in the wrist axes' points and the
    knuckle points (with the wrist's intersection as one more row), solved by least
    squares inside the residual; 36 unknowns (27 parameters) at ``m = 10``."""
    fit = PalmFit(np.asarray(task.poses), _wrist_structure(), problem.length_scale)
    m, nf, ell = task.n_poses, len(ABDUCTION), problem.length_scale
    relative, positions = fit.relative[:, 1:], fit.positions

    def split(y):
        w = y[:6].reshape(2, 3)
        u = y[6 : 6 + 3 * nf].reshape(nf, 3)
        v = y[6 + 3 * nf : 6 + 6 * nf].reshape(nf, 3)
        return w, u, v, y[6 + 6 * nf :].reshape(2, m - 1)

    def residual(y):
        w, u, v, values = split(y)
        r1 = _rodrigues(w[0] / np.linalg.norm(w[0]), values[0])
        r2 = _rodrigues(w[1] / np.linalg.norm(w[1]), values[1])
        rot = r1 @ r2
        n = np.einsum("bkij,bj->bki", relative, v)
        rot_rows = np.sum(np.einsum("kij,bj->bki", rot, u) * n, -1).ravel()
        eye = np.eye(3)
        rows, rhs = [], []
        for k in range(nf):
            knuckle = np.zeros((m - 1, 3 * nf))
            knuckle[:, 3 * k : 3 * k + 3] = v[k] - np.einsum("kji,kj->ki", rot, n[k])
            first = -np.einsum("ki,kij->kj", n[k], eye - r1)
            second = -np.einsum("ki,kij->kj", n[k], r1 @ (eye - r2))
            rows.append(np.concatenate([knuckle, first, second], axis=1))
            rhs.append(v[k] @ positions[k, 0] - np.sum(n[k] * positions[k, 1:], -1))
        meet = cross(w[0], w[1])
        a = np.concatenate(
            [np.concatenate(rows) / ell, np.concatenate([0 * u.ravel(), -meet, meet])[None]]
        )
        b = np.concatenate([np.concatenate(rhs) / ell, [0.0]])
        point = np.linalg.lstsq(a, b, rcond=1e-12)[0]
        constraints = [np.sum(w * w, -1) - 1, [w[0] @ w[1]], np.sum(u * u, -1) - 1]
        constraints += [np.sum(v * v, -1) - 1, np.sum(u * v, -1)]
        return np.concatenate([rot_rows, a @ point - b, *constraints])

    def jacobian(y):
        r0 = residual(y)
        out = np.empty((r0.size, y.size))
        for i in range(y.size):
            yi = y.copy()
            yi[i] += _STEP
            out[:, i] = (residual(yi) - r0) / _STEP
        return out

    def unknowns(design):
        a = design.axes
        parts = [a[0, :3], a[1, :3], a[list(ABDUCTION), :3].ravel(), a[list(FLEXION), :3].ravel()]
        return np.concatenate([*parts, design.values[[0, 1], 1:].ravel()])

    at_truth = float(np.max(np.abs(residual(unknowns(truth)))))
    t = time.monotonic()
    converged, residuals = 0, []
    for k in range(starts):
        start = problem.unpack(problem.random_start(np.random.default_rng(k)))
        result = levenberg_marquardt(residual, jacobian, unknowns(start), options=PALM_OPTIONS)
        converged += result.converged
        residuals.append(result.max_residual)
    return [
        f"palm fit, positions by least squares: {len(unknowns(truth))} unknowns; residual at "
        f"the true hand {at_truth:.2g}; {converged} of {starts} random starts converged "
        f"(residuals reached {', '.join(f'{r:.1g}' for r in sorted(residuals))}), "
        f"{time.monotonic() - t:.1f} s"
    ]


def _wrist_structure() -> ResolvedStructure:
    return ResolvedStructure(WRIST_ONLY, HandKinematics(Topology((0,), ("RR",))))


def subset_size(topology, task) -> int:
    rng = np.random.default_rng(0)
    for m in range(task.n_poses, 1, -1):
        sub = design_problem(topology, _poses_task(task, np.arange(m)))
        design = sub.unpack(sub.project(sub.random_start(rng)))
        moved = sub.kinematics.displacements(design.axes, design.values.T)
        own = replace(
            sub.task, poses=dq_multiply(np.swapaxes(moved, 0, 1), np.asarray(sub.task.poses)[:, :1])
        )
        mine = design_problem(topology, own)
        s = np.linalg.svd(mine.jacobian(mine.pack(design)), compute_uv=False)
        rank = int(np.sum(s > 1e-9 * s[0]))
        c = mine.counts
        if rank >= c.independent_task_equations + c.constraint_equations:
            return m
    return 1


def _poses_task(task, poses: np.ndarray):
    directions = None if task.directions is None else np.asarray(task.directions)[:, poses]
    return replace(task, poses=np.asarray(task.poses)[:, poses], directions=directions)


def pose_subset(topology, task, problem, starts: int) -> list[str]:
    m_sub = subset_size(topology, task)
    lines = [f"pose subset: the structure reaches a general task up to m = {m_sub}"]
    if m_sub >= task.n_poses:
        return lines
    subset = np.arange(m_sub)
    sub = design_problem(topology, _poses_task(task, subset))
    kin = problem.kinematics
    poses = np.asarray(task.poses)
    t = time.monotonic()
    found, extended, best = 0, 0, []
    for k in range(starts):
        attempt = multistart_attempt(sub, np.random.default_rng(k), None)
        if not attempt.candidates:
            continue
        found += 1
        design = sub.unpack(sub.project(attempt.candidates[0]))
        worst = 0.0
        for pose in range(m_sub, task.n_poses):
            target = dq_multiply(poses[:, pose], dq_conjugate(poses[:, 0]))
            worst = max(worst, _best_ik(kin, design, target))
        extended += worst < 1e-9
        best.append(worst)
    lines.append(
        f"pose subset: {found} of {starts} starts solved the first {m_sub} poses, "
        f"{extended} of them reach the other poses (inverse kinematics residuals "
        f"{', '.join(f'{b:.2g}' for b in best)}), {time.monotonic() - t:.1f} s"
    )
    return lines


def _best_ik(kin, design: DesignVariables, target: np.ndarray) -> float:
    def residual(q: np.ndarray) -> np.ndarray:
        return (dq_sign_align(kin.displacements(design.axes, q), target) - target).ravel()

    def jacobian(q: np.ndarray) -> np.ndarray:
        r0 = residual(q)
        out = np.empty((r0.size, q.size))
        for i in range(q.size):
            qi = q.copy()
            qi[i] += _STEP
            out[:, i] = (residual(qi) - r0) / _STEP
        return out

    rng = np.random.default_rng(1)
    starts = [design.values[:, k] for k in range(design.values.shape[1])]
    starts += [rng.uniform(-np.pi, np.pi, design.values.shape[0]) for _ in range(20)]
    best = float("inf")
    for q0 in starts:
        result = levenberg_marquardt(residual, jacobian, q0, options=IK_OPTIONS)
        best = min(best, result.max_residual)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--starts", type=int, default=60)
    parser.add_argument("--palm-starts", type=int, default=30)
    parser.add_argument("--subset-starts", type=int, default=20)
    parser.add_argument("--skip-whole", action="store_true", help="skip measurement 1")
    args = parser.parse_args()
    topology = parse_topology("2-(4,4)")
    task, truth = random_task(topology, args.poses, seed=args.seed, structure=WRIST)
    problem = design_problem(topology, task)
    print(machine())
    print(
        f"2-(4,4), 2R wrist (intersecting, perpendicular), abduction-flexion fingers; "
        f"random_task seed {args.seed}, m = {args.poses}"
    )
    with single_threaded_blas():
        if not args.skip_whole:
            print(whole_system(problem, args.starts), flush=True)
        for line in palm_fit(topology, task, truth, problem, args.palm_starts):
            print(line, flush=True)
        for line in palm_fit_linear_positions(topology, task, truth, problem, args.palm_starts):
            print(line, flush=True)
        for line in pose_subset(topology, task, problem, args.subset_starts):
            print(line, flush=True)


if __name__ == "__main__":
    main()
