"""The method ``"screened"``: Levenberg-Marquardt from in-range starts, screened early.

A square task with joint ranges (finitely many exact designs, most of them turning some
joint by half a turn) is solved over :class:`~handsynth.synthesis.solvers._ranged.RangedProblem`
(every limited value ``c + h sin(u)``), where only the in-range designs are roots. A
random start meets the basin of one rarely (about one start in 200 to 300 on
``2-(1-(2,2),2)`` through 5 poses), so what counts is how little a start that misses
costs. Each start of this method

1. **starts within the ranges, away from their ends**: the problem's random start with
   every limited joint value uniform in the middle :data:`START_SHARE` of its range
   (:func:`~handsynth.synthesis.solvers._bounded.bounded_start`). The sine's derivative
   vanishes at the range's ends, so a start there moves its values slowly;
2. **is screened after** :data:`SCREEN_JACOBIANS` **Jacobians**: the multistart's
   Levenberg-Marquardt (:data:`~handsynth.synthesis.solvers._multistart.MULTISTART_OPTIONS`)
   runs that far, and the start goes on (from where it stands, with the rest of the
   multistart's iteration budget) only when its largest residual has fallen to
   :data:`SCREEN_RATIO` of the start's. Of 3000 recorded starts on ten such tasks, every
   one of the 15 that converged had fallen below 0.046 of its start's residual by then,
   and 37 % of the others below 1/16 (``docs/performance.md``): most starts that miss
   cost 10 Jacobians instead of about 37, and a start costs about half as much.

On ``2-(1-(2,2),2)`` through 5 poses with ``joint_range_deg = 90`` the method found
in-range designs on more tasks and sooner than the multistart in the same runs
(``benchmarks/bench_continuation.py --case square``), so ``"default"`` runs it for square
tasks with joint ranges (:func:`~handsynth.synthesis.solvers._methods.resolve_method`).

What a start converges to is within the ranges by construction; it is polished and
verified through forward kinematics like every candidate
(:mod:`handsynth.synthesis.solvers._candidates`). Start ``k`` draws all its numbers from
its own generator (:func:`~handsynth.synthesis.solvers._starts.start_generator`).

**Batched.** Where the problem has stacked equations
(:func:`~handsynth.synthesis.solvers._ranged_batched.stacked_equations`: a ranged problem
over plain frame equations at poses, the square tasks this method is the default for) and
no rates to refit, the starts run many at a time as stacked arrays
(:func:`~handsynth.synthesis.solvers._batched_multistart.run_batched_starts`, the batched
multistart's driver), the screen inside the batched Levenberg-Marquardt
(:class:`~handsynth.synthesis.solvers._batched_lm.Screen`: a run that fails it leaves the
batch, one that passes goes on as a fresh run from where it stands, as the second solve of
:func:`screened_attempt` does). Start ``k`` is the same :func:`in_range_start` and follows
the same path, so the same start numbers give the same designs (up to rounding), found
with 2.6 to 3.2 times less processor time on ``2-(1-(2,2),2)`` through 5 poses
(``benchmarks/bench_screened_batched.py``, ``docs/performance.md``); the solutions come
in the order their starts end. Other problems run :func:`screened_attempt` one start at
a time (:func:`~handsynth.synthesis.solvers._starts.run_starts`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from handsynth.synthesis.equations import DesignProblem
from handsynth.synthesis.solvers._batched_lm import Screen
from handsynth.synthesis.solvers._batched_multistart import run_batched_starts
from handsynth.synthesis.solvers._bounded import bounded_start
from handsynth.synthesis.solvers._lm import LMOptions, levenberg_marquardt
from handsynth.synthesis.solvers._multistart import MULTISTART_OPTIONS
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._ranged_batched import stacked_equations
from handsynth.synthesis.solvers._solution import SolveOptions, SolveResult
from handsynth.synthesis.solvers._starts import Attempt, run_starts
from handsynth.synthesis.solvers._varpro import rate_refit

__all__ = [
    "SCREEN_JACOBIANS",
    "SCREEN_RATIO",
    "START_SHARE",
    "in_range_start",
    "screened_attempt",
    "solve_screened",
]

#: Share of each joint range (about its centre) the start values are drawn from.
START_SHARE = 2.0 / 3.0
#: Jacobians after which a start is screened.
SCREEN_JACOBIANS = 10
#: Largest residual a start may have when screened, as a share of its start's.
SCREEN_RATIO = 1.0 / 16.0


def in_range_start(problem: object, rng: np.random.Generator) -> np.ndarray:
    """A random start of ``problem`` (its unknowns) whose limited joint values lie in the
    middle :data:`START_SHARE` of their ranges; a problem without ranges gives its own
    random start."""
    if not isinstance(problem, RangedProblem):
        return problem.random_start(rng)  # type: ignore[attr-defined]
    base = problem.problem
    x = bounded_start(base, problem.limits, rng, share=START_SHARE)
    return problem.pack(base.unpack(x))


def screened_attempt(
    problem: DesignProblem | RangedProblem,
    rng: np.random.Generator,
    deadline: float | None,
    options: LMOptions = MULTISTART_OPTIONS,
    *,
    screen: bool = True,
) -> Attempt:
    """One start of the method (module docstring); ``screen=False``: the same start, not
    screened."""
    project = rate_refit(problem)
    x0 = in_range_start(problem, rng)
    if project is not None:
        x0 = project(x0)
    r0 = problem.residual(x0)
    first = levenberg_marquardt(
        problem.residual,
        problem.jacobian,
        x0,
        options=replace(options, max_iterations=SCREEN_JACOBIANS) if screen else options,
        deadline=deadline,
        project=project,
        r0=r0,
    )
    result = first
    passed = first.max_residual <= SCREEN_RATIO * float(np.max(np.abs(r0)))
    if screen and first.reason == "max_iterations" and passed:
        result = levenberg_marquardt(
            problem.residual,
            problem.jacobian,
            first.x,
            options=replace(options, max_iterations=options.max_iterations - SCREEN_JACOBIANS),
            deadline=deadline,
            project=project,
        )
        result = replace(result, n_jacobians=result.n_jacobians + first.n_jacobians)
    candidates = (result.x,) if result.converged else ()
    return Attempt(candidates, result.max_residual, result.n_jacobians, result.x)


def solve_screened(problem: DesignProblem | RangedProblem, options: SolveOptions) -> SolveResult:
    """The method ``"screened"``: one screened Levenberg-Marquardt solve per in-range
    start, many starts at a time where the problem has stacked equations (module
    docstring), one at a time otherwise."""
    equations = stacked_equations(problem)
    if equations is None or rate_refit(problem) is not None:
        return run_starts(problem, screened_attempt, options, "screened")
    return run_batched_starts(
        problem,
        equations,
        lambda rng: in_range_start(problem, rng),
        options,
        "screened",
        screen=Screen(SCREEN_JACOBIANS, SCREEN_RATIO),
    )
