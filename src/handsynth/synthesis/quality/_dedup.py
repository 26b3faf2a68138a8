"""Recognising the same design written in different ways.

A solution of the design equations is not unique in its coordinates: flipping a joint
axis ``S -> -S`` and negating that joint's values, rates and accelerations gives the
same hand (``exp(theta/2 S) = exp(-theta/2 (-S))``), and a revolute value may be
shifted by ``2 pi``. The moment of a prismatic joint's line has no kinematic effect
(only the direction moves the fingertip), so it is not compared either.

Designs are compared joint by joint, after ``DesignProblem.canonical`` (which fixes
the axis signs and wraps revolute values): for joint ``j`` the sign ``sigma_j`` that
best matches the two axis directions is chosen again here, so a direction that lies on
the border of the canonical sign rule is still matched; revolute values are compared
modulo ``2 pi``. Two designs are the same when every difference is below
``tolerance * (1 + size)``, ``size`` being the largest coordinate of either design.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from handsynth.kinematics import wrap_angle

DEFAULT_TOLERANCE = 1e-6


def _as_arrays(variables: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(axes (n, 6), values (n, m), rates (n, v), accelerations (n, a))`` of a design."""
    axes = np.asarray(variables.axes, dtype=float)
    n = axes.shape[0]
    values = np.asarray(variables.values, dtype=float).reshape(n, -1)
    rates = np.asarray(getattr(variables, "rates", np.zeros((n, 0))), dtype=float).reshape(n, -1)
    accelerations = np.asarray(
        getattr(variables, "accelerations", np.zeros((n, 0))), dtype=float
    ).reshape(n, -1)
    return axes, values, rates, accelerations


def design_distance(a: Any, b: Any, revolute: Sequence[bool] | np.ndarray) -> float:
    """Largest coordinate difference between two designs, up to the equivalences above.

    Parameters
    ----------
    a, b : DesignVariables
        Designs of the same problem: ``axes`` (n, 6) Plücker lines ``(s, s0)`` at the
        reference pose, ``values`` (n, m) joint values at every pose, ``rates`` (n, v)
        and ``accelerations`` (n, a) per velocity / acceleration state.
    revolute : sequence of bool, shape (n,)
        True for a revolute joint (values compared modulo ``2 pi``), False for a
        prismatic one (line moment ignored).

    Returns
    -------
    float
        The largest absolute difference over all compared coordinates.
    """
    axes_a, values_a, rates_a, acc_a = _as_arrays(a)
    axes_b, values_b, rates_b, acc_b = _as_arrays(b)
    revolute = np.asarray(revolute, dtype=bool)
    sign = np.where(np.sum(axes_a[:, :3] * axes_b[:, :3], axis=1) < 0.0, -1.0, 1.0)
    axes_b = axes_b * sign[:, None]
    axis_diff = np.abs(axes_a - axes_b)
    axis_diff[~revolute, 3:] = 0.0
    value_diff = values_a - sign[:, None] * values_b
    value_diff[revolute] = wrap_angle(value_diff[revolute])
    worst = max(
        float(np.max(axis_diff, initial=0.0)), float(np.max(np.abs(value_diff), initial=0.0))
    )
    for x, y in ((rates_a, rates_b), (acc_a, acc_b)):
        if x.size:
            worst = max(worst, float(np.max(np.abs(x - sign[:, None] * y))))
    return worst


def design_size(variables: Any) -> float:
    """Largest absolute coordinate of a design (scale for the comparison tolerance)."""
    return max(float(np.max(np.abs(part), initial=0.0)) for part in _as_arrays(variables))


def _largest(diff: np.ndarray) -> np.ndarray:
    """Largest entry of every design's differences (N, n, c) -> (N,) (0 for none)."""
    return np.max(diff.reshape(diff.shape[0], -1), axis=1, initial=0.0)


def _stack(designs: Sequence[Any]) -> tuple[np.ndarray, ...]:
    """Designs' arrays stacked (N, ...), with their sizes (N,)."""
    parts = [_as_arrays(d) for d in designs]
    stacked = tuple(np.stack([p[i] for p in parts]) for i in range(4))
    return (*stacked, np.array([design_size(d) for d in designs]))


class DistinctDesigns:
    """A growing set of pairwise different designs.

    Parameters
    ----------
    revolute : sequence of bool, shape (n,)
        Joint types in joint order (True for R).
    canonical : callable, optional
        ``DesignVariables -> DesignVariables``, the problem's canonical form; applied to
        every design before it is stored or compared.
    tolerance : float
        Relative tolerance of :func:`design_distance`.
    known : iterable of DesignVariables
        Designs found before; they are stored but not counted as new.
    """

    def __init__(
        self,
        revolute: Sequence[bool] | np.ndarray,
        *,
        canonical: Any = None,
        tolerance: float = DEFAULT_TOLERANCE,
        known: Iterable[Any] = (),
    ) -> None:
        self.revolute = np.asarray(revolute, dtype=bool)
        self.canonical = canonical if canonical is not None else (lambda v: v)
        self.tolerance = tolerance
        self.designs: list[Any] = []
        self._stacked: tuple[np.ndarray, ...] | None = None
        for design in known:
            self.designs.append(self.canonical(design))

    def __len__(self) -> int:
        return len(self.designs)

    def find(self, variables: Any) -> int | None:
        """Index of the stored design equal to ``variables``, or None.

        The first stored design within the tolerance of :func:`design_distance`, computed
        for all stored designs at once (the same differences, stacked).
        """
        candidate = self.canonical(variables)
        if not self.designs:
            return None
        if self._stacked is None or len(self._stacked[0]) != len(self.designs):
            self._stacked = _stack(self.designs)
        axes, values, rates, accelerations, sizes = self._stacked
        a_axes, a_values, a_rates, a_acc = _as_arrays(candidate)
        size = design_size(candidate)
        revolute = self.revolute
        sign = np.where(np.sum(a_axes[:, :3] * axes[..., :3], axis=-1) < 0.0, -1.0, 1.0)
        axis_diff = np.abs(a_axes - axes * sign[..., None])
        axis_diff[:, ~revolute, 3:] = 0.0
        value_diff = a_values - sign[..., None] * values
        value_diff[:, revolute] = wrap_angle(value_diff[:, revolute])
        worst = np.maximum(_largest(axis_diff), _largest(np.abs(value_diff)))
        for x, y in ((a_rates, rates), (a_acc, accelerations)):
            if x.size:
                worst = np.maximum(worst, _largest(np.abs(x - sign[..., None] * y)))
        scale = 1.0 + np.maximum(size, sizes)
        same = np.flatnonzero(worst <= self.tolerance * scale)
        return int(same[0]) if len(same) else None

    def add(self, variables: Any) -> bool:
        """Store ``variables`` when it is new; return True when it was."""
        if self.find(variables) is not None:
            return False
        design = self.canonical(variables)
        if self._stacked is not None and len(self._stacked[0]) == len(self.designs):
            one = _stack([design])
            self._stacked = tuple(
                np.concatenate([a, b]) for a, b in zip(self._stacked, one, strict=True)
            )
        self.designs.append(design)
        return True
