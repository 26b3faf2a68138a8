"""Structured fingers fitted one by one (``handsynth.synthesis.solvers._structured_parts``):
each finger's own structure, the rotation-first start, structured hands of independent
fingers above their structured m, and the real four-fingered hand's structured task.

Every fit is seeded; the searches run under the ticking clock (each reading of the
clock 1 ms), so no time limit depends on the machine."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from handsynth.kinematics import HandKinematics
from handsynth.sources import read_hand_model
from handsynth.synthesis import (
    VERIFY_TOLERANCE,
    AxisStructure,
    design_problem,
    load_task,
    random_task,
    solve,
    synthesize,
    verify,
)
from handsynth.synthesis.equations import StructuredProblem
from handsynth.synthesis.solvers._family_parts import finger_parts
from handsynth.synthesis.solvers._plan import pose1_limits
from handsynth.synthesis.solvers._starts import start_generator
from handsynth.synthesis.solvers._structured_parts import (
    STRUCTURE_TOLERANCE,
    _chain,
    _fit_rotations,
    _relative_rotations,
    by_structured_fingers,
    finger_structure,
    structured_designs,
    structured_fit,
)
from handsynth.topology import parse_topology

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FINGER = AxisStructure(finger=((1, "abduction-flexion"),))
TWO_FINGERS = AxisStructure(finger=((1, "abduction-flexion"), (2, "abduction-flexion")))


def _sine(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    return float(np.linalg.norm(np.cross(a, b)))


def _line_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between two lines (unit Plücker coordinates)."""
    pa, pb = np.cross(a[:3], a[3:]), np.cross(b[:3], b[3:])
    normal = np.cross(a[:3], b[:3])
    if np.linalg.norm(normal) < 1e-9:
        return float(np.linalg.norm(np.cross(pb - pa, a[:3])))
    return abs(float((pb - pa) @ normal)) / float(np.linalg.norm(normal))


def test_a_fingers_structure_is_the_hands_under_the_fingers_joint_names():
    topology = parse_topology("0-(4,3)")
    structure = AxisStructure(
        finger=((2, "abduction-flexion"),),
        parallel=(("edge1_joint3", "edge1_joint4"),),
        direction=(("edge2_joint1", (0.0, 0.0, 1.0)),),
    )
    task, _ = random_task(topology, 3, seed=1, structure=structure)
    problem = design_problem(topology, task)
    parts = finger_parts(problem.base, {})
    kin = HandKinematics(topology)
    first, second = (
        finger_structure(structure, kin, p.joints, p.problem.kinematics) for p in parts
    )
    assert first == AxisStructure(parallel=(("edge1_joint3", "edge1_joint4"),))
    assert second == AxisStructure(
        finger=((1, "abduction-flexion"),), direction=(("edge1_joint1", (0.0, 0.0, 1.0)),)
    )
    assert by_structured_fingers(problem)
    # a set across two fingers ties them: not split
    tied = AxisStructure(parallel=(("edge1_joint1", "edge2_joint1"),))
    assert finger_structure(tied, kin, parts[0].joints, parts[0].problem.kinematics) is None
    task, _ = random_task(topology, 3, seed=1, structure=tied)
    assert not by_structured_fingers(design_problem(topology, task))


def test_the_rotation_fit_finds_the_abduction_and_flexion_directions():
    topology = parse_topology("4")
    task, design = random_task(topology, 9, seed=5, structure=FINGER)
    problem = design_problem(topology, task)
    chain = _chain(problem)
    assert chain.runs == ((0,), (1, 2, 3))
    rng = np.random.default_rng(0)
    directions, phi, worst = _fit_rotations(
        chain, _relative_rotations(problem), rng.normal(size=(2, 3)), rng
    )
    assert worst < 1e-12
    assert _sine(directions[0], design.axes[0, :3]) < 1e-9  # abduction
    assert _sine(directions[1], design.axes[1, :3]) < 1e-9  # flexion
    # the run angles are the abduction values and the flexion values' sums (up to sign)
    sign = np.sign(directions[0] @ design.axes[0, :3])
    assert np.allclose(sign * phi[:, 0], design.values[0, 1:], atol=1e-9)


@pytest.mark.parametrize("m", [3, 9])  # its own m, and far above it (rank 37 of 48)
def test_structured_fits_of_a_planar_finger_are_exact_and_structured(m):
    topology = parse_topology("4")
    task, _ = random_task(topology, m, seed=5, structure=FINGER)
    problem = design_problem(topology, task)
    exact = 0
    for k in range(6):
        fit = structured_fit(problem, {}, start_generator(0, k))
        variables = problem.unpack(fit.x)
        if verify(topology, task, variables) < VERIFY_TOLERANCE:
            exact += 1
            assert problem.structure_violation(variables) <= STRUCTURE_TOLERANCE
    assert exact >= 3


def test_a_structured_hand_of_fingers_is_solved_above_its_structured_m(ticking_clock):
    # two abduction-flexion fingers on a palm, 9 poses (each finger's m is 3)
    topology = parse_topology("0-(4,4)")
    task, _ = random_task(topology, 9, seed=3, structure=TWO_FINGERS)
    problem = design_problem(topology, task)
    result = solve(problem, n_solutions=2, time_limit=60, seed=0)
    assert len(result.solutions) == 2
    assert result.choices["structured_fingers"]
    for solution in result.solutions:
        assert verify(topology, task, solution.variables) < VERIFY_TOLERANCE
        assert problem.structure_violation(solution.variables) <= STRUCTURE_TOLERANCE


def _real_hand():
    """The real hand's structured task and its design (the model is read by mujoco, an
    optional extra: skipped without it, except in CI)."""
    if not os.environ.get("CI"):
        pytest.importorskip("mujoco")
    spec = importlib.util.spec_from_file_location(
        "make_real_hands", EXAMPLES / "make_real_hands.py"
    )
    script = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = script
    spec.loader.exec_module(script)
    task = load_task(EXAMPLES / "allegro_like_structured_task.toml")
    model = read_hand_model(EXAMPLES / "allegro_like_hand.xml")
    return task, script.real_hand_design(model, task)


def test_each_real_finger_is_fitted_with_its_own_structure():
    task, real = _real_hand()
    topology = parse_topology(task.metadata["topology"])
    problem = design_problem(topology, task)
    limits = pose1_limits(problem, task.design)
    for k, part in enumerate(finger_parts(problem.base, limits)):
        structure = finger_structure(
            problem.structure, problem.base.kinematics, part.joints, part.problem.kinematics
        )
        finger = StructuredProblem(part.problem, structure)
        designs, _ = structured_designs(finger, part.limits, None, seconds=1e9, seed=k, n_designs=1)
        (_, variables), *_ = designs
        assert verify(finger.topology, finger.task, variables) < VERIFY_TOLERANCE
        assert finger.structure_violation(variables) <= STRUCTURE_TOLERANCE
        lo, hi = np.array([part.limits[j] for j in range(4)]).T
        assert np.all(variables.values >= lo[:, None] - 1e-12)
        assert np.all(variables.values <= hi[:, None] + 1e-12)
        if k < 3:  # a finger's task fixes its abduction line and flexion direction
            mine, theirs = variables.axes, real.axes[part.joints]
            assert _line_distance(mine[0], theirs[0]) < 1e-7
            assert _sine(mine[1, :3], theirs[1, :3]) < 1e-7


def test_the_real_hands_structured_task_is_solved_with_its_structure(ticking_clock, tmp_path):
    task, real = _real_hand()
    topology = parse_topology(task.metadata["topology"])
    report = synthesize(
        topology, task, output=tmp_path / "d.json", force=True, time_limit=60, seed=0
    )
    assert report.solutions and report.overconstrained
    resolved = task.design.structure.resolve(HandKinematics(topology))
    assert resolved.violation(real.axes) < 1e-9  # the real hand's own structure
    for solution in report.solutions:
        assert verify(topology, task, solution.variables) < VERIFY_TOLERANCE
        assert resolved.violation(solution.variables.axes) <= STRUCTURE_TOLERANCE
        assert solution.quality.meets_requirements
