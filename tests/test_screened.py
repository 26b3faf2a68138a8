"""The ``screened`` solver method: in-range starts, each screened after a few Jacobians."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from _helpers import run_cli
from handsynth.synthesis import (
    METHOD_NAMES,
    DesignProblem,
    random_task,
    requirements_from_dict,
    resolve_method,
    save_task,
    search_designs,
    solution_quality,
    solve,
    verify,
)
from handsynth.synthesis.equations._partial_equations import PartialDesignProblem
from handsynth.synthesis.solvers._batched_lm import Screen, batched_levenberg_marquardt
from handsynth.synthesis.solvers._bounded import range_bounds
from handsynth.synthesis.solvers._lm import levenberg_marquardt, single_threaded_blas
from handsynth.synthesis.solvers._multistart import MULTISTART_OPTIONS
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._ranged_batched import stacked_equations
from handsynth.synthesis.solvers._screened import (
    SCREEN_JACOBIANS,
    SCREEN_RATIO,
    START_SHARE,
    in_range_start,
    screened_attempt,
)
from handsynth.synthesis.solvers._solution import SolveOptions
from handsynth.synthesis.solvers._starts import run_starts, start_generator
from handsynth.topology import parse_topology

NINETY = requirements_from_dict({"joint_range_deg": 90})
HALF_TURN = (-math.pi / 2, math.pi / 2)


def _problem(notation: str, n_poses: int, seed: int) -> tuple[DesignProblem, RangedProblem]:
    topology = parse_topology(notation)
    task, _ = random_task(topology, n_poses, seed=seed, angle=math.radians(60))
    problem = DesignProblem(topology, task.for_topology(topology))
    return problem, RangedProblem(problem, dict.fromkeys(range(problem.n_joints), HALF_TURN))


def test_default_is_screened_for_ranged_square_tasks_only():
    square, ranged_square = _problem("2-(1-(2,2),2)", 5, 0)
    _, ranged_family = _problem("2-(1-(2,2),2)", 4, 0)
    assert ranged_square.counts.free_parameters == 0
    assert resolve_method("default", ranged_square) == "screened"
    assert resolve_method("default", square) == "batched"  # no ranges: the batched multistart
    assert resolve_method("default", ranged_family) == "continuation"
    assert resolve_method("screened", square) == "screened"
    assert "screened" in METHOD_NAMES


def test_in_range_starts_lie_in_the_middle_of_the_ranges():
    problem, ranged = _problem("2-(1-(2,2),2)", 5, 0)
    lower, upper = range_bounds(problem, ranged.limits)
    limited = np.isfinite(lower)
    for k in range(5):
        x = ranged.problem.pack(ranged.unpack(in_range_start(ranged, start_generator(1, k))))
        lo, hi = lower[limited], upper[limited]
        ratio = np.abs(x[limited] - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
        assert ratio.max() <= START_SHARE + 1e-12
        assert ratio.max() > 0.5 * START_SHARE  # spread over the share, not stuck at 0


def test_a_start_that_does_not_close_in_stops_at_the_screen():
    _, ranged = _problem("2-(1-(2,2),2)", 5, 0)
    screened = [screened_attempt(ranged, start_generator(1, k), None) for k in range(8)]
    dropped = [k for k, a in enumerate(screened) if a.n_evaluations == SCREEN_JACOBIANS]
    assert dropped, "no start was dropped at the screen"
    for k in dropped:
        assert not screened[k].candidates
        full = screened_attempt(ranged, start_generator(1, k), None, screen=False)
        assert full.n_evaluations > SCREEN_JACOBIANS
    # the starts that passed the screen ran on from where they stood
    assert any(a.n_evaluations > SCREEN_JACOBIANS for a in screened)


def test_screened_finds_an_in_range_design_of_a_ranged_square_task():
    problem, ranged = _problem("3R", 5, 2)
    assert problem.counts.free_parameters == 0
    runs = [
        solve(ranged, method="screened", seed=1, time_limit=120, max_starts=10) for _ in range(2)
    ]
    result = runs[0]
    assert result.method == "screened" and result.solutions
    design = result.solutions[0].variables
    assert verify(problem.topology, problem.task, design) < 1e-9
    assert np.abs(design.values[:, 1:]).max() <= math.pi / 2 + 1e-12
    again = runs[1].solutions[0]
    assert again.start == result.solutions[0].start
    assert np.allclose(again.variables.axes, design.axes, atol=1e-12)


def test_the_default_search_of_a_ranged_square_task_runs_screened(ticking_clock):
    problem, _ = _problem("3R", 5, 2)
    result = search_designs(problem, NINETY, n_solutions=1, time_limit=600, seed=1)
    assert result.method == "screened" and result.status == "solved"
    design = result.solutions[0].variables
    assert solution_quality(problem.topology, problem.task, design, NINETY).meets_requirements
    assert verify(problem.topology, problem.task, design) < 1e-9


def test_cli_method_screened(tmp_path, capsys):
    topology = parse_topology("3R")
    task, _ = random_task(topology, 5, seed=2, angle=math.radians(60))
    path = tmp_path / "task.toml"
    save_task(task, path)
    out = tmp_path / "design.json"
    code, _, err = run_cli(
        capsys,
        "synthesize", str(path), "--topology", "3R", "--method", "screened",
        "--joint-range", "90", "--seed", "1", "--time-limit", "120", "-o", str(out),
    )  # fmt: skip
    assert code == 0, err
    assert '"method": "screened"' in out.read_text()


# -- batched starts -----------------------------------------------------------------------


def test_stacked_ranged_equations_are_the_single_ones_row_by_row():
    problem, _ = _problem("2-(1-(2,2),2)", 5, 0)
    # some joints limited, some not: both kinds of columns
    ranged = RangedProblem(problem, {0: (-1.0, 0.5), 2: HALF_TURN, 5: (-0.2, 1.2)})
    equations = stacked_equations(ranged)
    assert equations is not None
    points = np.stack([ranged.random_start(start_generator(4, k)) for k in range(5)])
    residuals, jacobians = equations.residual(points), equations.jacobian(points)
    assert residuals.shape == (5, problem.n_residuals)
    assert jacobians.shape == (5, problem.n_residuals, problem.n_unknowns)
    for i, x in enumerate(points):
        np.testing.assert_allclose(residuals[i], ranged.residual(x), rtol=0, atol=1e-13)
        np.testing.assert_allclose(jacobians[i], ranged.jacobian(x), rtol=0, atol=1e-12)
    # the chain rule: limited columns differ from the plain Jacobian at the real values
    plain = problem.jacobian(ranged.real(points[0]))
    assert not np.allclose(jacobians[0], plain)
    # a difference quotient of the stacked residual along a limited value's u
    column = int(ranged.problem.unpack(np.arange(1.0, problem.n_unknowns + 1)).values[2, 3]) - 1
    step = np.zeros(problem.n_unknowns)
    step[column] = 1e-6
    quotient = equations.residual(points[:1] + step) - equations.residual(points[:1] - step)
    np.testing.assert_allclose(quotient[0] / 2e-6, jacobians[0, :, column], atol=1e-6)


def test_only_ranged_problems_over_plain_frame_equations_have_stacked_ones():
    topology = parse_topology("3R")
    point, _ = random_task(topology, 4, seed=0, fingertip_kinds="point")
    with_velocity, _ = random_task(topology, 2, velocities=(1,), seed=1)
    for other in (
        PartialDesignProblem(topology, point.for_topology(topology)),
        DesignProblem(topology, with_velocity),
    ):
        assert stacked_equations(RangedProblem(other, {0: HALF_TURN})) is None
    plain, _ = _problem("3R", 5, 2)
    assert stacked_equations(plain) is not None  # the plain problem's own


def test_the_batched_screen_drops_and_goes_on_as_the_single_screened_start():
    _, ranged = _problem("2-(1-(2,2),2)", 5, 0)
    equations = stacked_equations(ranged)
    numbers = range(16)
    starts = np.stack([in_range_start(ranged, start_generator(1, k)) for k in numbers])
    with single_threaded_blas():
        batched = batched_levenberg_marquardt(
            equations.residual,
            equations.jacobian,
            starts,
            options=MULTISTART_OPTIONS,
            screen=Screen(SCREEN_JACOBIANS, SCREEN_RATIO),
        )
        single = [screened_attempt(ranged, start_generator(1, k), None) for k in numbers]
        # the single screen: the first SCREEN_JACOBIANS iterations, then the ratio
        first = [
            levenberg_marquardt(
                ranged.residual,
                ranged.jacobian,
                x,
                options=replace(MULTISTART_OPTIONS, max_iterations=SCREEN_JACOBIANS),
            )
            for x in starts
        ]
    dropped = [
        k
        for k, (f, x) in enumerate(zip(first, starts, strict=True))
        if f.reason == "max_iterations"
        and f.max_residual > SCREEN_RATIO * np.max(np.abs(ranged.residual(x)))
    ]
    assert dropped and len(dropped) < len(numbers)  # some dropped, some went on
    assert [b.reason == "screened" for b in batched] == [k in dropped for k in numbers]
    for b, s in zip(batched, single, strict=True):
        assert b.max_residual == pytest.approx(s.best_residual, rel=1e-6, abs=1e-13)
        if b.reason == "screened":
            assert b.n_iterations == SCREEN_JACOBIANS
    # passed ones ran on past the screen
    assert any(b.n_iterations > SCREEN_JACOBIANS for b in batched)
    # without a screen nothing is dropped
    unscreened = batched_levenberg_marquardt(
        equations.residual, equations.jacobian, starts[:4], options=MULTISTART_OPTIONS
    )
    assert all(b.reason != "screened" for b in unscreened)


def test_batched_screened_finds_the_single_screened_designs_from_the_same_starts():
    _, ranged = _problem("2-(1-(2,2),2)", 5, 3)
    options = SolveOptions(n_solutions=5, time_limit=600.0, seed=1, max_starts=150)
    with single_threaded_blas():
        batched = solve(
            ranged, method="screened", n_solutions=5, seed=1, time_limit=600.0, max_starts=150
        )
        single = run_starts(ranged, screened_attempt, options, "screened")
    assert batched.method == single.method == "screened"
    assert batched.n_starts == single.n_starts == 150
    assert len(single.solutions) >= 2  # the budget meets some in-range designs
    assert [s.start for s in batched.solutions] == [s.start for s in single.solutions]
    for b, s in zip(batched.solutions, single.solutions, strict=True):
        np.testing.assert_allclose(b.variables.axes, s.variables.axes, rtol=0, atol=1e-8)
        np.testing.assert_allclose(b.variables.values, s.variables.values, rtol=0, atol=1e-8)
        assert np.abs(b.variables.values[:, 1:]).max() <= math.pi / 2 + 1e-12
        assert verify(ranged.topology, ranged.task, b.variables) < 1e-9
