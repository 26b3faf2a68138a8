"""Benchmark: the screened method's starts batched against one at a time, same starts.

Ranged square tasks as in ``bench_continuation.py --case square``: ``2-(1-(2,2),2)``,
5 poses, ``random_task(..., seed=k, angle=60 deg)``, every joint within 90 deg
(``c + h sin(u)``, :class:`~handsynth.synthesis.solvers._ranged.RangedProblem`). For
each task the method ``"screened"`` runs a fixed budget of starts (solver seed 1) twice in
the same run, one after the other, with one BLAS thread (as ``solve`` runs them): batched (what
:func:`~handsynth.synthesis.solvers._screened.solve_screened` runs where the problem has
stacked equations) and one start at a time
(:func:`~handsynth.synthesis.solvers._screened.screened_attempt` through
:func:`~handsynth.synthesis.solvers._starts.run_starts`, its path otherwise). Both run
the same starts, so they find the same designs; what differs is the processor time. A
design counts when it verifies below ``1e-9`` through forward kinematics and meets the
joint range (checked here again).

Usage: ``python benchmarks/bench_screened_batched.py [--tasks 5] [--starts 200]``
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from handsynth.synthesis import (
    DesignProblem,
    SolveResult,
    random_task,
    requirements_from_dict,
    solution_quality,
    verify,
)
from handsynth.synthesis.solvers._lm import single_threaded_blas
from handsynth.synthesis.solvers._ranged import RangedProblem
from handsynth.synthesis.solvers._screened import screened_attempt, solve_screened
from handsynth.synthesis.solvers._solution import SolveOptions
from handsynth.synthesis.solvers._starts import run_starts
from handsynth.topology import parse_topology

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine

REQUIREMENTS = requirements_from_dict({"joint_range_deg": 90})
HALF_TURN = (-math.pi / 2, math.pi / 2)


def ranged_task(seed: int) -> RangedProblem:
    """The ranged square task ``seed``."""
    topology = parse_topology("2-(1-(2,2),2)")
    task, _ = random_task(topology, 5, seed=seed, angle=math.radians(60))
    problem = DesignProblem(topology, task.for_topology(topology))
    return RangedProblem(problem, dict.fromkeys(range(problem.n_joints), HALF_TURN))


def timed(solver: Callable[[], SolveResult], ranged: RangedProblem) -> tuple[int, float, list[int]]:
    """(designs in range and verified, processor seconds, their start numbers), with one
    BLAS thread as :func:`handsynth.synthesis.solve` runs every method."""
    processor = time.process_time()
    with single_threaded_blas():
        result = solver()
    cpu = time.process_time() - processor
    topology, task = ranged.topology, ranged.task
    good = [
        s
        for s in result.solutions
        if verify(topology, task, s.variables) < 1e-9
        and solution_quality(topology, task, s.variables, REQUIREMENTS).meets_requirements
    ]
    return len(good), cpu, [s.start for s in good]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=5)
    parser.add_argument("--starts", type=int, default=200)
    parser.add_argument("--first-task", type=int, default=0)
    args = parser.parse_args()
    print(machine(), flush=True)
    options = SolveOptions(n_solutions=10**6, time_limit=1e6, seed=1, max_starts=args.starts)
    rates: dict[str, list[float]] = {"batched": [], "single": []}
    cpus: dict[str, list[float]] = {"batched": [], "single": []}
    totals = dict.fromkeys(rates, 0)
    for seed in range(args.first_task, args.first_task + args.tasks):
        ranged = ranged_task(seed)
        runs = {
            "batched": lambda r=ranged: solve_screened(r, options),
            "single": lambda r=ranged: run_starts(r, screened_attempt, options, "screened"),
        }
        found = {}
        for name, solver in runs.items():
            n, cpu, starts = timed(solver, ranged)
            found[name] = starts
            rates[name].append(n / cpu)
            cpus[name].append(cpu)
            totals[name] += n
            print(
                f"task {seed}: {name:7s} {n} designs (starts {starts}) in {cpu:5.2f} s of "
                f"processor, {args.starts / cpu:6.1f} starts/s (load {os.getloadavg()[0]:.1f})",
                flush=True,
            )
        same = "same starts" if found["batched"] == found["single"] else "DIFFERENT starts"
        print(f"task {seed}: {same}", flush=True)
    for name in rates:
        total_cpu = sum(cpus[name])
        print(
            f"{name}: {totals[name]} designs in {total_cpu:.1f} processor s "
            f"({totals[name] / total_cpu:.3f} designs/s), median "
            f"{statistics.median(cpus[name]):.2f} processor s a task of {args.starts} starts",
            flush=True,
        )
    ratio = [s / b for s, b in zip(cpus["single"], cpus["batched"], strict=True)]
    print(
        f"processor time single/batched per task: median {statistics.median(ratio):.2f} "
        f"(range {min(ratio):.2f} to {max(ratio):.2f})",
        flush=True,
    )


if __name__ == "__main__":
    main()
