"""Levenberg-Marquardt for many starts at once, advanced together as stacked arrays.

:class:`BatchedLevenbergMarquardt` runs the algorithm of
:func:`~handsynth.synthesis.solvers._lm.levenberg_marquardt` (the same damping on
Marquardt's scale with Nielsen's update, the same stall rule, the same optional geodesic
acceleration, the same :class:`~handsynth.synthesis.solvers._lm.LMOptions`) on a set of
*live* runs whose iterates are the rows of one array ``X`` of shape ``(B, n)``. Each
iteration makes one stacked residual evaluation for the trial points (two with geodesic
acceleration), one Cholesky factorisation of every run's damped normal equations (LAPACK,
in place) and one
stacked Jacobian evaluation for the runs whose step was accepted, whatever ``B`` is. A run
that converges, stalls, becomes singular or spends its iterations leaves the set at once
and is handed back; new runs can be added at any time (:meth:`add`), so a caller keeps
the set full.

Every run follows its own path: its damping, history and stopping test are its own, and
the arithmetic on its row does not involve the other rows, so a run's result is the one
:func:`~handsynth.synthesis.solvers._lm.levenberg_marquardt` gives from the same start
up to rounding (the stacked products sum in another order; the predicted gain is taken
from the damped equations, ``(mu step.D.step - step.g) / 2``, which equals the single
solver's ``-step.g - step.A.step / 2`` for the solved step).

Why: on the design equations of a 90-unknown hand (the paper example) one single
iteration costs about 1 ms of processor time, most of it the fixed cost of some five
hundred Python and small numpy calls; stacked, the calls are shared and an iteration of
32 runs costs about 0.45 ms a run, a good part of it the arithmetic itself (Jacobians,
``J^T J``, Cholesky factors). The single solver stays the one to use for one
start, for projections between iterates (:func:`~handsynth.synthesis.solvers._varpro.rate_refit`)
and for problems without a stacked evaluation.

A :class:`Screen` drops runs early: a run that has taken ``iterations`` iterations
without its largest residual falling to ``ratio`` of its start's ends as ``"screened"``;
one that has goes on from where it stands as a fresh run (its damping, scaling and stall
history started anew, the rest of its iteration budget left), as a second call of the
single solver from that point would. Without one (the default) no run is screened.

:func:`batched_levenberg_marquardt` runs a fixed set of starts to their ends.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dpotrf, dpotrs

from handsynth.synthesis.solvers._lm import LMOptions, LMResult

__all__ = [
    "BatchedJacobian",
    "BatchedLevenbergMarquardt",
    "BatchedResidual",
    "Screen",
    "batched_levenberg_marquardt",
]

DEFAULT_OPTIONS = LMOptions()
"""The settings used when none are given (those of :class:`LMOptions`)."""

BatchedResidual = Callable[[np.ndarray], np.ndarray]
"""``X (B, n) -> R (B, r)``: the residuals of a stack of points."""

BatchedJacobian = Callable[[np.ndarray], np.ndarray]
"""``X (B, n) -> J (B, r, n)``: the Jacobians of a stack of points."""


@dataclass(frozen=True)
class Screen:
    """An early test of every run (module docstring).

    Attributes
    ----------
    iterations : int
        Iterations after which a run is screened.
    ratio : float
        Largest residual a run may have then, as a share of its start's.
    """

    iterations: int
    ratio: float


_ARRAYS = (
    "x",
    "r",
    "cost",
    "jac",
    "grad",
    "normal",
    "scale",
    "mu",
    "nu",
    "n_iter",
    "n_jac",
    "history",
    "length",
    "start_worst",
)


@dataclass
class _Runs:
    """The runs' slots, one row each; ``alive`` marks those in use."""

    tags: list[Hashable | None]
    alive: np.ndarray  # (C,) bool
    x: np.ndarray  # (C, n)
    r: np.ndarray  # (C, r)
    cost: np.ndarray  # (C,)
    jac: np.ndarray  # (C, r, n)
    grad: np.ndarray  # (C, n)  J^T r
    normal: np.ndarray  # (C, n, n)  J^T J
    scale: np.ndarray  # (C, n)
    mu: np.ndarray  # (C,)
    nu: np.ndarray  # (C,)
    n_iter: np.ndarray  # (C,) int
    n_jac: np.ndarray  # (C,) int
    history: np.ndarray  # (C, max_iterations + 2): costs after each counted iteration
    length: np.ndarray  # (C,) int: entries of ``history`` in use
    start_worst: np.ndarray  # (C,) largest absolute residual at the start

    def rows(self, index: np.ndarray) -> slice | np.ndarray:
        """``index`` (sorted slot numbers) as a slice when it is every slot: the arrays
        are then read and written in place, without copies."""
        return slice(None) if len(index) == len(self.tags) else index

    def put(self, slots: np.ndarray, other: _Runs) -> None:
        """Write the runs of ``other`` into the slots ``slots``."""
        for i, slot in enumerate(slots):
            self.tags[slot] = other.tags[i]
        self.alive[slots] = True
        for name in _ARRAYS:
            getattr(self, name)[slots] = getattr(other, name)

    def grown(self, extra: int) -> _Runs:
        """These slots and ``extra`` free ones."""
        return _Runs(
            self.tags + [None] * extra,
            np.concatenate([self.alive, np.zeros(extra, dtype=bool)]),
            *(
                np.concatenate([a := getattr(self, name), np.zeros((extra, *a.shape[1:]), a.dtype)])
                for name in _ARRAYS
            ),
        )


def _cholesky_factor(matrices: np.ndarray) -> np.ndarray:
    """Factor symmetric positive definite matrices (B, n, n) in place, row by row with
    LAPACK's ``potrf``: each becomes, read in Fortran order, its upper factor ``U``
    (``M = U^T U``). Returns whether each factorisation succeeded (B,).

    In place and without the copies of ``numpy.linalg.cholesky`` (which also raises for
    the whole stack when one matrix fails): the normal matrices of a batch take
    megabytes, and copying them cost as much as factoring them.
    """
    ok = np.ones(matrices.shape[0], dtype=bool)
    for i in range(matrices.shape[0]):
        factor, info = dpotrf(matrices[i].T, lower=0, clean=0, overwrite_a=1)
        if not np.shares_memory(factor, matrices[i]):  # LAPACK worked on a copy
            matrices[i] = factor.T
        ok[i] = info == 0
    return ok


def _cholesky_solve(factors: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``M^-1 b`` for every row: factors (B, n, n) from :func:`_cholesky_factor`, ``b``
    (B, n); LAPACK's ``potrs`` row by row."""
    out = np.empty_like(rhs)
    for i in range(rhs.shape[0]):
        out[i] = dpotrs(factors[i].T, rhs[i], lower=0)[0]
    return out


def _normal_equations(jac: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``J^T r`` (B, n) and ``J^T J`` (B, n, n) of a stack of Jacobians."""
    grad = np.einsum("brn,br->bn", jac, r)
    normal = np.einsum("bri,brj->bij", jac, jac, optimize=_PAIR_PATH)
    return grad, normal


# the contraction order of J^T J, given so that einsum does not search for it every time
_PAIR_PATH = ["einsum_path", (0, 1)]


class BatchedLevenbergMarquardt:
    """Levenberg-Marquardt runs advanced together (module docstring).

    Parameters
    ----------
    residual : callable
        ``X (B, n) -> R (B, r)`` (:data:`BatchedResidual`); rows are independent.
    jacobian : callable
        ``X (B, n) -> J (B, r, n)`` (:data:`BatchedJacobian`).
    options : LMOptions
        As for :func:`~handsynth.synthesis.solvers._lm.levenberg_marquardt`.
    screen : Screen, optional
        Drop the runs that do not close in early (module docstring); none by default.
    """

    def __init__(
        self,
        residual: BatchedResidual,
        jacobian: BatchedJacobian,
        options: LMOptions = DEFAULT_OPTIONS,
        *,
        screen: Screen | None = None,
    ) -> None:
        self.residual = residual
        self.jacobian = jacobian
        self.options = options
        self.screen = screen
        self._runs: _Runs | None = None
        self._finished: list[tuple[Hashable, LMResult]] = []

    @property
    def n_live(self) -> int:
        """Runs still iterating."""
        return 0 if self._runs is None else int(np.count_nonzero(self._runs.alive))

    def add(self, starts: np.ndarray, tags: Iterable[Hashable]) -> None:
        """Start a run from every row of ``starts`` (k, n), named by ``tags`` (k of them).

        A start whose residual is not finite ends at once as ``"singular"``, one already
        within the tolerance as ``"converged"``; both come out of the next :meth:`iterate`.
        """
        tags = list(tags)
        x = np.array(starts, dtype=float, ndmin=2)
        if len(tags) != x.shape[0]:
            raise ValueError(f"{len(tags)} tags for {x.shape[0]} starts")
        if not tags:
            return
        r = self.residual(x)
        cost = 0.5 * np.einsum("br,br->b", r, r)
        worst = np.max(np.abs(r), axis=1)
        finite = np.isfinite(cost)
        done = ~finite | (worst < self.options.tolerance)
        for i in np.flatnonzero(done):
            reason = "converged" if finite[i] else "singular"
            value = float(worst[i]) if finite[i] else float("inf")
            fcost = float(cost[i]) if finite[i] else float("inf")
            self._finished.append((tags[i], LMResult(x[i], value, fcost, 0, 0, reason)))
        keep = np.flatnonzero(~done)
        if not len(keep):
            return
        x, r, cost = x[keep], r[keep], cost[keep]
        jac = self.jacobian(x)
        grad, normal = _normal_equations(jac, r)
        scale = self._start_scale(normal)
        k = len(keep)
        history = np.full((k, self.options.max_iterations + 2), np.nan)
        history[:, 0] = cost
        runs = _Runs(
            tags=[tags[i] for i in keep],
            alive=np.ones(k, dtype=bool),
            x=x,
            r=r,
            cost=cost,
            jac=jac,
            grad=grad,
            normal=normal,
            scale=scale,
            mu=self.options.initial_damping * np.max(scale, axis=1),
            nu=np.full(k, 2.0),
            n_iter=np.zeros(k, dtype=int),
            n_jac=np.ones(k, dtype=int),
            history=history,
            length=np.ones(k, dtype=int),
            start_worst=worst[keep],
        )
        if self._runs is None:
            self._runs = runs
            return
        free = np.flatnonzero(~self._runs.alive)
        if len(free) < k:
            self._runs = self._runs.grown(k - len(free))
            free = np.flatnonzero(~self._runs.alive)
        self._runs.put(free[:k], runs)

    def iterate(self, deadline: float | None = None) -> list[tuple[Hashable, LMResult]]:
        """One iteration of every live run; the runs that ended, ``(tag, result)``.

        Past ``deadline`` (a ``time.monotonic()`` value) every live run ends as
        ``"deadline"`` instead.
        """
        out, self._finished = self._finished, []
        runs = self._runs
        if runs is None or not runs.alive.any():
            return out
        opts = self.options
        reasons = np.full(len(runs.tags), "", dtype=object)
        live = np.flatnonzero(runs.alive)
        if deadline is not None and time.monotonic() > deadline:
            reasons[live] = "deadline"
            return out + self._retire(reasons)
        spent = live[runs.n_iter[live] >= opts.max_iterations]
        reasons[spent] = "max_iterations"
        active = live[runs.n_iter[live] < opts.max_iterations]
        if self.screen is not None:
            active = self._screened(runs, active, reasons)
        runs.n_iter[active] += 1
        factors, failed = self._factor(runs, active)
        if len(failed):
            runs.mu[failed] *= runs.nu[failed]
            runs.nu[failed] *= 2.0
            bad = (runs.mu[failed] > 1e20) | ~np.isfinite(runs.mu[failed])
            reasons[failed[bad]] = "singular"
        stepping = np.setdiff1d(active, failed, assume_unique=True)
        if len(stepping):
            self._step(runs, stepping, factors, reasons)
        return out + self._retire(reasons)

    def _start_scale(self, normal: np.ndarray) -> np.ndarray:
        """The damping scale of runs starting with the normal matrices ``normal``."""
        scale = np.maximum(np.diagonal(normal, axis1=1, axis2=2).copy(), 1e-12)
        if not self.options.marquardt_scaling:
            scale = np.repeat(np.max(scale, axis=1, keepdims=True), scale.shape[1], axis=1)
        return scale

    def _screened(self, runs: _Runs, active: np.ndarray, reasons: np.ndarray) -> np.ndarray:
        """Screen the rows of ``active`` that have just taken the screen's iterations:
        those that did not close in get the reason ``"screened"``, the others start
        afresh from where they stand. Returns the rows that go on."""
        screen = self.screen
        assert screen is not None
        due = active[runs.n_iter[active] == screen.iterations]
        if not len(due):
            return active
        worst = np.max(np.abs(runs.r[due]), axis=1)
        passed = worst <= screen.ratio * runs.start_worst[due]
        reasons[due[~passed]] = "screened"
        fresh = due[passed]
        if len(fresh):
            runs.scale[fresh] = self._start_scale(runs.normal[fresh])
            runs.mu[fresh] = self.options.initial_damping * np.max(runs.scale[fresh], axis=1)
            runs.nu[fresh] = 2.0
            runs.history[fresh] = np.nan
            runs.history[fresh, 0] = runs.cost[fresh]
            runs.length[fresh] = 1
        return np.setdiff1d(active, due[~passed], assume_unique=True)

    def _factor(self, runs: _Runs, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cholesky factors (:func:`_cholesky_factor`) of the damped normal matrices of the
        rows ``active``, failed ones left out, and the rows whose factorisation failed."""
        ix = runs.rows(active)
        damped = runs.normal[ix].copy()
        n = damped.shape[1]
        damped.reshape(len(active), n * n)[:, :: n + 1] += runs.mu[ix, None] * runs.scale[ix]
        ok = _cholesky_factor(damped)
        if ok.all():
            return damped, np.zeros(0, dtype=int)
        return damped[ok], active[~ok]

    def _step(
        self, runs: _Runs, rows: np.ndarray, factors: np.ndarray, reasons: np.ndarray
    ) -> None:
        """Trial steps of the rows ``rows`` (their factors in order), accepted or not."""
        opts = self.options
        ix = runs.rows(rows)
        x, r, jac, grad = runs.x[ix], runs.r[ix], runs.jac[ix], runs.grad[ix]
        step = -_cholesky_solve(factors, grad)
        move = step
        if opts.geodesic_acceleration:
            move = step + self._acceleration(x, r, jac, step, factors)
        x_new = x + move
        r_new = self.residual(x_new)
        cost_new = 0.5 * np.einsum("br,br->b", r_new, r_new)
        # the gain the linear model predicts, -step.g - step.A.step/2, with
        # A step = -g - mu D step (the damped equations): (mu step.D.step - step.g)/2
        damping = runs.mu[ix] * np.einsum("bn,bn->b", runs.scale[ix] * step, step)
        predicted = 0.5 * (damping - np.einsum("bn,bn->b", step, grad))
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = np.where(predicted > 0, (runs.cost[ix] - cost_new) / predicted, -1.0)
        good = np.isfinite(cost_new) & (rho > 0)

        # rejected: more damping, the cost repeated in the history
        bad_rows = rows[~good]
        if len(bad_rows):
            runs.mu[bad_rows] *= runs.nu[bad_rows]
            runs.nu[bad_rows] *= 2.0
            self._record(runs, bad_rows, runs.cost[bad_rows])
            too_damped = runs.mu[bad_rows] > 1e16 * np.max(runs.scale[bad_rows], axis=1)
            reasons[bad_rows[too_damped]] = "stalled"

        # accepted: the new point, then converged, stalled or a new Jacobian
        good_rows = rows[good]
        if not len(good_rows):
            return
        runs.x[good_rows] = x_new[good]
        runs.r[good_rows] = r_new[good]
        runs.cost[good_rows] = cost_new[good]
        self._record(runs, good_rows, cost_new[good])
        converged = np.max(np.abs(r_new[good]), axis=1) < opts.tolerance
        reasons[good_rows[converged]] = "converged"
        stalled = ~converged & self._stalled(runs, good_rows)
        reasons[good_rows[stalled]] = "stalled"
        going = ~converged & ~stalled
        again = good_rows[going]
        if not len(again):
            return
        jx = runs.rows(again)
        jac_new = self.jacobian(runs.x[jx])
        grad_new, normal_new = _normal_equations(jac_new, runs.r[jx])
        runs.jac[jx] = jac_new
        runs.grad[jx] = grad_new
        runs.normal[jx] = normal_new
        runs.n_jac[jx] += 1
        if opts.marquardt_scaling:
            runs.scale[jx] = np.maximum(runs.scale[jx], np.diagonal(normal_new, axis1=1, axis2=2))
        rho_going = rho[good][going]
        runs.mu[jx] *= np.maximum(opts.min_decrease, 1.0 - (2.0 * rho_going - 1.0) ** 3)
        runs.nu[jx] = 2.0

    def _acceleration(
        self,
        x: np.ndarray,
        r: np.ndarray,
        jac: np.ndarray,
        step: np.ndarray,
        factors: np.ndarray,
    ) -> np.ndarray:
        """The geodesic accelerations of the steps (zero rows where too large)."""
        opts = self.options
        h = opts.geodesic_step
        r_h = self.residual(x + h * step)
        second = (2.0 / h) * ((r_h - r) / h - np.einsum("brn,bn->br", jac, step))
        finite = np.all(np.isfinite(second), axis=1)
        second[~finite] = 0.0
        rhs = np.einsum("brn,br->bn", jac, second)
        acceleration = -0.5 * _cholesky_solve(factors, rhs)
        small = np.linalg.norm(acceleration, axis=1) <= opts.geodesic_ratio * np.linalg.norm(
            step, axis=1
        )
        return np.where((finite & small)[:, None], acceleration, 0.0)

    @staticmethod
    def _record(runs: _Runs, rows: np.ndarray, costs: np.ndarray) -> None:
        """Append ``costs`` to the histories of ``rows``."""
        runs.history[rows, runs.length[rows]] = costs
        runs.length[rows] += 1

    def _stalled(self, runs: _Runs, rows: np.ndarray) -> np.ndarray:
        """The stall rule of the single solver for the rows ``rows`` (just recorded)."""
        opts = self.options
        window = opts.stall_window
        length = runs.length[rows]
        cost = runs.cost[rows]
        long_enough = length > window
        earlier = runs.history[rows, np.maximum(length - 1 - window, 0)]
        return long_enough & (cost > opts.stall_floor) & (cost > opts.stall_factor * earlier)

    def _retire(self, reasons: np.ndarray) -> list[tuple[Hashable, LMResult]]:
        """Hand back the runs with a reason and free their slots."""
        runs = self._runs
        assert runs is not None
        out = []
        for i in np.flatnonzero(reasons != ""):
            result = LMResult(
                runs.x[i].copy(),
                float(np.max(np.abs(runs.r[i]))),
                float(runs.cost[i]),
                int(runs.n_iter[i]),
                int(runs.n_jac[i]),
                str(reasons[i]),
            )
            out.append((runs.tags[i], result))
            runs.alive[i] = False
            runs.tags[i] = None
        return out


def batched_levenberg_marquardt(
    residual: BatchedResidual,
    jacobian: BatchedJacobian,
    starts: np.ndarray,
    *,
    options: LMOptions = DEFAULT_OPTIONS,
    deadline: float | None = None,
    screen: Screen | None = None,
) -> list[LMResult]:
    """Run Levenberg-Marquardt from every row of ``starts`` (k, n) together.

    Returns
    -------
    list of LMResult
        One per start, in the order of the rows, as
        :func:`~handsynth.synthesis.solvers._lm.levenberg_marquardt` would give each
        (module docstring).
    """
    solver = BatchedLevenbergMarquardt(residual, jacobian, options, screen=screen)
    starts = np.array(starts, dtype=float, ndmin=2)
    solver.add(starts, range(starts.shape[0]))
    results: dict[Hashable, LMResult] = {}
    while len(results) < starts.shape[0]:
        for tag, result in solver.iterate(deadline):
            results[tag] = result
    return [results[i] for i in range(starts.shape[0])]
