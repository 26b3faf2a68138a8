"""The ``screened`` solver method: in-range starts, each screened after a few Jacobians."""

from __future__ import annotations

import math

import numpy as np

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
from handsynth.synthesis.solvers._bounded import range_bounds
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._screened import (
    SCREEN_JACOBIANS,
    START_SHARE,
    in_range_start,
    screened_attempt,
)
from handsynth.synthesis.solvers._starts import start_generator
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
