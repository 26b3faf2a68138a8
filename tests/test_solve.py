"""Dimensional-synthesis solvers: LM, multi-start, GA-LM, dedup, status, time limits."""

from __future__ import annotations

import numpy as np
import pytest

from handsynth.errors import InputError
from handsynth.synthesis import (
    VERIFY_TOLERANCE,
    DesignProblem,
    DesignVariables,
    random_task,
    solve,
    verify,
)
from handsynth.synthesis.quality._dedup import DistinctDesigns, design_distance
from handsynth.synthesis.solvers._lm import LMOptions, levenberg_marquardt, single_threaded_blas
from handsynth.synthesis.solvers._starts import start_generator
from handsynth.synthesis.solvers._varpro import rate_refit
from handsynth.topology import parse_topology


def _problem(notation: str, n_poses: int, seed: int, **kwargs) -> DesignProblem:
    topology = parse_topology(notation)
    task, _ = random_task(topology, n_poses, seed=seed, **kwargs)
    return DesignProblem(topology, task)


# -- the local solver on a small generic system -------------------------------------------


def _circle_line(x: np.ndarray) -> np.ndarray:
    return np.array([x[0] ** 2 + x[1] ** 2 - 4.0, x[0] - x[1], 0.5 * (x[0] - x[1])])


def _circle_line_jacobian(x: np.ndarray) -> np.ndarray:
    return np.array([[2 * x[0], 2 * x[1]], [1.0, -1.0], [0.5, -0.5]])


def test_levenberg_marquardt_solves_a_small_overdetermined_system():
    result = levenberg_marquardt(_circle_line, _circle_line_jacobian, np.array([3.0, 0.5]))
    assert result.converged
    assert np.allclose(result.x, [np.sqrt(2.0), np.sqrt(2.0)], atol=1e-10)
    assert result.max_residual < 1e-12


def test_levenberg_marquardt_reports_a_stall_at_a_nonzero_minimum():
    # x^2 + 1 = 0 has no real root: the run must end, not spin.
    result = levenberg_marquardt(
        lambda x: np.array([x[0] ** 2 + 1.0]),
        lambda x: np.array([[2.0 * x[0]]]),
        np.array([2.0]),
        options=LMOptions(max_iterations=500),
    )
    assert not result.converged
    assert result.reason in {"stalled", "max_iterations"}
    assert result.max_residual >= 1.0 - 1e-9


def test_levenberg_marquardt_moves_only_free_unknowns():
    free = np.array([True, False])
    result = levenberg_marquardt(
        _circle_line, _circle_line_jacobian, np.array([3.0, 1.0]), free=free
    )
    assert result.x[1] == 1.0


def _rosenbrock(x: np.ndarray) -> np.ndarray:
    return np.array([10.0 * (x[1] - x[0] ** 2), 1.0 - x[0]])


def _rosenbrock_jacobian(x: np.ndarray) -> np.ndarray:
    return np.array([[-20.0 * x[0], 10.0], [-1.0, 0.0]])


@pytest.mark.parametrize("x0", [[-1.2, 1.0], [-2.0, 3.0], [3.0, -2.0]])
def test_geodesic_acceleration_follows_a_curved_valley_in_fewer_steps(x0):
    plain = LMOptions(max_iterations=500, stall_window=10**6)
    geodesic = LMOptions(max_iterations=500, stall_window=10**6, geodesic_acceleration=True)
    runs = [
        levenberg_marquardt(_rosenbrock, _rosenbrock_jacobian, np.array(x0), options=options)
        for options in (plain, geodesic)
    ]
    for result in runs:
        assert result.converged
        assert np.allclose(result.x, [1.0, 1.0], atol=1e-10)
    assert runs[1].n_iterations < runs[0].n_iterations


def test_single_threaded_blas_leaves_results_unchanged():
    a = np.random.default_rng(0).normal(size=(60, 60))
    with single_threaded_blas():
        inside = a @ a
    assert np.allclose(inside, a @ a)


# -- rates by least squares ---------------------------------------------------------------


def test_rate_refit_recovers_the_rates_of_a_design():
    topology = parse_topology("3-(2,2,2)")
    task, design = random_task(topology, 3, velocities=(1, 2), seed=4)
    problem = DesignProblem(topology, task)
    refit = rate_refit(problem)
    assert refit is not None
    x = problem.pack(design)
    wrong = x.copy()
    wrong[problem._rate_cols] += np.random.default_rng(0).normal(size=problem._rate_cols.shape)
    assert np.abs(problem.residual(wrong)).max() > 1e-2
    fitted = refit(wrong)
    assert np.allclose(fitted, x, atol=1e-9)
    assert np.abs(problem.residual(fitted)).max() < 1e-10
    # elsewhere the rates are the least-squares solution: the twist rows are orthogonal
    # to the rate columns of the Jacobian
    y = refit(problem.random_start(np.random.default_rng(3)))
    jac, res = problem.jacobian(y), problem.residual(y)
    rate_columns = problem._rate_cols.ravel()
    gradient = jac[:, rate_columns].T @ res
    assert np.abs(gradient).max() < 1e-10 * max(1.0, np.abs(jac[:, rate_columns]).max())
    assert np.array_equal(
        np.delete(y, rate_columns),
        np.delete(problem.random_start(np.random.default_rng(3)), rate_columns),
    )


def test_rate_refit_is_none_without_velocities_or_with_accelerations():
    assert rate_refit(_problem("2-(1,1)", 3, seed=1)) is None
    assert rate_refit(_problem("2-(1,1)", 2, seed=1, velocities=(1,), accelerations=(1,))) is None
    assert rate_refit(object()) is None


# -- dedup ----------------------------------------------------------------------------------


def test_dedup_recognises_flipped_and_wrapped_variants():
    problem = _problem("2-(1,1)", 3, seed=4)
    _, design = random_task(problem.topology, 3, seed=4)
    axes = design.axes.copy()
    values = design.values.copy()
    axes[1] *= -1.0  # joint 2 flipped, its values negated
    values[1] *= -1.0
    values[2, 1:] += 2.0 * np.pi  # joint 3 wrapped
    values[0, 2] -= 4.0 * np.pi
    variant = DesignVariables(axes, values, design.rates, design.accelerations)
    assert verify(problem.topology, problem.task, variant) < 1e-12
    designs = DistinctDesigns([True] * 4, canonical=problem.canonical)
    assert designs.add(design)
    assert not designs.add(variant)
    other = DesignVariables(design.axes, design.values + 1e-3, design.rates, design.accelerations)
    assert designs.add(other)
    assert len(designs) == 2


def test_design_distance_ignores_prismatic_moments():
    axes = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0]])
    values = np.array([[0.0, 0.3], [0.0, 0.2]])
    a = DesignVariables(axes, values)
    moved = axes.copy()
    moved[1, 3:] = [1.0, 0.0, 2.0]
    b = DesignVariables(moved, values)
    assert design_distance(a, b, [True, False]) == 0.0
    assert design_distance(a, b, [True, True]) == 2.0


# -- solve -----------------------------------------------------------------------------------


def test_a_tiny_problem_is_solved_and_verified():
    problem = _problem("2", 3, seed=1)
    result = solve(problem, n_solutions=1, time_limit=20.0, seed=0)
    assert result.status == "solved"
    assert len(result.solutions) == 1
    solution = result.solutions[0]
    assert solution.residual < VERIFY_TOLERANCE
    assert verify(problem.topology, problem.task, solution.variables) < VERIFY_TOLERANCE
    assert result.method == "batched"  # the default for a square task at poses only


def test_same_seed_same_solutions():
    problem = _problem("2-(1,1)", 3, seed=2)
    first = solve(problem, n_solutions=2, time_limit=30.0, seed=7, max_starts=60)
    second = solve(problem, n_solutions=2, time_limit=30.0, seed=7, max_starts=60)
    assert [s.start for s in first.solutions] == [s.start for s in second.solutions]
    assert len(first.solutions) >= 1
    for a, b in zip(first.solutions, second.solutions, strict=True):
        assert np.array_equal(a.variables.axes, b.variables.axes)
        assert np.array_equal(a.variables.values, b.variables.values)


def test_start_generators_depend_on_seed_and_start_only():
    a = start_generator(3, 5).random(4)
    assert np.array_equal(a, start_generator(3, 5).random(4))
    assert not np.array_equal(a, start_generator(3, 6).random(4))
    assert not np.array_equal(a, start_generator(4, 5).random(4))
    assert not np.array_equal(start_generator(0, 0).random(4), np.random.default_rng(0).random(4))


def test_resumed_run_skips_known_solutions_and_calls_back():
    problem = _problem("2", 3, seed=1)
    first = solve(problem, n_solutions=1, time_limit=20.0, seed=0)
    found = []
    second = solve(
        problem,
        n_solutions=1,
        time_limit=5.0,
        seed=0,
        known=[first.solutions[0].variables],
        first_start=0,
        callback=found.append,
    )
    for solution in second.solutions:
        assert (
            design_distance(
                problem.canonical(solution.variables),
                problem.canonical(first.solutions[0].variables),
                [True, True],
            )
            > 1e-3
        )
    assert found == second.solutions


def test_rr_chain_through_three_poses_has_exactly_two_solutions(ticking_clock):
    problem = _problem("2", 3, seed=5)
    result = solve(problem, n_solutions=3, time_limit=4.0, seed=0)
    assert len(result.solutions) == 2
    assert result.status == "time_limit"
    assert 4.0 <= result.elapsed < 4.01


def _twist_and_distance(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(sin alpha, a)``: twist angle sine and common-normal length of two lines."""
    cross = np.linalg.norm(np.cross(a[:3], b[:3]))
    reciprocal = abs(a[:3] @ b[3:] + b[:3] @ a[3:])
    return float(cross), float(reciprocal / cross)


def test_the_two_rr_solutions_form_a_bennett_linkage():
    problem = _problem("2", 3, seed=5)
    result = solve(problem, n_solutions=2, time_limit=20.0, seed=0)
    assert result.status == "solved"
    (a1, a2), (b1, b2) = (s.variables.axes for s in result.solutions)
    # loop A1 - A2 - B2 - B1 - A1 at the reference pose: opposite links equal
    crank_a = _twist_and_distance(a1, a2)
    crank_b = _twist_and_distance(b1, b2)
    ground = _twist_and_distance(a1, b1)
    coupler = _twist_and_distance(a2, b2)
    assert np.allclose(crank_a, crank_b, rtol=1e-6)
    assert np.allclose(ground, coupler, rtol=1e-6)
    assert crank_a[1] / crank_a[0] == pytest.approx(ground[1] / ground[0], rel=1e-6)


@pytest.mark.parametrize(
    ("notation", "n_poses"),
    [("0-(2,2)", 3), ("2-(1,1)", 3), ("1-(1,2)", 3), ("0-(3,3,3)", 5), ("2-(1-(2,2),2)", 5)],
)
def test_random_tasks_of_sample_topologies_are_solved(notation, n_poses):
    problem = _problem(notation, n_poses, seed=11)
    result = solve(problem, n_solutions=1, time_limit=30.0, seed=1)
    assert result.status == "solved", result.message
    assert verify(problem.topology, problem.task, result.solutions[0].variables) < 1e-9


def test_three_fingers_with_velocity_states_are_solved_quickly():
    # the 72 x 72 system of 3-(2,2,2) with 3 poses and 2 velocity states at pose 1
    problem = _problem("3-(2,2,2)", 3, seed=3, velocities=(1, 1))
    result = solve(problem, n_solutions=1, time_limit=20.0, seed=3)
    assert result.status == "solved", result.message
    assert verify(problem.topology, problem.task, result.solutions[0].variables) < 1e-9
    assert result.n_starts <= 40
    again = solve(problem, n_solutions=1, time_limit=20.0, seed=3)
    assert again.solutions[0].start == result.solutions[0].start
    assert np.array_equal(again.solutions[0].variables.axes, result.solutions[0].variables.axes)
    assert np.array_equal(again.solutions[0].variables.rates, result.solutions[0].variables.rates)


def test_ga_lm_solves_a_small_problem():
    problem = _problem("2-(1,1)", 3, seed=3)
    result = solve(problem, method="ga-lm", n_solutions=1, time_limit=30.0, seed=0)
    assert result.status == "solved"
    assert result.method == "ga-lm"
    assert result.solutions[0].residual < VERIFY_TOLERANCE


def test_impossible_task_ends_with_no_solution_within_its_time_limit(ticking_clock):
    # a single revolute joint cannot reach three poses of a random two-joint hand
    rr = parse_topology("2")
    task, _ = random_task(rr, 3, seed=8)
    problem = DesignProblem(parse_topology("1"), task.for_topology(parse_topology("1")))
    result = solve(problem, n_solutions=1, time_limit=1.0, seed=0)
    assert 1.0 <= result.elapsed < 1.01 and ticking_clock.now < 1.01
    assert result.status == "no_solution"
    assert result.solutions == []
    assert result.best_residual > 1e-3
    assert "best residual" in result.message


@pytest.mark.parametrize("method", ["default", "ga-lm"])
def test_time_limit_is_respected(method, ticking_clock):
    problem = _problem("2-(1-(2,2),2)", 5, seed=2)
    result = solve(problem, method=method, n_solutions=10_000, time_limit=0.5, seed=0)
    assert 0.5 <= result.elapsed < 0.51 and ticking_clock.now < 0.51
    assert result.status in {"time_limit", "no_solution"}


@pytest.mark.parametrize("method", ["multistart", "batched"])
def test_progress_is_reported(method):
    calls: list[tuple[int, int, float]] = []

    def on_progress(found: int, starts: int, best_residual: float) -> None:
        calls.append((found, starts, best_residual))

    problem = _problem("2", 3, seed=1)
    result = solve(
        problem, method=method, n_solutions=1, time_limit=20.0, on_progress=on_progress
    )
    # once per start that ended; the batched run also counts the starts it had begun
    # when it stopped (a resumed run begins after them)
    assert [c[1] for c in calls] == list(range(1, len(calls) + 1))
    if method == "multistart":
        assert len(calls) == result.n_starts
    else:
        assert 1 <= len(calls) <= result.n_starts
    assert calls[-1][0] == 1
    assert calls[-1][2] == result.best_residual < VERIFY_TOLERANCE


def test_bad_arguments_raise_input_errors():
    problem = _problem("2", 3, seed=1)
    with pytest.raises(InputError, match="method"):
        solve(problem, method="simplex")
    with pytest.raises(InputError, match="n_solutions"):
        solve(problem, n_solutions=0)
    with pytest.raises(InputError, match="time_limit"):
        solve(problem, time_limit=0.0)
