"""Benchmark: in-range designs by continuation (or the screened starts) against the multistart.

Every task is made by a random hand whose joints all move within +-60 deg
(``random_task(..., angle=60 deg)``), so a design within ``joint_range_deg = 90`` exists:
the hand itself. For each task seed, :func:`handsynth.synthesis.search_designs` is run
with ``method="multistart"`` (what ``"default"`` resolved to for these problems before
the continuation method) and with ``method="continuation"`` (``--methods`` picks them;
``"screened"``, what ``"default"`` runs for the square case, is the third), one after
the other in the same run, solver seed 1, one design wanted. A run counts as solved when
it reports a design that verifies below ``1e-9`` through the forward kinematics and meets the
requirements (both checked again here); its time is the wall time of the search (the
time limit for a miss); each line also gives the processor time the search took and the
load average after it (on a shared machine the wall time is the processor time stretched
by the load).

Cases (``--case``):

``square``
    ``2-(1-(2,2),2)``, 5 poses: no free parameters (finitely many exact designs).
``finger``
    ``4R``, 6 poses: 6 free parameters.
``tree``
    ``2-(1-(2,2),2)``, 4 poses: 9 free parameters.
``hand``
    ``0-(4,4,4,4)``, 6 poses (four 4R fingers on a fixed palm): 24 free parameters.

Usage: ``python benchmarks/bench_continuation.py [--case square finger] [--tasks 10]
[--time-limit 60] [--methods multistart screened] [--first-task 0]``
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

from handsynth.synthesis import (
    DesignProblem,
    random_task,
    requirements_from_dict,
    search_designs,
    solution_quality,
    verify,
)
from handsynth.topology import parse_topology

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine

CASES = {
    "square": ("2-(1-(2,2),2)", 5),
    "finger": ("4R", 6),
    "tree": ("2-(1-(2,2),2)", 4),
    "hand": ("0-(4,4,4,4)", 6),
}
METHODS = ("multistart", "continuation", "screened")
REQUIREMENTS = requirements_from_dict({"joint_range_deg": 90})


def run(
    case: str, task_seed: int, method: str, time_limit: float
) -> tuple[bool, float, float, str]:
    """(solved, wall seconds, processor seconds, the method that ran) of one search."""
    notation, n_poses = CASES[case]
    topology = parse_topology(notation)
    task, _ = random_task(topology, n_poses, seed=task_seed, angle=math.radians(60))
    task = task.for_topology(topology)
    problem = DesignProblem(topology, task)
    started, processor = time.perf_counter(), time.process_time()
    result = search_designs(
        problem, REQUIREMENTS, method=method, n_solutions=1, time_limit=time_limit, seed=1
    )
    elapsed = time.perf_counter() - started
    cpu = time.process_time() - processor
    solved = bool(result.solutions) and all(
        verify(topology, task, s.variables) < 1e-9
        and solution_quality(topology, task, s.variables, REQUIREMENTS).meets_requirements
        for s in result.solutions
    )
    return solved, (elapsed if solved else time_limit), cpu, result.method


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", nargs="+", choices=sorted(CASES), default=list(CASES))
    parser.add_argument("--tasks", type=int, default=10)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS[:2]))
    parser.add_argument("--first-task", type=int, default=0)
    args = parser.parse_args()
    methods = tuple(args.methods)
    print(machine(), flush=True)
    for case in args.case:
        times: dict[str, list[float]] = {m: [] for m in methods}
        solved = dict.fromkeys(methods, 0)
        for seed in range(args.first_task, args.first_task + args.tasks):
            for method in methods:
                ok, seconds, cpu, ran = run(case, seed, method, args.time_limit)
                times[method].append(seconds)
                solved[method] += ok
                print(
                    f"{case:7s} task {seed}: {method:12s} ({ran}) "
                    f"{'solved' if ok else 'missed'} {seconds:6.1f} s ({cpu:.1f} s of processor, "
                    f"load {os.getloadavg()[0]:.1f})",
                    flush=True,
                )
        for method in methods:
            t = times[method]
            print(
                f"{case}: {method}: {solved[method]}/{args.tasks} in range, median "
                f"{statistics.median(t):.1f} s, longest {max(t):.1f} s "
                f"(a miss counts {args.time_limit:g} s)",
                flush=True,
            )


if __name__ == "__main__":
    main()
