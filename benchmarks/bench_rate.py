"""Distinct verified solutions per second on the paper example, square and without
requirements: the default method against the multistart, in the same run.

The task is the bundled ``examples/paper_example_task.toml`` (``2-(1-(2,2),2)``, 5 poses,
90 unknowns: no free parameters, no tight proper part). Every run asks for far more
solutions than it can find (``--ask``, default 10000) within ``--seconds`` (default 10),
so it runs its whole time; its rate is the number of distinct verified solutions it
reported divided by its elapsed time. The methods take turns on each solver seed (the
first method alternating from seed to seed), so a change of machine load falls on both.
Printed: per seed and method the solutions, starts and rate; then per method the median
rate, and the median over seeds of the rate's ratio to the multistart's.

Usage: ``python benchmarks/bench_rate.py [--seeds 5] [--seconds 10] [--methods default multistart]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from _common import machine
from handsynth.synthesis import DesignProblem, resolve_method, solve
from handsynth.task import load_task
from handsynth.topology import parse_topology

TASK = Path(__file__).resolve().parent.parent / "examples" / "paper_example_task.toml"
TOPOLOGY = "2-(1-(2,2),2)"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="solver seeds 0..N-1")
    parser.add_argument("--seconds", type=float, default=10.0, help="time limit of a run")
    parser.add_argument("--ask", type=int, default=10000, help="solutions asked of a run")
    parser.add_argument("--methods", nargs="+", default=["default", "multistart"])
    args = parser.parse_args(argv)
    topology = parse_topology(TOPOLOGY)
    task = load_task(TASK).for_topology(topology)
    problem = DesignProblem(topology, task)
    print(machine())
    print(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), f"{args.seeds} solver seeds")
    names = {m: resolve_method(m, problem) for m in args.methods}
    print("methods:", ", ".join(f"{m} ({names[m]})" for m in args.methods))
    rates: dict[str, list[float]] = {m: [] for m in args.methods}
    for seed in range(args.seeds):
        order = args.methods if seed % 2 == 0 else args.methods[::-1]
        for method in order:
            result = solve(
                problem, method=method, n_solutions=args.ask, time_limit=args.seconds, seed=seed
            )
            rate = len(result.solutions) / result.elapsed
            rates[method].append(rate)
            print(
                f"  seed {seed} {method:12s} {len(result.solutions):4d} distinct, "
                f"{result.n_starts:5d} starts, {result.elapsed:6.2f} s: {rate:6.2f} /s",
                file=sys.stderr,
                flush=True,
            )
    base = "multistart" if "multistart" in rates else args.methods[-1]
    print(f"{'method':<24s} {'distinct/s (median)':>20s} {'ratio to ' + base:>20s}")
    for method in args.methods:
        ratios = [a / b for a, b in zip(rates[method], rates[base], strict=True) if b > 0]
        ratio = statistics.median(ratios) if ratios else float("nan")
        label = f"{method} ({names[method]})"
        print(f"{label:<24s} {statistics.median(rates[method]):20.2f} {ratio:20.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
