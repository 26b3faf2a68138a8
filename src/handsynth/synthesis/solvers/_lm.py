"""A dense Levenberg-Marquardt solver for square or overdetermined nonlinear systems.

It solves ``residual(x) = 0`` in the least-squares sense, ``x`` of shape ``(n,)``,
``residual(x)`` of shape ``(r,)`` and ``jacobian(x)`` of shape ``(r, n)``. It is written
for the design equations of dimensional synthesis (about 100 unknowns, a dense Jacobian
from an analytic block computation), where one evaluation costs far more than the
``n x n`` linear solve, so every step is chosen to save evaluations:

- damping on Marquardt's scale (the running maximum of the column norms of ``J``) with
  Nielsen's update of the damping parameter (Madsen, Nielsen and Tingleff, *Methods for
  non-linear least squares problems*, 2004), so a good step lowers the damping
  smoothly and a bad one raises it fast;
- an optional projection (for example joint axes back onto the Plücker quadric) applied
  to every accepted iterate;
- early abandonment: a start that has not lowered its cost by a given factor within a
  window of iterations is stopped, since a random start that stalls at a nonzero
  residual almost never recovers and a fresh start is cheaper;
- optional geodesic acceleration (Transtrum and Sethna, *Improvements to the
  Levenberg-Marquardt algorithm for nonlinear least-squares minimization*, 2012): the
  second directional derivative of the residual along the step, from one extra residual
  evaluation, gives a second-order correction that follows a curved valley instead of
  crawling along it; it reuses the Cholesky factor of the damped normal equations;
- a deadline (``time.monotonic()`` value) checked between iterations.

The caller gets the best iterate seen, its residual, and why the solver stopped.

Matrices this small (``n`` about 100) are slower on several BLAS threads than on one,
and far slower when the cores are shared with other processes (a 150 x 150 solve took
14 ms on two busy threads against 0.4 ms on one). :func:`single_threaded_blas` caps the
BLAS thread pool for the duration of a solve and restores it afterwards.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from threadpoolctl import threadpool_limits

Vector = np.ndarray
ResidualFunction = Callable[[Vector], Vector]
JacobianFunction = Callable[[Vector], np.ndarray]


@dataclass(frozen=True)
class LMOptions:
    """Settings of :func:`levenberg_marquardt`.

    Parameters
    ----------
    tolerance : float
        Stop as converged once the largest absolute residual is below this.
    max_iterations : int
        Most Jacobian evaluations (accepted steps plus rejected ones count alike).
    stall_window, stall_factor : int, float
        Stop as stalled when the cost (half the squared residual norm) has not dropped
        below ``stall_factor`` times its value ``stall_window`` iterations earlier while
        still above ``stall_floor``.
    stall_floor : float
        Below this cost a slow start is never abandoned (it is in the basin of a root).
    initial_damping : float
        Damping parameter relative to the largest diagonal entry of ``J^T J``.
    min_decrease : float
        Smallest factor by which a good step lowers the damping (Nielsen's rule uses
        1/3; a smaller value reaches the Gauss-Newton regime in fewer steps).
    marquardt_scaling : bool
        Damp each unknown by the running maximum of its squared column norm (Moré's
        scaling) instead of uniformly (Levenberg's).
    geodesic_acceleration : bool
        Add the geodesic acceleration ``a = -M^-1 J^T r''/2`` to every step ``v``, with
        ``r''`` the second directional derivative of the residual along ``v`` by finite
        differences, when ``|a| <= geodesic_ratio |v|``.
    geodesic_ratio : float
        Largest ``|a| / |v|`` for which the acceleration is used.
    geodesic_step : float
        Finite-difference step, as a fraction of ``v``, for ``r''``.
    """

    tolerance: float = 1e-12
    max_iterations: int = 200
    stall_window: int = 12
    stall_factor: float = 0.5
    stall_floor: float = 1e-8
    initial_damping: float = 1e-3
    min_decrease: float = 1.0 / 3.0
    marquardt_scaling: bool = True
    geodesic_acceleration: bool = False
    geodesic_ratio: float = 0.75
    geodesic_step: float = 0.1


@dataclass(frozen=True)
class LMResult:
    """Outcome of one Levenberg-Marquardt run.

    Attributes
    ----------
    x : ndarray, shape (n,)
        Best iterate found (projected when a projection was given).
    max_residual : float
        Largest absolute residual at ``x``.
    cost : float
        Half the squared residual norm at ``x``.
    n_iterations : int
        Iterations taken (each one a linear solve and a residual evaluation).
    n_jacobians : int
        Jacobian evaluations.
    reason : str
        ``"converged"``, ``"stalled"``, ``"max_iterations"``, ``"deadline"`` or
        ``"singular"`` (``"screened"``: dropped by a batched run's screen,
        :class:`~handsynth.synthesis.solvers._batched_lm.Screen`).
    """

    x: Vector
    max_residual: float
    cost: float
    n_iterations: int
    n_jacobians: int
    reason: str

    @property
    def converged(self) -> bool:
        """True when the residual reached the tolerance."""
        return self.reason == "converged"


def _stalled(history: list[float], cost: float, options: LMOptions) -> bool:
    """Whether the cost has fallen too little over the last ``stall_window`` accepted
    steps (above ``stall_floor``)."""
    window = options.stall_window
    return (
        len(history) > window
        and cost > options.stall_floor
        and cost > options.stall_factor * history[-1 - window]
    )


def levenberg_marquardt(
    residual: ResidualFunction,
    jacobian: JacobianFunction,
    x0: Vector,
    *,
    options: LMOptions = LMOptions(),
    project: Callable[[Vector], Vector] | None = None,
    deadline: float | None = None,
    r0: Vector | None = None,
    free: np.ndarray | None = None,
) -> LMResult:
    """Minimise ``|residual(x)|^2 / 2`` from ``x0`` by Levenberg-Marquardt.

    Parameters
    ----------
    residual : callable
        ``x (n,) -> r (r,)``.
    jacobian : callable
        ``x (n,) -> J (r, n)``, the derivative of ``residual``.
    x0 : ndarray, shape (n,)
        Start point (projected first when ``project`` is given).
    options : LMOptions
        Tolerances, iteration limit, stall detection.
    project : callable, optional
        ``x -> x`` applied to the start and to every trial iterate before its residual is
        evaluated: a retraction onto the constraint set (which must not change the
        residual much), or a map that only lowers the cost, such as solving the unknowns
        the residual is linear in by least squares (variable projection).
    deadline : float, optional
        ``time.monotonic()`` value after which the run stops with reason ``"deadline"``.
    r0 : ndarray, optional
        ``residual(x0)`` when the caller already has it (only used without ``project``).
    free : ndarray of bool, shape (n,), optional
        Only these unknowns move (the others stay at their start values).

    Returns
    -------
    LMResult
    """
    x = np.array(x0, dtype=float)
    if project is not None:
        x = project(x)
        r0 = None
    r = residual(x) if r0 is None else np.asarray(r0, dtype=float)
    cost = 0.5 * float(r @ r)
    n_iter = 0
    n_jac = 0
    history = [cost]
    if not np.isfinite(cost):
        return LMResult(x, float("inf"), float("inf"), 0, 0, "singular")
    if np.max(np.abs(r)) < options.tolerance:
        return LMResult(x, float(np.max(np.abs(r))), cost, 0, 0, "converged")
    columns = slice(None) if free is None else np.flatnonzero(free)
    J = jacobian(x)[:, columns]
    n_jac += 1
    g = J.T @ r
    A = J.T @ J
    scale = np.maximum(np.diag(A).copy(), 1e-12)
    if not options.marquardt_scaling:
        scale = np.full_like(scale, float(np.max(scale)))
    mu = options.initial_damping * float(np.max(scale))
    nu = 2.0
    reason = "max_iterations"
    while n_iter < options.max_iterations:
        if deadline is not None and time.monotonic() > deadline:
            reason = "deadline"
            break
        n_iter += 1
        M = A.copy()
        M[np.diag_indices_from(M)] += mu * scale
        try:
            factor = cho_factor(M, check_finite=False)
            step = -cho_solve(factor, g, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            mu *= nu
            nu *= 2.0
            if mu > 1e20 or not np.isfinite(mu):
                reason = "singular"
                break
            continue
        move = step
        if options.geodesic_acceleration:
            move = step + _geodesic_acceleration(residual, x, columns, r, J, step, factor, options)
        x_new = x.copy()
        x_new[columns] += move
        if project is not None:
            x_new = project(x_new)
        r_new = residual(x_new)
        cost_new = 0.5 * float(r_new @ r_new)
        predicted = -float(step @ g) - 0.5 * float(step @ (A @ step))
        rho = (cost - cost_new) / predicted if predicted > 0 else -1.0
        if np.isfinite(cost_new) and rho > 0:
            x, r, cost = x_new, r_new, cost_new
            history.append(cost)
            if np.max(np.abs(r)) < options.tolerance:
                reason = "converged"
                break
            if _stalled(history, cost, options):
                reason = "stalled"
                break
            J = jacobian(x)[:, columns]
            n_jac += 1
            g = J.T @ r
            A = J.T @ J
            if options.marquardt_scaling:
                scale = np.maximum(scale, np.diag(A))
            mu *= max(options.min_decrease, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
        else:
            mu *= nu
            nu *= 2.0
            history.append(cost)
            if mu > 1e16 * float(np.max(scale)):
                reason = "stalled"
                break
    return LMResult(x, float(np.max(np.abs(r))), cost, n_iter, n_jac, reason)


def _geodesic_acceleration(
    residual: ResidualFunction,
    x: Vector,
    columns: slice | np.ndarray,
    r: Vector,
    J: np.ndarray,
    step: Vector,
    factor: tuple[np.ndarray, bool],
    options: LMOptions,
) -> Vector:
    """The second-order correction ``a`` of ``step`` (zero when it is too large)."""
    h = options.geodesic_step
    x_h = x.copy()
    x_h[columns] += h * step
    r_h = residual(x_h)
    second = (2.0 / h) * ((r_h - r) / h - J @ step)
    if not np.all(np.isfinite(second)):
        return np.zeros_like(step)
    acceleration = -0.5 * cho_solve(factor, J.T @ second, check_finite=False)
    if np.linalg.norm(acceleration) <= options.geodesic_ratio * np.linalg.norm(step):
        return acceleration
    return np.zeros_like(step)


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run the block with one BLAS thread (threadpoolctl), restoring the count after."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield
