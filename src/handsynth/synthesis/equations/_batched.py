"""The design equations of frame fingertips at poses only, for a stack of unknown vectors.

:class:`BatchedEquations` evaluates :meth:`DesignProblem.residual` and
:meth:`DesignProblem.jacobian` for ``B`` unknown vectors at once: ``X`` of shape
``(B, n_unknowns)`` gives residuals ``(B, n_residuals)`` and Jacobians
``(B, n_residuals, n_unknowns)``, row ``i`` of each equal (to rounding) to the single
evaluation at ``X[i]``. The same formulas and index tables are used (the dual-quaternion
algebra of :mod:`handsynth.kinematics` broadcasts over leading axes), so the fixed cost of
the many small numpy operations, which dominates a single evaluation of equations this
size, is paid once for the whole stack: on the paper example (90 unknowns), stacks of 32
cost a row about an eighth of a single residual and half a single Jacobian (processor
time). A Jacobian's products ``pre_l dE_l suf_l`` along each branch are applied as one
8 x 8 matrix ``L(pre_l) R(suf_l)`` per branch position (``L(a) x = a x``,
``R(a) x = x a``), built as products of 8 x 8 matrices along the branch.

It covers what the equations of a plain :class:`DesignProblem` hold when the task has no
velocity or acceleration states (pose rows and Plücker constraints); :func:`batched_equations`
gives None for any other problem (point fingertips, axis structures, joint ranges, wrapped
problems, velocity states).
"""

from __future__ import annotations

import numpy as np

from handsynth.kinematics import dq_multiply, joint_twists, pure_dq
from handsynth.synthesis.equations._equations import DesignProblem

__all__ = ["BatchedEquations", "batched_equations"]


def _product_tables() -> tuple[np.ndarray, np.ndarray]:
    """Tables (8, 64) of the transposed left and right product matrices: for dual
    quaternions ``a`` (..., 8), ``(a @ table).reshape(..., 8, 8)`` is ``L(a)^T`` (left)
    or ``R(a)^T`` (right), where ``L(a) x = a x`` and ``R(a) x = x a``."""
    basis = np.eye(8)
    products = dq_multiply(basis[:, None, :], basis[None, :, :])  # [j, k] = e_j e_k
    left_t = products.reshape(8, 64)  # L(a)^T [j, i] = sum_k a_k (e_k e_j)_i
    right_t = products.transpose(1, 0, 2).reshape(8, 64)  # R(a)^T [j, i] = sum_k a_k (e_j e_k)_i
    return left_t, right_t


_LEFT_T, _RIGHT_T = _product_tables()


def _transposed(q: np.ndarray, table: np.ndarray) -> np.ndarray:
    """``L(q)^T`` or ``R(q)^T`` (..., 8, 8) of dual quaternions ``q`` (..., 8)."""
    return (q @ table).reshape(*q.shape[:-1], 8, 8)


def _position_products(exps: np.ndarray) -> np.ndarray:
    """``P_l^T = (L(pre_l) R(suf_l))^T`` (..., L, 8, 8) along branches of exponentials
    ``E_l`` (..., L, 8), ``pre_l = E_0 ... E_{l-1}`` and ``suf_l = E_{l+1} ... E_{L-1}``.

    As products of 8 x 8 matrices: ``L(pre_l)^T = L(E_{l-1})^T L(pre_{l-1})^T`` and
    ``R(suf_l)^T = R(E_{l+1})^T R(suf_{l+1})^T`` (``R(ab) = R(b) R(a)``).
    """
    left = _transposed(exps, _LEFT_T)
    right = _transposed(exps, _RIGHT_T)
    n = exps.shape[-2]
    pre = np.empty_like(left)
    suf = np.empty_like(right)
    pre[..., 0, :, :] = np.eye(8)
    suf[..., n - 1, :, :] = np.eye(8)
    for pos in range(1, n):
        pre[..., pos, :, :] = left[..., pos - 1, :, :] @ pre[..., pos - 1, :, :]
        back = n - 1 - pos
        suf[..., back, :, :] = right[..., back + 1, :, :] @ suf[..., back + 1, :, :]
    return suf @ pre


def batched_equations(problem: object) -> BatchedEquations | None:
    """The stacked evaluation of ``problem``'s equations, or None where it has none.

    Only a plain :class:`DesignProblem` (exactly that class) whose task has poses only
    (no velocity or acceleration states) and at least two poses has one.
    """
    if type(problem) is not DesignProblem:
        return None
    if problem.n_velocity_states or problem.n_acceleration_states or problem.n_poses < 2:
        return None
    return BatchedEquations(problem)


class BatchedEquations:
    """Residuals and Jacobians of one :class:`DesignProblem` (poses only) for stacks of
    unknown vectors (module docstring).

    Parameters
    ----------
    problem : DesignProblem
        A task with at least two poses and no velocity states (:func:`batched_equations`
        checks).
    """

    def __init__(self, problem: DesignProblem) -> None:
        self.problem = problem
        self.n_unknowns = int(problem.n_unknowns)
        self.n_residuals = int(problem.n_residuals)
        p = problem
        base = p._n_task_rows
        self._n_task = int(base)
        self._con_r0 = p._con_rows_r[:, 0] - base
        self._con_r1 = p._con_rows_r[:, 1] - base
        self._con_p = p._con_rows_p - base
        self._axis_to_pure = p._branch_axis_to_pure()  # (b, L, 6, 8)

    def _unpack(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Axes (B, n, 6), twists (B, 1, n, 6) and values at poses 2..m (B, m-1, n)."""
        p = self.problem
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.n_unknowns:
            raise ValueError(f"X has shape {X.shape}, expected (B, {self.n_unknowns})")
        ext = np.concatenate([X, np.zeros((X.shape[0], 1))], axis=1)
        axes = ext[:, p._axis_cols]
        twists = joint_twists(axes, p._prismatic)[:, None]
        values = ext[:, p._value_cols].transpose(0, 2, 1)[:, 1:]
        return axes, twists, values

    def residual(self, X: np.ndarray) -> np.ndarray:
        """Residuals (B, n_residuals) of the unknown vectors ``X`` (B, n_unknowns)."""
        p = self.problem
        axes, twists, values = self._unpack(X)
        exps = p._branch_exponentials(twists, values)  # (B, K, b, L, 8)
        disp = exps[..., 0, :]
        for pos in range(1, exps.shape[-2]):
            disp = dq_multiply(disp, exps[..., pos, :])
        target = p._targets
        sigma = np.where(np.sum(disp[..., :4] * target[..., :4], axis=-1) < 0, -1.0, 1.0)
        res = (disp - sigma[..., None] * target) * p._w8  # (B, K, b, 8)
        out = np.empty((axes.shape[0], self.n_residuals))
        out[:, : self._n_task] = res.transpose(0, 2, 1, 3).reshape(axes.shape[0], -1)
        out[:, self._n_task :] = self._constraints(axes)
        return out

    def _constraints(self, axes: np.ndarray) -> np.ndarray:
        p = self.problem
        out = np.empty((axes.shape[0], self.n_residuals - self._n_task))
        s = axes[..., :3]
        norm = np.sum(s * s, axis=-1) - 1.0
        dot = np.sum(s * axes[..., 3:], axis=-1) / p.length_scale
        out[:, self._con_r0] = norm[:, p._rj]
        out[:, self._con_r1] = dot[:, p._rj]
        out[:, self._con_p] = norm[:, p._pj]
        return out

    def _exponential_derivatives(self, twists: np.ndarray, values: np.ndarray) -> np.ndarray:
        """(B, K, b, L, 7, 8) derivatives of the branch exponentials by the joint's value and
        its 6 axis components (zero at pads), as ``DesignProblem._branch_derivatives``."""
        p = self.problem
        gather = p.kinematics._branch_gather
        prismatic = p._prismatic
        half = 0.5 * values  # (B, K, n)
        sin, cos = np.sin(half), np.cos(half)
        factor = np.where(prismatic, half, sin)
        d_value = np.where(prismatic, 0.5, 0.5 * cos)[..., None] * pure_dq(twists)
        d_value[..., 0] = np.where(prismatic, 0.0, -0.5 * sin)
        d_value = gather(d_value, np.zeros(8))  # (B, K, b, L, 8)
        factor = gather(factor[..., None], np.zeros(1))  # (B, K, b, L, 1)
        out = np.empty((*d_value.shape[:-1], 7, 8))
        out[..., 0, :] = d_value
        out[..., 1:, :] = factor[..., None] * self._axis_to_pure
        return out

    def jacobian(self, X: np.ndarray) -> np.ndarray:
        """Jacobians (B, n_residuals, n_unknowns) at the unknown vectors ``X``."""
        p = self.problem
        axes, twists, values = self._unpack(X)
        batch = axes.shape[0]
        exps = p._branch_exponentials(twists, values)  # (B, K, b, L, 8)
        # d(pre E suf) = pre dE suf = P dE with P = L(pre) R(suf): one 8 x 8 matrix per
        # branch position, applied to the 7 derivatives of E (value, then axis)
        product_t = _position_products(exps)  # P^T
        d_exps = self._exponential_derivatives(twists, values)
        d_disp = d_exps @ product_t  # (B, K, b, L, 7, 8)
        jac = np.zeros((batch, self.n_residuals * p._width))
        jac[:, p._pose_flat] = (d_disp * p._w8).reshape(batch, -1)
        ell = p.length_scale
        rj, pj = p._rj, p._pj
        con_r = np.zeros((batch, len(rj), 2, 6))
        con_r[:, :, 0, :3] = 2.0 * axes[:, rj, :3]
        con_r[:, :, 1, :3] = axes[:, rj, 3:] / ell
        con_r[:, :, 1, 3:] = axes[:, rj, :3] / ell
        jac[:, p._con_flat_r] = con_r.reshape(batch, -1)
        jac[:, p._con_flat_p] = (2.0 * axes[:, pj, :3]).reshape(batch, -1)
        return jac.reshape(batch, self.n_residuals, p._width)[:, :, :-1]
