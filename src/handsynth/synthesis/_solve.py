"""Solving the design equations: distinct, verified solutions within a time limit.

:func:`solve` runs starts ``k = first_start, first_start + 1, ...`` of a method until
it has ``n_solutions`` new distinct solutions, the time limit passes, or ``max_starts``
starts are spent. Start ``k`` draws all its random numbers from a generator seeded by
``(seed, k)`` (:func:`~handsynth.synthesis._multistart.start_generator`), so the
solutions, their order and their ``start`` numbers depend only on the seed, except
where the time limit cuts a run short. Every candidate a start returns is

1. projected (axes onto the Plücker quadric, revolute values wrapped),
2. checked by :func:`handsynth.synthesis._verify.verify` (all task equations through
   the forward kinematics), and polished by a few Levenberg-Marquardt steps when its
   largest residual is not yet below ``1e-10``; it is kept only below
   :data:`VERIFY_TOLERANCE` (``1e-9``),
3. compared with the solutions found so far and with ``known`` (the same hand with an
   axis flipped and its values negated, or revolute values shifted by ``2 pi``, is the
   same solution: :mod:`handsynth.synthesis._dedup`).

Methods
-------
``"ga-lm"``
    The paper's solver: a genetic algorithm over a MINPACK Levenberg-Marquardt local
    stage (:mod:`handsynth.synthesis._ga`); one GA run per start.
``"multistart"``
    One Levenberg-Marquardt solve per random start, a start abandoned as soon as it
    stalls (:mod:`handsynth.synthesis._multistart`).
``"staged"``
    The tree solved part by part: its smallest tight part (a square subsystem of the
    design equations) first, then the subtrees hanging from it for each of its
    solutions (:mod:`handsynth.synthesis._decompose`); ``"multistart"`` when the tree
    has no tight proper part.
``"default"``
    The fastest method on the benchmarks (``benchmarks/bench_synthesis.py``;
    figures in ``docs/performance.md``): ``"staged"`` when the tree has a tight proper
    part for the task, ``"multistart"`` otherwise.

A problem is any object with the interface of ``DesignProblem``: ``n_unknowns``,
``residual(x)``, ``jacobian(x)``, ``project(x)``, ``random_start(rng)``,
``pack(variables)``, ``unpack(x)``, ``canonical(variables)``, and ``topology`` /
``task`` for the verification. A problem without ``topology`` and ``task`` is verified
by the largest absolute value of its own residual.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from handsynth.errors import InputError
from handsynth.synthesis._dedup import DEFAULT_TOLERANCE, DistinctDesigns
from handsynth.synthesis._ga import ga_attempt
from handsynth.synthesis._lm import LMOptions, levenberg_marquardt, single_threaded_blas
from handsynth.synthesis._multistart import Attempt, multistart_attempt, start_generator

VERIFY_TOLERANCE = 1e-9
"""Largest task-equation residual of a reported solution."""

POLISH_TARGET = 1e-10
"""Residual below which a candidate is not polished further."""

DEFAULT_METHOD = "multistart"

STAGED_METHOD = "staged"
"""Solved by :func:`handsynth.synthesis._decompose.solve_staged`, not by attempts."""

_POLISH_OPTIONS = LMOptions(
    tolerance=1e-13, max_iterations=6, stall_window=10**6, initial_damping=1e-9
)

AttemptFunction = Callable[[Any, np.random.Generator, float | None], Attempt]

METHODS: dict[str, AttemptFunction] = {
    "multistart": multistart_attempt,
    "ga-lm": ga_attempt,
}


@dataclass(frozen=True)
class Solution:
    """One verified distinct solution.

    Attributes
    ----------
    variables : DesignVariables
        The design (axes at the reference pose, joint values at every pose, rates and
        accelerations), in the form the problem's ``project`` leaves it.
    residual : float
        Largest residual of the task equations, from the verifier.
    elapsed : float
        Seconds from the start of :func:`solve` until it was found.
    start : int
        Number of the start that found it (``(seed, start)`` reproduces it).
    """

    variables: Any
    residual: float
    elapsed: float
    start: int


@dataclass(frozen=True)
class SolveResult:
    """Outcome of :func:`solve`.

    Attributes
    ----------
    solutions : list of Solution
        New distinct solutions in the order they were found (``known`` ones excluded).
    best_residual : float
        Smallest largest-residual reached by any start (0-ish when solved).
    n_starts : int
        Starts run in this call; a resumed run continues at
        ``first_start + n_starts``.
    elapsed : float
        Seconds spent.
    status : str
        ``"solved"`` (``n_solutions`` found), ``"time_limit"`` (some found, the time
        limit or the start budget ended the run) or ``"no_solution"`` (none found).
    message : str
        One line for the user.
    method : str
        The method that ran (``"default"`` resolved to its name).
    best_fit : Solution or None
        When no solution was found: the point of smallest residual any start reached,
        projected and polished, with its verified residual (a least-squares best fit, as
        for an overconstrained task solved with ``force``); ``None`` otherwise.
    """

    solutions: list[Solution]
    best_residual: float
    n_starts: int
    elapsed: float
    status: str
    message: str
    method: str
    best_fit: Solution | None = None


def resolve_method(method: str) -> str:
    """The name of the method ``method`` stands for; InputError for an unknown one."""
    name = DEFAULT_METHOD if method == "default" else method
    if name not in METHODS and name != STAGED_METHOD:
        known = ", ".join(["default", *sorted([*METHODS, STAGED_METHOD])])
        raise InputError(f"unknown synthesis method {method!r} (choose one of {known})")
    return name


def check_run_arguments(n_solutions: int, time_limit: float, first_start: int) -> None:
    """InputError for a run that asks for no solution, no time or a negative start."""
    if n_solutions < 1:
        raise InputError(f"n_solutions must be at least 1, got {n_solutions}")
    if not time_limit > 0:
        raise InputError(f"time_limit must be positive, got {time_limit}")
    if first_start < 0:
        raise InputError(f"first_start must be non-negative, got {first_start}")


def _verifier(problem: Any) -> Callable[[Any], float]:
    """``DesignVariables -> largest task residual`` for this problem."""
    topology = getattr(problem, "topology", None)
    task = getattr(problem, "task", None)
    if topology is not None and task is not None:
        from handsynth.synthesis._verify import verify

        return lambda variables: float(verify(topology, task, variables))
    return lambda variables: float(np.max(np.abs(problem.residual(problem.pack(variables)))))


def _revolute_mask(problem: Any, n_joints: int) -> np.ndarray:
    """Joint types in joint order from the problem's topology (all R without one)."""
    topology = getattr(problem, "topology", None)
    if topology is None:
        return np.ones(n_joints, dtype=bool)
    types = "".join(topology.joints)
    return np.array([t == "R" for t in types], dtype=bool)


def polish(
    problem: Any,
    x: np.ndarray,
    verify: Callable[[Any], float],
    *,
    rounds: int = 3,
) -> tuple[np.ndarray, float]:
    """Project ``x`` and refine it until the verifier's residual is below POLISH_TARGET.

    Returns the best point and its verified residual (which may still be above
    :data:`VERIFY_TOLERANCE` when the point is not near a root).
    """
    x = problem.project(np.asarray(x, dtype=float))
    best_x, best = x, verify(problem.unpack(x))
    for _ in range(rounds):
        if best < POLISH_TARGET:
            break
        result = levenberg_marquardt(
            problem.residual,
            problem.jacobian,
            best_x,
            options=_POLISH_OPTIONS,
            project=problem.project,
        )
        value = verify(problem.unpack(result.x))
        if value >= best:
            break
        best_x, best = result.x, value
    return best_x, best


def solve(
    problem: Any,
    *,
    method: str = "default",
    n_solutions: int = 1,
    time_limit: float = 60.0,
    seed: int = 0,
    callback: Callable[[Solution], object] | None = None,
    known: Iterable[Any] = (),
    first_start: int = 0,
    progress: Any = None,
    max_starts: int | None = None,
    dedup_tolerance: float = DEFAULT_TOLERANCE,
) -> SolveResult:
    """Find ``n_solutions`` new distinct verified solutions of a design problem.

    Parameters
    ----------
    problem : DesignProblem
        The design equations (see the module docstring for the interface).
    method : str
        ``"default"``, ``"multistart"``, ``"staged"`` or ``"ga-lm"``.
    n_solutions : int
        New distinct solutions wanted; ``known`` ones do not count.
    time_limit : float
        Seconds; the run stops at the first check after it (checks come between
        Levenberg-Marquardt iterations, so the overshoot is one iteration).
    seed : int
        Seed of the start generators.
    callback : callable, optional
        Called with each new :class:`Solution` as soon as it is verified.
    known : iterable of DesignVariables
        Solutions found before (a resumed run); a start that finds one again is not
        reported.
    first_start : int
        Number of the first start (a resumed run continues where the last one ended).
    progress : ProgressBar, optional
        Its count is set to the number of solutions found, its postfix to the starts
        run and the best residual.
    max_starts : int, optional
        Stop after this many starts (default: only the time limit stops the run).
    dedup_tolerance : float
        Relative tolerance for two solutions to be the same.

    Returns
    -------
    SolveResult
    """
    name = resolve_method(method)
    if method in ("default", STAGED_METHOD):
        # the staged solver is the plain multi-start when the tree has no tight part
        from handsynth.synthesis._decompose import solve_staged

        return solve_staged(
            problem,
            n_solutions=n_solutions,
            time_limit=time_limit,
            seed=seed,
            callback=callback,
            known=known,
            first_start=first_start,
            progress=progress,
            max_starts=max_starts,
            dedup_tolerance=dedup_tolerance,
        )
    with single_threaded_blas():
        return _solve(
            problem,
            name,
            n_solutions,
            time_limit,
            seed,
            callback,
            known,
            first_start,
            progress,
            max_starts,
            dedup_tolerance,
        )


def _solve(
    problem: Any,
    name: str,
    n_solutions: int,
    time_limit: float,
    seed: int,
    callback: Callable[[Solution], object] | None,
    known: Iterable[Any],
    first_start: int,
    progress: Any,
    max_starts: int | None,
    dedup_tolerance: float,
) -> SolveResult:
    check_run_arguments(n_solutions, time_limit, first_start)
    attempt_function = METHODS[name]
    started = time.monotonic()
    deadline = started + float(time_limit)
    verify = _verifier(problem)
    probe = problem.unpack(np.zeros(problem.n_unknowns))
    n_joints = np.asarray(probe.axes).shape[0]
    distinct = DistinctDesigns(
        _revolute_mask(problem, n_joints),
        canonical=problem.canonical,
        tolerance=dedup_tolerance,
        known=known,
    )
    solutions: list[Solution] = []
    best_residual = float("inf")
    best_point: tuple[float, int, np.ndarray] | None = None
    start = first_start
    n_starts = 0
    while len(solutions) < n_solutions:
        if time.monotonic() > deadline or (max_starts is not None and n_starts >= max_starts):
            break
        attempt = attempt_function(problem, start_generator(seed, start), deadline)
        n_starts += 1
        best_residual = min(best_residual, attempt.best_residual)
        if attempt.best_x is not None and (
            best_point is None or attempt.best_residual < best_point[0]
        ):
            best_point = (attempt.best_residual, start, attempt.best_x)
        for candidate in attempt.candidates:
            x, residual = polish(problem, candidate, verify)
            best_residual = min(best_residual, residual)
            if residual >= VERIFY_TOLERANCE:
                continue
            variables = problem.unpack(x)
            if not distinct.add(variables):
                continue
            solution = Solution(variables, residual, time.monotonic() - started, start)
            solutions.append(solution)
            if callback is not None:
                callback(solution)
            if len(solutions) >= n_solutions:
                break
        start += 1
        if progress is not None:
            progress.set(
                len(solutions), postfix=f"starts {n_starts}, best residual {best_residual:.1e}"
            )
    elapsed = time.monotonic() - started
    result = _result(solutions, best_residual, n_starts, elapsed, n_solutions, name, max_starts)
    if solutions or best_point is None:
        return result
    x, residual = polish(problem, best_point[2], verify)
    fit = Solution(problem.unpack(x), residual, time.monotonic() - started, best_point[1])
    return replace(result, best_fit=fit)


def _result(
    solutions: Sequence[Solution],
    best_residual: float,
    n_starts: int,
    elapsed: float,
    n_solutions: int,
    method: str,
    max_starts: int | None,
) -> SolveResult:
    limit = "start budget" if max_starts is not None and n_starts >= max_starts else "time limit"
    if len(solutions) >= n_solutions:
        status = "solved"
        message = f"{len(solutions)} distinct solution(s) in {elapsed:.2f} s, {n_starts} starts"
    elif solutions:
        status = "time_limit"
        message = (
            f"{len(solutions)} of {n_solutions} distinct solutions before the {limit} "
            f"({elapsed:.2f} s, {n_starts} starts)"
        )
    else:
        status = "no_solution"
        message = (
            f"no solution within the {limit} ({elapsed:.2f} s, {n_starts} starts); "
            f"best residual {best_residual:.3g}"
        )
    return SolveResult(list(solutions), best_residual, n_starts, elapsed, status, message, method)
