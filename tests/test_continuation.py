"""Parameter continuation: screw interpolation, the path tracker, the task homotopy and the
``continuation`` solver method."""

from __future__ import annotations

import json
import math

import numpy as np

from _helpers import run_cli
from handsynth.kinematics import (
    dq_conjugate,
    dq_from_rotation_translation,
    dq_interpolate,
    dq_multiply,
    dq_revolute,
    plucker_line,
)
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
from handsynth.synthesis.solvers._continuation import (
    RANGE_SHARE,
    TaskHomotopy,
    hand_task_data,
    independent_parts,
    start_hand,
    supports_continuation,
)
from handsynth.synthesis.solvers._path_tracking import PathOptions, track_path
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._starts import start_generator
from handsynth.topology import parse_topology

NINETY = requirements_from_dict({"joint_range_deg": 90})
HALF_TURN = (-math.pi / 2, math.pi / 2)


def _same_displacement(a: np.ndarray, b: np.ndarray) -> float:
    return float(min(np.abs(a - b).max(), np.abs(a + b).max()))


def _random_poses(seed: int, n: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return dq_from_rotation_translation(q, rng.normal(size=(n, 3)))


def _problem(notation: str, n_poses: int, seed: int) -> tuple[DesignProblem, RangedProblem]:
    topology = parse_topology(notation)
    task, _ = random_task(topology, n_poses, seed=seed, angle=math.radians(60))
    problem = DesignProblem(topology, task.for_topology(topology))
    return problem, RangedProblem(problem, dict.fromkeys(range(problem.n_joints), HALF_TURN))


# -- screw interpolation -----------------------------------------------------------------


def test_screw_interpolation_runs_from_the_first_to_the_second_displacement():
    a, b = _random_poses(0, 6), _random_poses(1, 6)
    assert np.abs(dq_interpolate(a, b, 0.0) - a).max() < 1e-14
    end = dq_interpolate(a, b, 1.0)
    assert max(_same_displacement(e, f) for e, f in zip(end, b, strict=True)) < 1e-12
    # either sign of b is the same displacement and gives the same path
    assert np.abs(dq_interpolate(a, -b, 0.3) - dq_interpolate(a, b, 0.3)).max() < 1e-14
    middle = dq_interpolate(a, b, 0.5)
    assert np.abs(np.linalg.norm(middle[:, :4], axis=1) - 1.0).max() < 1e-12
    assert np.abs(np.sum(middle[:, :4] * middle[:, 4:], axis=1)).max() < 1e-12
    # the two halves of the way are the same displacement
    first = dq_multiply(dq_conjugate(a), middle)
    second = dq_multiply(dq_conjugate(middle), dq_interpolate(a, b, 1.0))
    assert max(_same_displacement(e, f) for e, f in zip(first, second, strict=True)) < 1e-10


def test_screw_interpolation_of_a_rotation_about_a_line_turns_about_that_line():
    line = plucker_line(np.array([0.0, 0.0, 1.0]), np.array([1.0, 2.0, 0.0]))
    identity = dq_revolute(line, 0.0)
    quarter = dq_interpolate(identity, dq_revolute(line, 1.2), 0.25)
    assert np.abs(quarter - dq_revolute(line, 0.3)).max() < 1e-14


def test_screw_interpolation_of_a_translation_slides_linearly():
    identity = dq_from_rotation_translation(np.array([1.0, 0, 0, 0]), np.zeros(3))
    shift = dq_from_rotation_translation(np.array([1.0, 0, 0, 0]), np.array([2.0, -4.0, 6.0]))
    expected = dq_from_rotation_translation(np.array([1.0, 0, 0, 0]), np.array([0.5, -1.0, 1.5]))
    assert np.abs(dq_interpolate(identity, shift, 0.25) - expected).max() < 1e-15


# -- the path tracker on toy homotopies ------------------------------------------------------


class _Fold:
    """``x^3 - 3x + 2.5 - 5t = 0``: the real path from ``t = 0`` folds back at ``t = 0.9``
    and forward again at ``t = 0.1`` before it reaches ``t = 1``."""

    def residual(self, x: np.ndarray, t: float) -> np.ndarray:
        return np.array([x[0] ** 3 - 3.0 * x[0] + 2.5 - 5.0 * t])

    def jacobian(self, x: np.ndarray, t: float) -> np.ndarray:
        return np.array([[3.0 * x[0] ** 2 - 3.0]])


def test_the_tracker_goes_round_two_turning_points():
    start = min(r.real for r in np.roots([1.0, 0.0, -3.0, 2.5]) if abs(r.imag) < 1e-12)
    path = track_path(_Fold(), np.array([start]))
    assert path.arrived and path.t == 1.0
    assert path.turns == 2
    end = max(r.real for r in np.roots([1.0, 0.0, -3.0, -2.5]) if abs(r.imag) < 1e-12)
    assert abs(path.x[0] - end) < 1e-10
    assert path.residual < 1e-12


class _Blowup(_Fold):
    def residual(self, x: np.ndarray, t: float) -> np.ndarray:
        return np.array([np.nan if t > 0.0 else 0.0])


def test_a_path_that_runs_to_non_finite_numbers_ends_without_an_error():
    path = track_path(_Blowup(), np.array([1.0]))
    assert not path.arrived and path.reason


class _GrowingCircle:
    """``|x|^2 = (1 + t)^2``: one equation, two unknowns (a family at every ``t``)."""

    free_parameters = 1

    def __init__(self, steer: bool = False, floor: float | None = None) -> None:
        if steer:
            self.steer = lambda x: np.array([2.0 * x[0], 0.0])  # push x0 towards 0
        if floor is not None:
            self.left_requirements = lambda x: bool(x[0] > floor)

    def residual(self, x: np.ndarray, t: float) -> np.ndarray:
        return np.array([x @ x - (1.0 + t) ** 2])

    def jacobian(self, x: np.ndarray, t: float) -> np.ndarray:
        return 2.0 * x[None, :]


def test_the_tracker_follows_a_family_with_minimum_norm_steps():
    path = track_path(_GrowingCircle(), np.array([0.6, 0.8]))
    assert path.arrived
    assert abs(np.linalg.norm(path.x) - 2.0) < 1e-12
    # minimum-norm steps move straight out: the direction is kept
    assert np.allclose(path.x / 2.0, [0.6, 0.8], atol=1e-6)


def test_steering_moves_along_the_family_and_a_broken_requirement_ends_the_path():
    steered = track_path(_GrowingCircle(steer=True), np.array([0.6, 0.8]))
    assert steered.arrived and abs(np.linalg.norm(steered.x) - 2.0) < 1e-12
    assert steered.x[0] < 0.5 * 1.2  # pushed towards x0 = 0 along the circle
    # without steering x0 grows to 1.2; refusing x0 > 0.9 collapses the step
    blocked = track_path(
        _GrowingCircle(floor=0.9), np.array([0.6, 0.8]), PathOptions(max_steps=400)
    )
    assert not blocked.arrived
    assert "requirement" in blocked.reason and blocked.x[0] <= 0.9


# -- the task homotopy and start hands ---------------------------------------------------------


def test_start_hands_meet_the_ranges_and_solve_their_own_task():
    problem, ranged = _problem("2-(2,2)", 4, 3)
    hand = start_hand(ranged, start_generator(0, 0))
    assert np.abs(hand.values[:, 1:]).max() <= RANGE_SHARE * math.pi / 2 + 1e-12
    homotopy = TaskHomotopy(ranged, hand_task_data(problem, hand))
    x0 = ranged.pack(hand)
    assert np.abs(homotopy.residual(x0, 0.0)).max() < 1e-12
    # at t = 1 the homotopy is the problem itself
    assert np.array_equal(homotopy.residual(x0, 1.0), ranged.residual(x0))
    # dH/dt by the homotopy against differences of the residual
    t, h = 0.4, 1e-5
    numeric = (homotopy.residual(x0, t + h) - homotopy.residual(x0, t - h)) / (2 * h)
    assert np.abs(homotopy.t_derivative(x0, t) - numeric).max() < 1e-6


def test_continuation_finds_an_in_range_design_of_a_ranged_family_task():
    problem, ranged = _problem("3R", 4, 2)
    assert problem.counts.free_parameters > 0
    runs = [
        solve(ranged, method="continuation", seed=5, time_limit=120, max_starts=20)
        for _ in range(2)
    ]
    result = runs[0]
    assert result.method == "continuation" and result.solutions
    design = result.solutions[0].variables
    assert verify(problem.topology, problem.task, design) < 1e-9
    assert np.abs(design.values[:, 1:]).max() <= math.pi / 2 + 1e-12
    # a fixed seed gives the same design from the same start
    again = runs[1].solutions[0]
    assert again.start == result.solutions[0].start
    assert np.allclose(again.variables.axes, design.axes, atol=1e-12)


def test_the_default_search_of_a_ranged_family_runs_continuation():
    problem, _ = _problem("2-(1-(2,2),2)", 4, 0)
    result = search_designs(problem, NINETY, n_solutions=1, time_limit=120, seed=1)
    assert result.method == "continuation"
    assert result.status == "solved"
    design = result.solutions[0].variables
    assert solution_quality(problem.topology, problem.task, design, NINETY).meets_requirements
    assert verify(problem.topology, problem.task, design) < 1e-9


def test_which_method_default_means():
    family, ranged_family = _problem("3R", 4, 0)
    _, ranged_square = _problem("3R", 5, 0)
    assert resolve_method("default", ranged_family) == "continuation"
    assert resolve_method("default", family) == "multistart"  # no ranges
    assert resolve_method("default", ranged_square) == "screened"
    assert resolve_method("continuation", ranged_square) == "continuation"
    assert "continuation" in METHOD_NAMES


def test_point_fingertip_tasks_are_solved_by_the_multistart():
    topology = parse_topology("3R")
    task, _ = random_task(topology, 4, seed=0, fingertip_kinds="point")
    problem = PartialDesignProblem(topology, task.for_topology(topology))
    assert not supports_continuation(problem)
    result = solve(problem, method="continuation", seed=0, time_limit=30, max_starts=3)
    assert result.method == "multistart"


# -- the command line ---------------------------------------------------------------------------


def test_cli_method_continuation_and_a_bad_method(tmp_path, capsys):
    topology = parse_topology("3R")
    task, _ = random_task(topology, 4, seed=2, angle=math.radians(60))
    task_path = tmp_path / "task.toml"
    save_task(task, task_path)
    out_path = tmp_path / "design.json"
    code, out, _ = run_cli(
        capsys, "synthesize", str(task_path), "--topology", "3R", "--method", "continuation",
        "--joint-range", "90", "--time-limit", "60", "-o", str(out_path),
    )  # fmt: skip
    assert code == 0, out
    design = json.loads(out_path.read_text())
    assert design["run"]["method"] == "continuation"
    assert design["solutions"]
    # the default for a joint range on a task with free parameters
    default_path = tmp_path / "default.json"
    code, out, _ = run_cli(
        capsys, "synthesize", str(task_path), "--topology", "3R", "--joint-range", "90",
        "--time-limit", "60", "-o", str(default_path),
    )  # fmt: skip
    assert code == 0, out
    assert json.loads(default_path.read_text())["run"]["method"] == "continuation"
    code, _, err = run_cli(
        capsys, "synthesize", str(task_path), "--topology", "3R", "--method", "homotopy",
        "-o", str(tmp_path / "other.json"),
    )  # fmt: skip
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "homotopy" in err
    assert not (tmp_path / "other.json").exists()


def test_fingers_that_share_no_joint_are_solved_one_by_one():
    parts = independent_parts(parse_topology("0-(3,3)"))
    assert [(str(topology), edges) for topology, edges in parts] == [("3R", (1,)), ("3R", (2,))]
    assert len(independent_parts(parse_topology("2-(1-(2,2),2)"))) == 1
    problem, ranged = _problem("0-(3,3)", 4, 1)
    result = solve(ranged, method="continuation", seed=0, time_limit=120, max_starts=20)
    assert result.method == "continuation" and result.solutions
    design = result.solutions[0].variables
    assert verify(problem.topology, problem.task, design) < 1e-9
    assert np.abs(design.values[:, 1:]).max() <= math.pi / 2 + 1e-12
