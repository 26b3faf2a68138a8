"""Stacked equations of a problem with joint ranges: the plain stacked equations through
``c + h sin(u)``.

:class:`RangedBatchedEquations` evaluates
:meth:`~handsynth.synthesis.solvers._ranged.RangedProblem.residual` and
:meth:`~handsynth.synthesis.solvers._ranged.RangedProblem.jacobian` for a stack of
unknown vectors ``U`` (B, n): the wrapped problem's stacked equations
(:class:`~handsynth.synthesis.equations.BatchedEquations`) at the real values
(:meth:`RangedProblem.real`), their Jacobians with the limited columns times
``h cos(u)`` (:meth:`RangedProblem.chained`). Row ``i`` equals the single evaluation at
``U[i]`` up to rounding: the same maps, applied to stacks.

:func:`stacked_equations` gives the stacked equations of any problem that has them: a
plain design problem's own, a ranged problem's over a plain one, None otherwise.
"""

from __future__ import annotations

import numpy as np

from handsynth.synthesis.equations import BatchedEquations, batched_equations
from handsynth.synthesis.solvers._ranged import RangedProblem

__all__ = ["RangedBatchedEquations", "stacked_equations"]


class RangedBatchedEquations:
    """Residuals and Jacobians of a :class:`RangedProblem` for stacks of unknown vectors
    (module docstring).

    Parameters
    ----------
    problem : RangedProblem
    plain : BatchedEquations
        The stacked equations of ``problem.problem``.
    """

    def __init__(self, problem: RangedProblem, plain: BatchedEquations) -> None:
        self.problem = problem
        self.plain = plain
        self.n_unknowns = plain.n_unknowns
        self.n_residuals = plain.n_residuals

    def residual(self, U: np.ndarray) -> np.ndarray:
        """Residuals (B, n_residuals) at the unknown vectors ``U`` (B, n_unknowns)."""
        return self.plain.residual(self.problem.real(U))

    def jacobian(self, U: np.ndarray) -> np.ndarray:
        """Jacobians (B, n_residuals, n_unknowns) with respect to ``U``."""
        return self.problem.chained(self.plain.jacobian(self.problem.real(U)), U)


def stacked_equations(problem: object) -> BatchedEquations | RangedBatchedEquations | None:
    """The stacked equations of ``problem``: :func:`batched_equations` of a plain problem,
    :class:`RangedBatchedEquations` of a :class:`RangedProblem` whose wrapped problem has
    them, None otherwise."""
    if isinstance(problem, RangedProblem):
        plain = batched_equations(problem.problem)
        return None if plain is None else RangedBatchedEquations(problem, plain)
    return batched_equations(problem)
