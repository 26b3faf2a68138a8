"""Benchmark: the complete atlas for m = 5, b = 6, e = 1..11 (J = 18).

Runs the library's complete mode and the straightforward enumerate-then-check baseline
(``baseline_atlas.py``) side by side in one process, checks that both find the same
solvable topologies, and prints the median times and their ratio. The library must
take under 5 s.

    python benchmarks/bench_atlas.py [--repeats 5] [--baseline-repeats 3] [--check tree|walk]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from baseline_atlas import baseline_atlas
from handsynth.topology import canonical_form, type_synthesis

M, B, EDGES = 5, 6, range(1, 12)
LIMIT_S = 5.0


def _timed(func, repeats: int) -> tuple[float, list[float], object]:
    times = []
    out = None
    for _ in range(repeats):
        start = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - start)
    return statistics.median(times), times, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--baseline-repeats", type=int, default=3)
    parser.add_argument(
        "--check",
        choices=("tree", "walk"),
        default="tree",
        help="baseline solvability check: O(e) verdict or the subset walk",
    )
    args = parser.parse_args(argv)

    lib_median, lib_times, result = _timed(
        lambda: type_synthesis(M, B, (EDGES.start, EDGES.stop - 1)), args.repeats
    )
    base_median, base_times, (candidates, base_forms) = _timed(
        lambda: baseline_atlas(M, B, EDGES, check=args.check), args.baseline_repeats
    )
    lib_forms = [canonical_form(t) for t in result.topologies]

    print(
        f"complete atlas m={M}, b={B}, e={EDGES.start}-{EDGES.stop - 1}, J={result.inputs.joints}"
    )
    print(f"  candidates (joint arrays): {result.summary.joint_arrays} (baseline {candidates})")
    print(f"  shapes (parent arrays):    {result.summary.parent_arrays}")
    print(f"  solvable:                  {result.summary.solvable} (baseline {len(base_forms)})")
    print(f"  library  median {lib_median:7.3f} s  runs " + " ".join(f"{t:.3f}" for t in lib_times))
    print(
        f"  baseline median {base_median:7.3f} s  runs "
        + " ".join(f"{t:.3f}" for t in base_times)
        + f"  (check: {args.check})"
    )
    print(f"  ratio baseline/library: {base_median / lib_median:.1f}x")
    same = len(lib_forms) == len(set(lib_forms)) and set(lib_forms) == base_forms
    same = same and candidates == result.summary.joint_arrays
    print(f"  same solvable set: {'yes' if same else 'NO'}")
    fast = lib_median < LIMIT_S
    print(f"  under {LIMIT_S:g} s: {'yes' if fast else 'NO'}")
    return 0 if same and fast else 1


if __name__ == "__main__":
    sys.exit(main())
