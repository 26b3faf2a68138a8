"""Hands within the joint ranges fitted to the task: the ranges as bounds on the unknowns.

The joint values of a design are unknowns of its equations, so a joint range about pose 1
is a box bound on those unknowns (every pose's value of the joint within ``[lo, hi]``).
:func:`bounded_fit` solves the design equations by trust-region reflective least squares
(``scipy.optimize.least_squares``, ``method="trf"``) under those bounds, from a start whose
axes are the problem's random start and whose limited values are uniform in the middle
:data:`START_SHARE` of their ranges. Every point it visits is within the ranges; where it
converges the design is exact and in range.

Why bounds and not only ``c + h sin(u)``
(:class:`~handsynth.synthesis.solvers._ranged.RangedProblem`):
the sine's derivative vanishes at the range's ends, so a value the task drives to its end
stops moving there, and a homotopy path whose value meets an end loses its step. Tasks made
from real hands are like that: poses spread over each joint's own travel take some joints
to within a few degrees of their limits. On such a task (an Allegro-like hand, 6 poses,
its own joint travel as the range) paths from random start hands within the ranges
arrived for 1 of 24 fingers, while bounded fits from random starts ended exact and in
range for 29 of 40 fingers, at about 0.15 s a fit (``docs/performance.md``).

A fit that stalls (a local minimum of the residual within the box) is still a hand within
the ranges whose own task is near the user's: the method ``continuation`` tracks it from
its own task to the user's
(:func:`~handsynth.synthesis.solvers._continuation.continuation_attempt`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from handsynth.kinematics import LinkLayout, cross, dq_to_rotation_translation
from handsynth.synthesis.equations import DesignProblem
from handsynth.synthesis.solvers._lm import single_threaded_blas

__all__ = [
    "COMPACT_WEIGHTS",
    "START_SHARE",
    "BoundedFit",
    "bounded_fit",
    "bounded_start",
    "compact_fit",
    "range_bounds",
]

#: Share of each range (about its centre) the limited start values are drawn from.
START_SHARE = 0.9
#: Largest number of residual evaluations of one fit.
MAX_EVALUATIONS = 300
#: Weights of the link rows of :func:`compact_fit`, in turn (links over the task's length
#: scale against the scaled design equations).
COMPACT_WEIGHTS = (0.3, 0.1, 0.03)
#: Largest number of residual evaluations of each weighted stage of :func:`compact_fit`.
COMPACT_EVALUATIONS = 80
#: Most plain bounded fits that end :func:`compact_fit`, each from the last one's end while
#: its residual lies between :data:`EXACT` and :data:`NEAR_EXACT`.
POLISHES = 3
EXACT = 1e-12
NEAR_EXACT = 1e-4
#: Tolerances of the fit (scipy's ``xtol``, ``ftol``, ``gtol``).
FIT_TOLERANCE = 1e-14


@dataclass(frozen=True)
class BoundedFit:
    """The end of one bounded fit.

    Attributes
    ----------
    x : ndarray
        The unknowns of the plain problem, every limited joint value within its range.
    residual : float
        Largest absolute residual there.
    evaluations : int
        Jacobian evaluations spent.
    """

    x: np.ndarray
    residual: float
    evaluations: int


def range_bounds(
    problem: DesignProblem, limits: dict[int, tuple[float, float]]
) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds on the unknowns of ``problem``: ``[lo, hi]`` on every pose's
    value of a joint with a range (``limits``: joint index -> range about pose 1), none on
    the others."""
    lower = np.full(problem.n_unknowns, -np.inf)
    upper = np.full(problem.n_unknowns, np.inf)
    probe = problem.unpack(np.arange(1.0, problem.n_unknowns + 1.0))
    for joint, (lo, hi) in limits.items():
        cols = probe.values[joint, 1:].astype(np.intp) - 1
        lower[cols], upper[cols] = min(lo, hi), max(lo, hi)
    return lower, upper


def bounded_start(
    problem: DesignProblem,
    limits: dict[int, tuple[float, float]],
    rng: np.random.Generator,
    *,
    share: float = START_SHARE,
) -> np.ndarray:
    """The problem's random start with every limited value uniform in the middle ``share``
    (:data:`START_SHARE`) of its range."""
    x = problem.random_start(rng)
    lower, upper = range_bounds(problem, limits)
    limited = np.isfinite(lower)
    centre = 0.5 * (lower[limited] + upper[limited])
    half = 0.5 * (upper[limited] - lower[limited]) * share
    x[limited] = centre + half * rng.uniform(-1.0, 1.0, size=int(limited.sum()))
    return x


def bounded_fit(
    problem: DesignProblem,
    limits: dict[int, tuple[float, float]],
    x0: np.ndarray,
    *,
    max_evaluations: int = MAX_EVALUATIONS,
) -> BoundedFit:
    """The design equations of ``problem`` solved in the least-squares sense from ``x0``
    with every limited joint value kept within its range (module docstring)."""
    lower, upper = range_bounds(problem, limits)
    width = upper - lower
    # strictly inside, as the reflective method needs
    margin = np.where(np.isfinite(width), 1e-9 * np.maximum(width, 1e-12), 0.0)
    start = np.clip(np.asarray(x0, dtype=float), lower + margin, upper - margin)
    with single_threaded_blas():
        fit = least_squares(
            problem.residual,
            start,
            jac=problem.jacobian,
            bounds=(lower, upper),
            method="trf",
            xtol=FIT_TOLERANCE,
            ftol=FIT_TOLERANCE,
            gtol=FIT_TOLERANCE,
            max_nfev=int(max_evaluations),
        )
    x = np.clip(fit.x, lower, upper)
    residual = float(np.max(np.abs(problem.residual(x))))
    return BoundedFit(x, residual, int(fit.njev or fit.nfev))


def _link_rows(
    problem: DesignProblem, layout: LinkLayout, tips: np.ndarray, axis_cols: np.ndarray
) -> Callable[[np.ndarray], np.ndarray]:
    """The function ``z -> link vectors / length_scale`` of the unknowns ``x`` extended by
    every joint's bearing parameter along its axis (``z = [x, t]``; ``z`` may be a stack
    of such vectors, shape (k, len))."""
    n = problem.n_joints
    parent, last = layout.parent, layout.last
    ell = problem.length_scale
    from_base = parent < 0
    inner = np.maximum(parent, 0)

    def rows(z: np.ndarray) -> np.ndarray:
        axes = z[..., axis_cols].reshape(*z.shape[:-1], n, 6)
        s, s0 = axes[..., :3], axes[..., 3:]
        norm2 = np.maximum(np.sum(s * s, axis=-1, keepdims=True), 1e-24)
        foot = cross(s, s0) / norm2
        points = foot + z[..., -n:, None] * s / np.sqrt(norm2)
        start = np.where(from_base[:, None], 0.0, points[..., inner, :])
        vectors = np.concatenate([points - start, tips - points[..., last, :]], axis=-2)
        return vectors.reshape(*z.shape[:-1], -1) / ell

    return rows


def compact_fit(
    problem: DesignProblem,
    limits: dict[int, tuple[float, float]],
    x0: np.ndarray,
    *,
    weights: tuple[float, ...] = COMPACT_WEIGHTS,
    max_evaluations: int = COMPACT_EVALUATIONS,
) -> BoundedFit:
    """A bounded fit (:func:`bounded_fit`) drawn towards short links: the design equations
    solved with rows ``w * link`` added for every straight link between bearing points (one
    unknown per joint: where its bearing sits on the axis), for each weight ``w`` of
    ``weights`` in turn (each fit starting where the last ended), then without them, so that
    the end is exact where it converges, within the ranges, and near a design whose summed
    squared link lengths are least. The last, plain fit is repeated from its own end (up to
    :data:`POLISHES` fits) while it stops close to exact but short of it: next to the bounds
    the link rows pushed values onto, its steps can be slow."""
    kin = problem.kinematics
    layout = LinkLayout(kin)
    task = problem.task.for_topology(problem.topology)
    tips = dq_to_rotation_translation(np.asarray(task.poses, dtype=float)[:, 0, :])[1]
    probe = problem.unpack(np.arange(1.0, problem.n_unknowns + 1.0))
    axis_cols = probe.axes.astype(np.intp).ravel() - 1
    lower, upper = range_bounds(problem, limits)
    n = problem.n_joints
    links = _link_rows(problem, layout, tips, axis_cols)
    x = np.clip(np.asarray(x0, dtype=float), lower, upper)
    axes = x[axis_cols].reshape(n, 6)
    s = axes[:, :3] / np.maximum(np.linalg.norm(axes[:, :3], axis=1), 1e-12)[:, None]
    foot = np.cross(s, axes[:, 3:])
    middle = 0.5 * tips.mean(axis=0)
    t = np.sum(s * (middle - foot), axis=1)
    z = np.concatenate([x, t])
    lo = np.concatenate([lower, np.full(n, -np.inf)])
    hi = np.concatenate([upper, np.full(n, np.inf)])
    with single_threaded_blas():
        return _compact_stages(
            problem, limits, z, lo, hi, links, axis_cols, weights, max_evaluations
        )


def _compact_stages(
    problem: DesignProblem,
    limits: dict[int, tuple[float, float]],
    z: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    links: Callable[[np.ndarray], np.ndarray],
    axis_cols: np.ndarray,
    weights: tuple[float, ...],
    max_evaluations: int,
) -> BoundedFit:
    n = problem.n_joints
    width = hi - lo
    margin = np.where(np.isfinite(width), 1e-9 * np.maximum(width, 1e-12), 0.0)
    evaluations = 0
    for w in weights:

        def residual(z: np.ndarray, w: float = w) -> np.ndarray:
            return np.concatenate([problem.residual(z[:-n]), w * links(z)])

        def jacobian(z: np.ndarray, w: float = w) -> np.ndarray:
            top = np.hstack([problem.jacobian(z[:-n]), np.zeros((problem.n_residuals, n))])
            cols = np.concatenate([axis_cols, np.arange(len(z) - n, len(z))])
            steps = 1e-7 * np.maximum(1.0, np.abs(z[cols]))
            shifted = np.repeat(z[None, :], len(cols), axis=0)
            shifted[np.arange(len(cols)), cols] += steps
            rows = np.zeros((len(links(z)), len(z)))
            rows[:, cols] = ((links(shifted) - links(z)[None, :]) / steps[:, None]).T
            return np.vstack([top, w * rows])

        fit = least_squares(
            residual,
            np.clip(z, lo + margin, hi - margin),
            jac=jacobian,
            bounds=(lo, hi),
            method="trf",
            xtol=1e-10,
            ftol=1e-10,
            gtol=1e-10,
            max_nfev=int(max_evaluations),
        )
        z = np.clip(fit.x, lo, hi)
        evaluations += int(fit.njev or fit.nfev)
    end = bounded_fit(problem, limits, z[:-n])
    evaluations += end.evaluations
    for _ in range(POLISHES - 1):
        # a polish that stopped close to exact (slow steps along active bounds) goes on
        if end.residual <= EXACT or end.residual > NEAR_EXACT:
            break
        end = bounded_fit(problem, limits, end.x)
        evaluations += end.evaluations
    return BoundedFit(end.x, end.residual, evaluations)
