"""The synthesis workflow: solvability gate, counts, design file, interruption, resume.

Most tests put a stub in place of ``solve`` (the ``solver`` argument of the local
``synthesize`` below) that "finds" the random hand a task was made from, so they test
the workflow's file handling alone; the real solver is exercised at the end and in the
atlas tests.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

import handsynth.synthesis as synthesis
from handsynth.errors import InputError, OverconstrainedError, SynthesisError
from handsynth.synthesis import (
    DesignVariables,
    Solution,
    SolveResult,
    load_task,
    random_task,
    read_design,
    save_task,
    verify,
)
from handsynth.topology import Topology, parse_topology

TWO = Topology([0, 1, 1], [2, 2, 2])  # 2-(2,2): m = 5
REAL_SOLVE = synthesis.solve


synthesize = synthesis.synthesize  # ``solver=`` puts a stand-in in place of ``solve``


class StubSolver:
    """Finds ``hand`` (the real solution, so that a resumed run's re-verification keeps
    it) at every ``every``-th start; raises KeyboardInterrupt after ``interrupt_after``
    callbacks."""

    def __init__(
        self, hand: DesignVariables, *, every: int = 2, interrupt_after: int | None = None
    ):
        self.hand = hand
        self.every = every
        self.interrupt_after = interrupt_after
        self.calls: list[dict] = []

    def __call__(self, problem, **kw):
        self.calls.append(kw)
        found = []
        callbacks = 0
        start = kw["first_start"]
        while len(found) < kw["n_solutions"]:  # new solutions, as solve() counts them
            if start % self.every == self.every - 1:
                values = self.hand.values.copy()
                sol = Solution(
                    replace(self.hand, values=values), 1e-12 * (start + 1), start, 0.1
                )
                found.append(sol)
                kw["callback"](sol)
                callbacks += 1
                if self.interrupt_after is not None and callbacks >= self.interrupt_after:
                    raise KeyboardInterrupt
            start += 1
        return SolveResult(
            found, 1e-12, start - kw["first_start"], 0.5, "solved", "ok", "multistart"
        )


def _task(tmp_path, **kw):
    task, hand = random_task(TWO, 5, seed=1, **kw)
    path = tmp_path / "task.toml"
    save_task(task, path)
    return path, task, hand


def test_run_writes_the_design_file(tmp_path):
    path, task, hand = _task(tmp_path)
    out = tmp_path / "design.json"
    stub = StubSolver(hand)
    report = synthesize(TWO, path, n_solutions=2, seed=5, output=out, solver=stub)
    assert report.status == "solved"
    assert len(report.solutions) == report.n_new == 2
    assert (report.counts.equations, report.counts.unknowns, report.counts.free_parameters) == (
        64,
        60,
        0,
    )  # 2 fingertips x 4 relative poses x 8; 6 axes x 6 + 6 joints x 4 poses; 60 - 48 - 12
    assert stub.calls[0]["seed"] == 5 and stub.calls[0]["first_start"] == 0
    design = read_design(out)
    assert design.run["status"] == "solved"
    assert design.run["n_starts"] == 4
    assert [s.start for s in design.solutions] == [1, 3]
    assert design.task.isclose(task.for_topology(TWO), tol=1e-12)
    assert "2 solutions" in report.summary()
    doc = json.loads(out.read_text())
    assert doc["schema"] == "handsynth.design/1"
    assert doc["topology"]["notation"] == "2R-(2R,2R)"


def test_interrupted_run_keeps_its_solutions_and_resume_continues(tmp_path):
    path, _, hand = _task(tmp_path)
    out = tmp_path / "design.json"
    with pytest.raises(KeyboardInterrupt):
        synthesize(TWO, path, n_solutions=3, seed=9, output=out,
                   solver=StubSolver(hand, interrupt_after=2))  # fmt: skip
    design = read_design(out)
    assert design.run["status"] == "interrupted"
    assert [s.start for s in design.solutions] == [1, 3]
    assert design.run["n_starts"] == 4

    stub = StubSolver(hand)
    report = synthesize(TWO, path, n_solutions=3, seed=0, output=out, resume=True, solver=stub)
    call = stub.calls[0]
    assert call["first_start"] == 4
    assert call["n_solutions"] == 1  # 3 wanted, 2 in the file
    assert call["seed"] == 9  # the file's seed, so the starts continue the same sequence
    assert len(call["known"]) == 2
    assert np.array_equal(call["known"][0].values, design.solutions[0].variables.values)
    assert report.n_new == 1 and len(report.solutions) == 3
    assert [s.start for s in read_design(out).solutions] == [1, 3, 5]
    assert any("seed 9" in n for n in report.notes)

    # nothing left to do
    again = synthesize(TWO, path, n_solutions=3, output=out, resume=True, solver=stub)
    assert again.status == "resumed" and len(stub.calls) == 1


def test_resume_refuses_another_task_or_topology(tmp_path):
    path, _, hand = _task(tmp_path)
    out = tmp_path / "design.json"
    synthesize(TWO, path, output=out, solver=StubSolver(hand))
    other, _ = random_task(TWO, 5, seed=2)
    with pytest.raises(SynthesisError, match="the task in it differs"):
        synthesize(TWO, other, output=out, resume=True, solver=StubSolver(hand))
    wide = Topology([0, 1, 1], [1, 3, 3])
    wide_task, wide_hand = random_task(wide, 5, seed=1)
    with pytest.raises(SynthesisError, match="not of R-\\(3R,3R\\)"):
        synthesize(wide, wide_task, output=out, resume=True, solver=StubSolver(wide_hand))
    with pytest.raises(InputError, match="resume needs"):
        synthesize(TWO, path, resume=True, solver=StubSolver(hand))


def test_resume_without_a_file_starts_afresh(tmp_path):
    path, _, hand = _task(tmp_path)
    report = synthesize(TWO, path, output=tmp_path / "new.json", resume=True,
                        solver=StubSolver(hand))  # fmt: skip
    assert report.n_new == 1
    assert any("nothing to resume" in n for n in report.notes)


def test_overconstrained_is_refused_unless_forced(tmp_path):
    path, _, hand = _task(tmp_path, velocities=(2,))  # m = 6 > 5
    with pytest.raises(OverconstrainedError) as info:
        synthesize(TWO, path, solver=StubSolver(hand))
    text = str(info.value)
    assert "m = 6" in text and "2R-(2R,2R) (m = 5)" in text and "--force" in text
    report = synthesize(TWO, path, force=True, solver=StubSolver(hand))
    assert not report.solvable
    assert report.overconstrained and "2R-(2R,2R) (m = 5)" in report.overconstrained[0]
    assert any("best fit" in n for n in report.notes)


def test_fewer_conditions_report_free_parameters(tmp_path):
    task, hand = random_task(TWO, 3, seed=1)
    report = synthesize(TWO, task, solver=StubSolver(hand))
    assert report.solvable
    assert report.counts.free_parameters == 12  # 36 + 12 unknowns - 24 task - 12 Plücker
    assert any("free parameters" in n for n in report.notes)


def test_no_solution_is_reported_with_the_best_residual(tmp_path):
    path, _, _ = _task(tmp_path)

    def nothing(problem, **kw):
        return SolveResult([], 0.25, 17, 1.0, "no_solution", "no start converged", "multistart")

    out = tmp_path / "design.json"
    report = synthesize(TWO, path, output=out, solver=nothing)
    assert report.status == "no_solution" and not report.solutions
    assert report.best_residual == 0.25
    assert "no solution found" in report.summary() and "2.50e-01" in report.summary()
    assert read_design(out).run["n_starts"] == 17


def test_fingertips_are_matched_by_edge(tmp_path):
    task, hand = random_task(TWO, 5, seed=1)
    swapped = replace(
        task,
        names=("b", "a"),
        edges=(3, 2),
        poses=task.poses[::-1],
        velocity_states=(),
    )
    report = synthesize(TWO, swapped, solver=StubSolver(hand))
    assert report.task.names == ("a", "b")
    assert verify(TWO, report.task, report.solutions[0].variables) < 0.1


def test_bad_arguments():
    task, hand = random_task(TWO, 5, seed=1)
    with pytest.raises(InputError, match="at least 1"):
        synthesize(TWO, task, n_solutions=0, solver=StubSolver(hand))
    with pytest.raises(InputError, match="time limit"):
        synthesize(TWO, task, time_limit=0, solver=StubSolver(hand))


def test_task_file_and_notation_are_accepted(tmp_path):
    path, _, hand = _task(tmp_path)
    report = synthesize("2-(2,2)", str(path), solver=StubSolver(hand))
    assert report.notation == "2R-(2R,2R)"
    assert load_task(path).n_poses == report.task.n_poses


def test_forced_overconstrained_task_gets_a_written_best_fit(tmp_path):
    # a 3R finger's task for 4 poses asks too much of a 2R chain (m(2R) = 3): no exact
    # solution, so a forced run reports and writes its least-squares best fit
    task, _ = random_task(Topology([0], [3]), 4, seed=3)
    chain = Topology([0], [2])
    out = tmp_path / "fit.json"
    report = synthesize(chain, task, force=True, time_limit=1.5, output=out)
    assert not report.solutions and report.status == "no_solution"
    assert report.best_fit is not None
    fit = report.best_fit
    assert 1e-6 < fit.residual < 10
    assert verify(chain, report.task, fit.variables) == pytest.approx(fit.residual, rel=1e-6)
    assert "best fit" in report.summary()
    design = read_design(out)
    assert design.best_fit is not None and not design.solutions
    assert design.best_fit.residual == pytest.approx(fit.residual)


@pytest.mark.parametrize(
    ("notation", "expected"),
    [("1-(2,1-(2,3))", "staged"), ("2-(2,2)", "batched")],
)
def test_the_design_file_records_the_method_that_ran(tmp_path, notation, expected):
    task, _ = random_task(parse_topology(notation), 5, seed=2)
    out = tmp_path / "design.json"
    first_write: list[str] = []

    def solve_after_reading_the_file(problem, **kw):
        first_write.append(json.loads(out.read_text())["run"]["method"])
        return REAL_SOLVE(problem, **kw)

    report = synthesize(
        notation, task, time_limit=30.0, seed=2, output=out, solver=solve_after_reading_the_file
    )
    assert report.status == "solved" and report.method == expected
    assert first_write == [expected]  # written before the solver starts
    assert read_design(out).run["method"] == expected
    assert verify(report.topology, report.task, report.solutions[0].variables) < 1e-9
