"""The batched multistart: stacked design equations, Levenberg-Marquardt for many starts at
once, and the method ``"batched"`` (the default for square tasks of frame fingertips at
poses only). Runs are bounded by start budgets, never by time, so no result depends on
the machine's speed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from handsynth.synthesis import (
    DesignProblem,
    DesignVariables,
    random_task,
    resolve_method,
    solve,
    verify,
)
from handsynth.synthesis.equations import batched_equations
from handsynth.synthesis.equations._partial_equations import PartialDesignProblem
from handsynth.synthesis.quality._dedup import DistinctDesigns, design_distance, design_size
from handsynth.synthesis.solvers._batched_lm import (
    BatchedLevenbergMarquardt,
    batched_levenberg_marquardt,
)
from handsynth.synthesis.solvers._batched_multistart import BATCH_SIZE, FIRST_BATCH, batch_target
from handsynth.synthesis.solvers._lm import LMOptions, levenberg_marquardt, single_threaded_blas
from handsynth.synthesis.solvers._multistart import MULTISTART_OPTIONS
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._starts import start_generator
from handsynth.task import load_task
from handsynth.topology import parse_topology

PAPER_TASK = Path(__file__).resolve().parent.parent / "examples" / "paper_example_task.toml"
PAPER = parse_topology("2-(1-(2,2),2)")


@pytest.fixture(scope="module")
def paper() -> DesignProblem:
    return DesignProblem(PAPER, load_task(PAPER_TASK).for_topology(PAPER))


def _starts(problem: DesignProblem, seed: int, numbers: range) -> np.ndarray:
    return np.stack([problem.random_start(start_generator(seed, k)) for k in numbers])


# -- stacked equations ------------------------------------------------------------------


@pytest.mark.parametrize(("notation", "n_poses"), [("2-(1-(2,2),2)", 5), ("1P-(2,R1P)", 4)])
def test_stacked_equations_are_the_single_ones_row_by_row(notation, n_poses):
    topology = parse_topology(notation)
    task, _ = random_task(topology, n_poses, seed=3)
    problem = DesignProblem(topology, task)
    equations = batched_equations(problem)
    assert equations is not None
    x = _starts(problem, 1, range(6))
    x[2] *= 1.7  # off the Plücker quadric: the formulas hold there too
    residuals, jacobians = equations.residual(x), equations.jacobian(x)
    assert residuals.shape == (6, problem.n_residuals)
    assert jacobians.shape == (6, problem.n_residuals, problem.n_unknowns)
    for i in range(6):
        np.testing.assert_allclose(residuals[i], problem.residual(x[i]), rtol=0, atol=1e-13)
        np.testing.assert_allclose(jacobians[i], problem.jacobian(x[i]), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="expected"):
        equations.residual(x[:, :-1])


def test_only_plain_frame_tasks_at_poses_have_stacked_equations(paper):
    topology = parse_topology("3R")
    with_velocity, _ = random_task(topology, 2, velocities=(1,), seed=1)
    point, _ = random_task(topology, 4, seed=0, fingertip_kinds="point")
    ranged = RangedProblem(paper, dict.fromkeys(range(paper.n_joints), (-1.0, 1.0)))
    assert batched_equations(DesignProblem(topology, with_velocity)) is None
    assert batched_equations(PartialDesignProblem(topology, point.for_topology(topology))) is None
    assert batched_equations(ranged) is None
    assert batched_equations(object()) is None
    # and the method hands those to the multistart
    assert resolve_method("batched", ranged) == "multistart"
    assert resolve_method("default", ranged) == "screened"  # square with ranges
    assert resolve_method("default", paper) == resolve_method("batched", paper) == "batched"


# -- batched Levenberg-Marquardt ------------------------------------------------------------


def test_batched_and_single_levenberg_marquardt_agree_start_by_start(paper):
    equations = batched_equations(paper)
    starts = _starts(paper, 0, range(12))
    with single_threaded_blas():
        batched = batched_levenberg_marquardt(
            equations.residual, equations.jacobian, starts, options=MULTISTART_OPTIONS
        )
        single = [
            levenberg_marquardt(paper.residual, paper.jacobian, x, options=MULTISTART_OPTIONS)
            for x in starts
        ]
    assert [b.reason for b in batched] == [s.reason for s in single]
    assert sum(b.converged for b in batched) >= 3  # real roots among them, not only stalls
    for b, s in zip(batched, single, strict=True):
        # the same path up to rounding (which can move the iteration a stall is seen at)
        assert b.cost == pytest.approx(s.cost, rel=1e-4, abs=1e-20)
        if s.converged:
            assert abs(b.n_iterations - s.n_iterations) <= 2
            assert b.max_residual < MULTISTART_OPTIONS.tolerance
            np.testing.assert_allclose(b.x, s.x, rtol=0, atol=1e-8)


def _rosenbrock_residual(x: np.ndarray) -> np.ndarray:
    return np.stack([10.0 * (x[:, 1] - x[:, 0] ** 2), 1.0 - x[:, 0]], axis=1)


def _rosenbrock_jacobian(x: np.ndarray) -> np.ndarray:
    out = np.zeros((x.shape[0], 2, 2))
    out[:, 0, 0] = -20.0 * x[:, 0]
    out[:, 0, 1] = 10.0
    out[:, 1, 0] = -1.0
    return out


def test_a_run_does_not_depend_on_the_runs_beside_it():
    options = LMOptions(tolerance=1e-12, max_iterations=200, geodesic_acceleration=True)
    alone = batched_levenberg_marquardt(
        _rosenbrock_residual, _rosenbrock_jacobian, [[-1.2, 1.0]], options=options
    )[0]
    solver = BatchedLevenbergMarquardt(_rosenbrock_residual, _rosenbrock_jacobian, options)
    solver.add(np.array([[3.0, -2.0], [1.0, 1.0]]), ["far", "at the root"])
    ended = dict(solver.iterate())  # the start at the root ends at once
    assert ended["at the root"].converged and ended["at the root"].n_iterations == 0
    for _ in range(3):
        ended.update(solver.iterate())
    solver.add(np.array([[-1.2, 1.0]]), ["late"])  # joins a batch already running
    while solver.n_live:
        ended.update(solver.iterate())
    late = ended["late"]
    assert late.converged and ended["far"].converged
    np.testing.assert_allclose(late.x, [1.0, 1.0], atol=1e-10)
    assert late.n_iterations == alone.n_iterations and late.reason == alone.reason
    np.testing.assert_allclose(late.x, alone.x, rtol=0, atol=1e-14)


def test_a_nonfinite_start_ends_as_singular():
    solver = BatchedLevenbergMarquardt(_rosenbrock_residual, _rosenbrock_jacobian)
    solver.add(np.array([[np.nan, 0.0]]), [0])
    (tag, result), *rest = solver.iterate()
    assert tag == 0 and result.reason == "singular" and not rest
    with pytest.raises(ValueError, match="tags"):
        solver.add(np.zeros((2, 2)), [1])


# -- the method ---------------------------------------------------------------------------


def test_the_batched_method_finds_the_multistarts_solutions_of_the_paper_example(paper):
    found: list = []
    result = solve(
        paper, method="batched", n_solutions=4, seed=0, time_limit=600.0, callback=found.append
    )
    assert result.status == "solved" and result.method == "batched"
    assert len(result.solutions) == 4 and found == result.solutions
    distinct = DistinctDesigns(np.ones(paper.n_joints, dtype=bool), canonical=paper.canonical)
    for solution in result.solutions:
        assert verify(PAPER, paper.task, solution.variables) < 1e-9
        assert distinct.add(solution.variables)
    # the same starts run one by one by the multistart give the same designs
    last = max(s.start for s in result.solutions)
    plain = solve(
        paper, method="multistart", n_solutions=100, seed=0, time_limit=600.0,
        max_starts=last + 1,
    )  # fmt: skip
    by_start = {s.start: s.variables for s in plain.solutions}
    revolute = np.ones(paper.n_joints, dtype=bool)
    for solution in result.solutions:
        twin = by_start[solution.start]
        assert (
            design_distance(paper.canonical(solution.variables), paper.canonical(twin), revolute)
            < 1e-7
        )


def test_a_resumed_batched_run_goes_on_with_new_starts_and_new_solutions(paper):
    first = solve(paper, method="batched", n_solutions=2, seed=5, time_limit=600.0)
    assert len(first.solutions) == 2
    known = [s.variables for s in first.solutions]
    again = solve(
        paper, method="batched", n_solutions=2, seed=5, time_limit=600.0,
        known=known, first_start=first.n_starts,
    )  # fmt: skip
    assert len(again.solutions) == 2
    assert min(s.start for s in again.solutions) >= first.n_starts
    distinct = DistinctDesigns(np.ones(paper.n_joints, dtype=bool), canonical=paper.canonical)
    assert all(distinct.add(v) for v in known + [s.variables for s in again.solutions])


def test_the_start_budget_bounds_a_batched_run_and_leaves_a_best_fit(paper):
    progress: list[tuple[int, int, float]] = []
    result = solve(
        paper, method="batched", n_solutions=50, seed=2, time_limit=600.0, max_starts=3,
        on_progress=lambda *call: progress.append(call),
    )  # fmt: skip
    assert result.n_starts == 3 and [c[1] for c in progress] == [1, 2, 3]
    assert result.status in ("time_limit", "no_solution") and "start budget" in result.message
    if not result.solutions:
        assert result.best_fit is not None


def test_tasks_the_batched_method_does_not_take_run_the_multistart():
    topology = parse_topology("3R")
    task, _ = random_task(topology, 4, seed=0, fingertip_kinds="point")
    problem = PartialDesignProblem(topology, task.for_topology(topology))
    result = solve(problem, method="batched", seed=0, time_limit=600.0, max_starts=2)
    assert result.method == "multistart"


# -- duplicates found all at once -----------------------------------------------------------


def test_the_stacked_duplicate_search_is_the_pairwise_one():
    rng = np.random.default_rng(7)
    revolute = np.array([True, True, False])
    designs = []
    for _ in range(12):
        axes = rng.normal(size=(3, 6))
        values = rng.uniform(-3, 3, size=(3, 4))
        designs.append(DesignVariables(axes, values, rng.normal(size=(3, 1)), np.zeros((3, 0))))
    distinct = DistinctDesigns(revolute, known=designs[:4])
    for design in designs[4:8]:
        assert distinct.add(design)
    # the same designs written otherwise: a flipped joint, a value moved by 2 pi
    v = designs[5]
    flip = np.array([-1.0, 1.0, 1.0])[:, None]
    values = v.values * flip
    values[1, 2] += 2 * math.pi
    twin = DesignVariables(v.axes * flip, values, v.rates * flip, v.accelerations)
    assert distinct.find(twin) == 5
    near = DesignVariables(v.axes + 1e-4, v.values, v.rates, v.accelerations)
    assert distinct.find(near) is None and distinct.add(near)
    for candidate in [*designs[8:], twin, near]:
        pairwise = next(
            (
                i
                for i, stored in enumerate(distinct.designs)
                if design_distance(candidate, stored, revolute)
                <= 1e-6 * (1 + max(design_size(candidate), design_size(stored)))
            ),
            None,
        )
        assert distinct.find(candidate) == pairwise


def test_the_batch_starts_small_and_fills_as_solutions_come():
    assert batch_target(0, 0) == FIRST_BATCH < BATCH_SIZE
    assert batch_target(1, 0) == 2 * FIRST_BATCH
    assert batch_target(0, 3) == FIRST_BATCH + 3  # every ended start makes room for one more
    assert batch_target(3, 0) == batch_target(0, 10**6) == batch_target(50, 50) == BATCH_SIZE
