"""Batched multistart: the multistart's random starts run many at a time as stacked arrays.

The method ``"batched"`` draws start ``k`` exactly as the multistart does
(``problem.random_start(start_generator(seed, k))``) and runs from it the multistart's
Levenberg-Marquardt (:data:`~handsynth.synthesis.solvers._multistart.MULTISTART_OPTIONS`),
but many starts at a time (:func:`batch_target`: a few at first, up to :data:`BATCH_SIZE`
as solutions come), advanced together by
:class:`~handsynth.synthesis.solvers._batched_lm.BatchedLevenbergMarquardt` on the stacked
equations (:func:`~handsynth.synthesis.equations.batched_equations`). A start that ends
leaves the batch at once and the next start takes its place, so the batch stays full. Each
converged start goes through the same
:class:`~handsynth.synthesis.solvers._candidates.CandidateSieve` as the multistart's
(polished, verified through forward kinematics, deduplicated) and is reported as it comes.

What start ``k`` converges to does not depend on the other starts (each row of the batch
follows its own path), so the solutions are those of the multistart's starts (up to
rounding, which seldom moves where a start ends); their order
is the order in which the starts end, which depends only on the seed (and on where the time
limit cuts the run: close to it no new start is begun, :data:`REFILL_HORIZON`).
``n_starts`` counts the starts begun, those still in the batch when the run ends
included, so a resumed run (``first_start + n_starts``) begins with new starts;
``on_progress`` is called once for every start that ends, with the number of starts ended.

:func:`run_batched_starts` is this driver for any start maker, stacked equations and
screen: the method ``"screened"`` runs its in-range starts through it
(:mod:`handsynth.synthesis.solvers._screened`).

It takes a plain :class:`~handsynth.synthesis.DesignProblem` whose task has poses only;
other problems run the multistart (the method's fallback). On the paper example it found
two to three times as many distinct verified solutions per second as the multistart in the
same runs (``benchmarks/bench_rate.py``, ``docs/performance.md``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from handsynth.synthesis.equations import DesignProblem, batched_equations
from handsynth.synthesis.solvers._batched_lm import BatchedLevenbergMarquardt, Screen
from handsynth.synthesis.solvers._candidates import CandidateSieve, SolutionLog
from handsynth.synthesis.solvers._multistart import MULTISTART_OPTIONS
from handsynth.synthesis.solvers._solution import Solution, SolveOptions, SolveResult, run_result
from handsynth.synthesis.solvers._starts import start_generator

__all__ = [
    "BATCH_SIZE",
    "FIRST_BATCH",
    "batch_target",
    "run_batched_starts",
    "solve_batched",
    "supports_batched",
]

BATCH_SIZE = 32
"""Most starts advanced together."""

FIRST_BATCH = 4
"""Starts advanced together at first (see :func:`batch_target`)."""


def batch_target(n_found: int, n_ended: int) -> int:
    """How many starts to keep in the batch after ``n_found`` solutions and ``n_ended``
    ended starts: :data:`FIRST_BATCH`, doubled by every solution found and one more for
    every start that ended, up to :data:`BATCH_SIZE`.

    A batch costs in proportion to its size at every iteration, and the first converged
    start of a batch needs some 40 iterations whatever its size: a small first batch
    gives the first solution about as soon as the multistart does, a full one the most
    solutions per second once the run goes on.
    """
    return min(BATCH_SIZE, FIRST_BATCH * 2 ** min(n_found, 8) + n_ended)


REFILL_HORIZON = 40
"""No start is begun (while others still run) when fewer than this many iterations, at the
recent pace, are left before the time limit: about what a converging start takes (a
median of 41 on the paper example), so a start begun later would be cut off unfinished."""


def supports_batched(problem: object) -> bool:
    """Whether the method ``"batched"`` takes ``problem`` (it has stacked equations)."""
    return batched_equations(problem) is not None


def solve_batched(problem: DesignProblem, options: SolveOptions) -> SolveResult:
    """The method ``"batched"`` (module docstring)."""
    equations = batched_equations(problem)
    if equations is None:
        raise ValueError("the batched multistart takes a DesignProblem with poses only")
    return run_batched_starts(
        problem, equations, lambda rng: problem.random_start(rng), options, "batched"
    )


def run_batched_starts(
    problem: Any,
    equations: Any,
    start: Callable[[np.random.Generator], np.ndarray],
    options: SolveOptions,
    method: str,
    *,
    screen: Screen | None = None,
) -> SolveResult:
    """Run starts ``start(start_generator(seed, k))`` of ``problem`` through the batched
    Levenberg-Marquardt on ``equations`` (its stacked ``residual`` and ``jacobian``),
    the batch kept full, converged ones sieved (module docstring); ``screen``: the
    batched solver's early screen of every start."""
    solver = BatchedLevenbergMarquardt(
        equations.residual, equations.jacobian, MULTISTART_OPTIONS, screen=screen
    )
    log = SolutionLog(options)
    sieve = CandidateSieve(problem, options.dedup_tolerance, options.known)
    best_residual = float("inf")
    best_point: tuple[float, int, np.ndarray] | None = None
    next_start = options.first_start
    n_ended = 0
    pace = 0.0  # seconds an iteration takes, a running average

    def begun() -> int:
        return next_start - options.first_start

    while not log.done and log.elapsed <= options.time_limit:
        room = batch_target(len(log.solutions), n_ended) - solver.n_live
        if options.max_starts is not None:
            room = min(room, options.max_starts - begun())
        late = log.deadline - time.monotonic() < REFILL_HORIZON * pace
        if room > 0 and (solver.n_live == 0 or not late):
            numbers = range(next_start, next_start + room)
            starts = [start(start_generator(options.seed, k)) for k in numbers]
            solver.add(np.stack(starts), numbers)
            next_start += room
        clock = time.monotonic()
        ended = solver.iterate(log.deadline)
        took = time.monotonic() - clock
        pace = took if pace == 0.0 else 0.8 * pace + 0.2 * took
        if not ended and solver.n_live == 0:
            break
        for number, result in sorted(ended, key=lambda item: item[0]):
            n_ended += 1
            best_residual = min(best_residual, result.max_residual)
            if best_point is None or result.max_residual < best_point[0]:
                best_point = (result.max_residual, int(number), result.x)
            if result.converged and not log.done:
                found = sieve.accept(result.x)
                if found is not None:
                    log.add(*found, int(number))
            best_residual = min(best_residual, sieve.best_residual)
            log.progress(n_ended, best_residual)
    out = run_result(log.solutions, best_residual, begun(), log.elapsed, options, method)
    if log.solutions or best_point is None:
        return out
    variables, residual = sieve.best_fit(best_point[2])
    fit = Solution(variables, residual, start=best_point[1], elapsed=log.elapsed)
    return replace(out, best_fit=fit)
