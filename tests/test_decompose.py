"""Staged synthesis: decomposition into tight parts, piece tasks, the staged solver."""

from __future__ import annotations

import numpy as np
import pytest

from handsynth.synthesis import (
    VERIFY_TOLERANCE,
    DesignProblem,
    DesignVariables,
    Stage,
    decomposition,
    describe_decomposition,
    has_decomposition,
    piece_task,
    random_task,
    resolve_method,
    solve,
    verify,
)
from handsynth.topology import parse_topology, subgraph_positions

CASE_3 = "2R-(3R,R-(2R,2R,2R),3R)"
NESTED = "1-(2,1-(2,3))"


def _stages(stage: Stage) -> list[Stage]:
    out = [stage]
    if stage.core is not None:
        out += _stages(stage.core)
    for piece in stage.pieces:
        out += _stages(piece)
    return out


def _joints_of(topology, edges) -> np.ndarray:
    first = np.cumsum([0, *topology.joint_counts])
    return np.array([j for e in edges for j in range(first[e - 1], first[e])], dtype=np.intp)


def _restrict(design: DesignVariables, joints: np.ndarray) -> DesignVariables:
    return DesignVariables(
        design.axes[joints],
        design.values[joints],
        design.rates[joints],
        design.accelerations[joints],
    )


# -- the decomposition ---------------------------------------------------------------------


def test_case_3_splits_into_its_three_fingered_part_and_two_3r_chains():
    topology = parse_topology(CASE_3)
    assert topology.parents == (0, 1, 1, 1, 3, 3, 3)
    stage = decomposition(topology, 5)
    assert stage.is_split and stage.parameters == stage.conditions == 120
    core = stage.core
    assert core is not None and not core.is_split
    assert core.edges == (1, 3, 5, 6, 7)
    assert core.fingertips == (2, 3, 4)  # leaf edges 5, 6, 7
    assert core.notation == "2R-(R-(2R,2R,2R))"
    assert core.parameters == core.conditions == 72
    assert [p.edges for p in stage.pieces] == [(2,), (4,)]
    for piece in stage.pieces:
        assert piece.vertex == 1 and piece.notation == "3R" and not piece.is_split
        assert piece.parameters == piece.conditions == 24
    # the tight part is a subgraph whose own m is the task's
    assert subgraph_positions(topology, core.edges, 3) == 5


def test_a_piece_may_be_split_again():
    stage = decomposition(parse_topology(NESTED), 5)
    assert stage.core is not None and stage.core.edges == (1, 2)
    (piece,) = stage.pieces
    assert piece.vertex == 1 and piece.edges == (3, 4, 5) and piece.is_split
    assert piece.core is not None and piece.core.edges == (3, 4)
    assert [p.edges for p in piece.pieces] == [(5,)]
    assert piece.pieces[0].vertex == 3


@pytest.mark.parametrize(
    ("notation", "m"),
    [("2-(1-(2,2),2)", 5), ("3-(2,2,2)", 5), ("2R-(3R,R-(2R,2R))", 6), ("3R", 5)],
)
def test_trees_without_a_tight_proper_part_are_one_stage(notation, m):
    topology = parse_topology(notation)
    assert not has_decomposition(topology, m)
    stage = decomposition(topology, m)
    assert stage.core is None and stage.pieces == ()
    assert describe_decomposition(topology, m)[-1].strip() == "no tight proper part: solved whole"


@pytest.mark.parametrize(
    ("notation", "m"),
    [(CASE_3, 5), (NESTED, 5), ("0-(3,3,3)", 5), ("0-(3,3-(2,2,2))", 5), ("1-(2,2,3-(2,2))", 5)],
)
def test_every_part_is_square_and_the_parts_partition_their_edges(notation, m):
    topology = parse_topology(notation)
    for stage in _stages(decomposition(topology, m)):
        assert stage.parameters == stage.conditions
        assert stage.topology.n_edges == len(stage.edges)
        if stage.core is None:
            continue
        parts = [stage.core, *stage.pieces]
        edges = sorted(k for part in parts for k in part.edges)
        assert edges == sorted(stage.edges)
        tips = sorted(i for part in parts for i in part.fingertips)
        assert tips == sorted(stage.fingertips)
        known = {stage.vertex, *stage.core.edges}
        assert all(piece.vertex in known for piece in stage.pieces)


def test_the_smallest_tight_part_comes_first():
    # 0-(3,3-(2,2,2)): the lone 3R fingertip is tight and smaller than the palm's part
    stage = decomposition(parse_topology("0-(3,3-(2,2,2))"), 5)
    assert stage.core is not None and stage.core.edges == (1,)
    assert [p.edges for p in stage.pieces] == [(2, 3, 4, 5)]
    assert stage.pieces[0].vertex == 0


def test_describe_decomposition_lists_every_stage():
    lines = describe_decomposition(parse_topology(CASE_3), 5)
    assert lines[0].startswith(f"{CASE_3} for m = 5: 120 conditions, 120 parameters")
    assert "tight part 2R-(R-(2R,2R,2R)): edges 1, 3, 5, 6, 7" in lines[1]
    assert lines[1].endswith("72 x 72")
    assert "piece 3R: edges 2, from vertex 1" in lines[2] and lines[2].endswith("24 x 24")
    assert "piece 3R: edges 4" in lines[3]
    nested = describe_decomposition(parse_topology(NESTED), 5)
    assert len(nested) == 5 and "piece, in stages R-(2R,3R)" in nested[2]


# -- piece tasks --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("n_poses", "velocities", "accelerations"), [(5, (), ()), (3, (1, 3), (1, 2))]
)
def test_piece_task_is_reproduced_by_the_pieces_own_kinematics(n_poses, velocities, accelerations):
    topology = parse_topology(CASE_3)
    task, design = random_task(
        topology, n_poses, velocities=velocities, accelerations=accelerations, seed=7
    )
    stage = decomposition(topology, 5)
    core = stage.core
    assert core is not None
    core_design = _restrict(design, _joints_of(topology, core.edges))
    for piece in stage.pieces:
        sub = piece_task(
            core.topology,
            core_design,
            1,  # vertex 1 of the core topology is the far end of edge 1
            task,
            list(piece.fingertips),
            edges=piece.topology.fingertips,
        )
        piece_design = _restrict(design, _joints_of(topology, piece.edges))
        assert verify(piece.topology, sub, piece_design) < 1e-12
        # pose 1 is unchanged, later poses are not (the wrist moves)
        original = task.poses[list(piece.fingertips)]
        assert np.allclose(sub.poses[:, 0], original[:, 0], atol=1e-14)
        assert not np.allclose(sub.poses[:, 1:], original[:, 1:], atol=1e-3)
        if velocities:
            # without the wrist's motion the piece alone does not produce the twists
            plain = task.velocity_states[1].twists[list(piece.fingertips)]
            assert not np.allclose(sub.velocity_states[1].twists, plain, atol=1e-3)


def test_piece_task_from_the_root_only_selects_fingertips():
    topology = parse_topology("0-(3,3)")
    task, design = random_task(topology, 3, velocities=(2,), accelerations=(1,), seed=2)
    core_top, _ = topology.induced([1])
    sub = piece_task(core_top, _restrict(design, np.arange(3)), 0, task, [1])
    assert np.allclose(sub.poses, task.poses[[1]])
    assert np.allclose(sub.velocity_states[0].twists, task.velocity_states[0].twists[[1]])
    assert np.allclose(
        sub.acceleration_states[0].accelerations, task.acceleration_states[0].accelerations[[1]]
    )


# -- the staged solver --------------------------------------------------------------------


def _problem(notation: str, n_poses: int, seed: int, **kwargs) -> DesignProblem:
    topology = parse_topology(notation)
    task, _ = random_task(topology, n_poses, seed=seed, **kwargs)
    return DesignProblem(topology, task)


def _check_solutions(problem: DesignProblem, result) -> None:
    for solution in result.solutions:
        assert verify(problem.topology, problem.task, solution.variables) < VERIFY_TOLERANCE
        assert solution.residual < VERIFY_TOLERANCE


def test_staged_solver_solves_case_3():
    problem = _problem(CASE_3, 5, seed=3)
    result = solve(problem, time_limit=60.0, seed=3)  # "default" takes the stages
    assert result.status == "solved" and result.method == "staged"
    _check_solutions(problem, result)
    assert "tight part 2R-(R-(2R,2R,2R))" in result.message


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_staged_solver_finds_distinct_solutions_of_a_nested_tree(seed):
    problem = _problem(NESTED, 5, seed=seed)
    result = solve(problem, method="staged", n_solutions=3, time_limit=30.0, seed=seed)
    assert result.status == "solved" and len(result.solutions) == 3
    _check_solutions(problem, result)
    first = problem.canonical(result.solutions[0].variables)
    for other in result.solutions[1:]:
        assert not np.allclose(problem.canonical(other.variables).axes, first.axes, atol=1e-6)


def test_staged_solver_with_velocity_and_acceleration_states():
    problem = _problem(NESTED, 3, seed=1, velocities=(2,), accelerations=(1,))
    assert problem.task.n_conditions == 5
    result = solve(problem, method="staged", time_limit=30.0, seed=1)
    assert result.status == "solved" and result.method == "staged"
    _check_solutions(problem, result)


def test_staged_solver_is_deterministic_for_a_seed():
    runs = [
        solve(_problem(NESTED, 5, seed=5), method="staged", n_solutions=2, time_limit=60.0, seed=11)
        for _ in range(2)
    ]
    assert [len(r.solutions) for r in runs] == [2, 2]
    assert runs[0].n_starts == runs[1].n_starts
    for a, b in zip(runs[0].solutions, runs[1].solutions, strict=True):
        assert a.start == b.start
        assert np.array_equal(a.variables.axes, b.variables.axes)
        assert np.array_equal(a.variables.values, b.variables.values)


def test_a_resumed_staged_run_finds_new_solutions():
    problem = _problem(NESTED, 5, seed=2)
    first = solve(problem, method="staged", time_limit=30.0, seed=2)
    assert first.status == "solved"
    again = solve(
        problem,
        method="staged",
        time_limit=30.0,
        seed=2,
        known=[s.variables for s in first.solutions],
        first_start=first.n_starts,
    )
    assert again.status == "solved"
    assert again.solutions[0].start >= first.n_starts
    a = problem.canonical(first.solutions[0].variables)
    b = problem.canonical(again.solutions[0].variables)
    assert not np.allclose(a.axes, b.axes, atol=1e-6)


def test_without_a_tight_part_staged_is_plain_multistart():
    problem = _problem("2-(1-(2,2),2)", 5, seed=1)
    staged = solve(problem, method="staged", n_solutions=2, time_limit=30.0, seed=4)
    plain = solve(problem, method="multistart", n_solutions=2, time_limit=30.0, seed=4)
    assert staged.method == "multistart" and staged.status == "solved"
    assert [s.start for s in staged.solutions] == [s.start for s in plain.solutions]
    for a, b in zip(staged.solutions, plain.solutions, strict=True):
        assert np.array_equal(a.variables.axes, b.variables.axes)


def test_the_default_method_is_resolved_once_for_the_problem():
    split, whole = _problem(NESTED, 5, seed=1), _problem("2-(1-(2,2),2)", 5, seed=1)
    assert has_decomposition(split.topology, 5) and not has_decomposition(whole.topology, 5)
    assert resolve_method("default", split) == resolve_method("staged", split) == "staged"
    assert resolve_method("staged", whole) == "multistart"  # staged's fallback
    assert resolve_method("default", whole) == "batched"  # square, frames at poses only
    assert resolve_method("ga-lm", split) == "ga-lm"
    result = solve(whole, method="staged", time_limit=30.0, seed=1)
    assert result.status == "solved" and result.method == "multistart"


def test_the_staged_method_reports_progress_of_its_first_tight_part():
    calls: list[tuple[int, int, float]] = []
    problem = _problem(NESTED, 5, seed=4)
    result = solve(
        problem, n_solutions=2, time_limit=30.0, seed=4,
        on_progress=lambda found, starts, best: calls.append((found, starts, best)),
    )  # fmt: skip
    assert result.method == "staged" and result.status == "solved"
    assert calls and calls[-1][:2] == (2, result.n_starts)
    assert calls[-1][2] == result.best_residual < VERIFY_TOLERANCE
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    assert [c[1] for c in calls] == sorted(c[1] for c in calls)
