"""Benchmark: the real four-fingered hand's structured task, solved finger by finger.

The task is ``examples/allegro_like_structured_task.toml`` (``examples/make_real_hands.py``):
an Allegro-like hand ``0-(4R,4R,4R,4R)``, 9 poses, the real hand's joint travel as the
joint ranges and its axis structure stated (three ``abduction-flexion`` fingers, a thumb
with a cross joint and two parallel flexion joints). With the structure the hand is
overconstrained for 9 poses but the task is consistent (a hand with that structure made
it), so it is solved on request (``force``) as least squares.

For each solver seed two searches run, one after the other in the same run
(:func:`handsynth.synthesis.search_designs`, as ``handsynth synthesize --force`` runs it):

``whole hand``
    the baseline: the search with the plain solver passed in as a function of its own
    (a search given a solver uses it as it is), which keeps the whole hand's structured
    system as one least-squares problem: the path every structured task took before the
    fingers were fitted one by one;
``by fingers``
    the default: each finger's own structured problem fitted from rotation-first starts
    (:mod:`handsynth.synthesis.solvers._structured_parts`).

Figures per run: whether a design was found (verified below 1e-9 and meeting the
requirements), the time to it, the best residual, the design's structure violation, its
size against the real hand's, and how far each finger's abduction line and flexion
direction are from the real hand's (a consistent task fixes both). With ``--size`` the
searches minimize the size (``minimize = "size"``). Medians over seeds.

Usage: ``python benchmarks/bench_structured_fingers.py`` (seed 0, 60 s a run),
``--seeds 0 1 2``, ``--time-limit 60``, ``--size``, ``--no-baseline``.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from handsynth.kinematics import HandKinematics
from handsynth.sources import read_hand_model
from handsynth.synthesis import (
    design_problem,
    load_task,
    search_designs,
    solution_quality,
    solve,
    verify,
)
from handsynth.topology import parse_topology

sys.path.insert(0, str(Path(__file__).parent))
from _common import machine

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _real_design(task):
    spec = importlib.util.spec_from_file_location(
        "make_real_hands", EXAMPLES / "make_real_hands.py"
    )
    script = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = script
    spec.loader.exec_module(script)
    model = read_hand_model(EXAMPLES / "allegro_like_hand.xml")
    return script.real_hand_design(model, task)


def _whole_hand(problem, **kwargs):
    """The plain solver passed in: the search keeps the whole hand as one system (the
    method ``default`` resolves to ``multistart`` for a structured hand; named here, the
    solve does not hand the fingers to the structured fits)."""
    if kwargs.get("method") == "default":
        kwargs["method"] = "multistart"
    return solve(problem, **kwargs)


def _line_distance(a: np.ndarray, b: np.ndarray) -> float:
    pa, pb = np.cross(a[:3], a[3:]), np.cross(b[:3], b[3:])
    normal = np.cross(a[:3], b[:3])
    if np.linalg.norm(normal) < 1e-9:
        return float(np.linalg.norm(np.cross(pb - pa, a[:3])))
    return abs(float((pb - pa) @ normal)) / float(np.linalg.norm(normal))


def run(way: str, seed: int, time_limit: float, size: bool, real) -> dict:
    task = load_task(EXAMPLES / "allegro_like_structured_task.toml")
    topology = parse_topology(task.metadata["topology"])
    requirements = task.design
    if size:
        requirements = replace(requirements, minimize={"size": 1.0})
    problem = design_problem(topology, task)
    started = time.monotonic()
    report = search_designs(
        problem,
        requirements,
        n_solutions=1,
        time_limit=time_limit,
        seed=seed,
        solve=_whole_hand if way == "whole hand" else None,
    )
    wall = time.monotonic() - started
    out = {
        "status": report.status,
        "found": False,
        "time": time_limit,
        "residual": float(report.best_residual),
        "violation": float("nan"),
        "ratio": float("nan"),
        "line": float("nan"),
        "sine": float("nan"),
    }
    if report.solutions:
        design = report.solutions[0].variables
        quality = solution_quality(topology, task, design, requirements)
        resolved = task.design.structure.resolve(HandKinematics(topology))
        if verify(topology, task, design) < 1e-9 and quality.meets_requirements:
            fingers = [range(4 * k, 4 * k + 4) for k in range(3)]
            out.update(
                found=True,
                time=float(report.solutions[0].elapsed or wall),
                violation=resolved.violation(design.axes),
                ratio=quality.size / float(task.metadata["real_hand_size"]),
                line=max(_line_distance(design.axes[f[0]], real.axes[f[0]]) for f in fingers),
                sine=max(
                    float(np.linalg.norm(np.cross(design.axes[f[1], :3], real.axes[f[1], :3])))
                    for f in fingers
                ),
            )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0])
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--size", action="store_true", help="minimize the size")
    parser.add_argument("--no-baseline", action="store_true")
    args = parser.parse_args()
    task = load_task(EXAMPLES / "allegro_like_structured_task.toml")
    real = _real_design(task)
    resolved = task.design.structure.resolve(HandKinematics(parse_topology("0-(4,4,4,4)")))
    print(machine())
    print(f"time limit {args.time_limit:g} s a run, seeds {args.seeds}, size: {args.size}")
    print(
        f"real hand: size {task.metadata['real_hand_size']:.4f} m, "
        f"structure violation {resolved.violation(real.axes):.1e}"
    )
    print(
        "| search | found | time to design (s) | best residual | structure violation "
        "| size / real hand | abduction line to real (m) | flexion direction to real (sine) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    ways = ["by fingers"] if args.no_baseline else ["whole hand", "by fingers"]
    for way in ways:
        runs = []
        for seed in args.seeds:
            runs.append(run(way, seed, args.time_limit, args.size, real))
            r = runs[-1]
            print(
                f"  ({way}, seed {seed}: {r['status']}, {r['time']:.1f} s, "
                f"residual {r['residual']:.1e}, size / real {r['ratio']:.3f})",
                file=sys.stderr,
                flush=True,
            )
        found = [r for r in runs if r["found"]]

        def median(key: str, runs: list[dict] = found) -> str:
            return f"{statistics.median(r[key] for r in runs):.2g}" if runs else "-"

        print(
            f"| {way} | {len(found)}/{len(runs)} | {median('time', runs)} "
            f"| {median('residual', runs)} | {median('violation')} | {median('ratio')} "
            f"| {median('line')} | {median('sine')} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
