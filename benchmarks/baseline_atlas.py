"""A straightforward enumerate-then-check atlas, the baseline of ``bench_atlas.py``.

1. Every tree shape with ``b`` fingertips: planted shapes built from multisets of
   smaller ones (a fingertip, or a palm with two or more children), then every
   multiset of planted shapes on the root.
2. Every joint array of every shape: all compositions of ``J`` into ``e`` parts of
   1..5, deduplicated by canonical form.
3. Each candidate checked on its own with :func:`handsynth.topology.is_solvable` (or the
   paper's subset walk with ``check="walk"``).

No pruning and no shared work between candidates. Not part of the library.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from functools import cache

from handsynth.topology import Topology, canonical_form, is_solvable, solvability, task_joints

Shape = tuple  # a planted shape: the sorted tuple of its children's shapes (() = fingertip)


def _leaves(shape: Shape) -> int:
    return 1 if not shape else sum(_leaves(c) for c in shape)


@cache
def planted_shapes(leaves: int) -> tuple[Shape, ...]:
    """Planted shapes with this many fingertips."""
    if leaves == 1:
        return ((),)
    found = set()
    for parts in _partitions(leaves, leaves - 1):
        if len(parts) < 2:
            continue
        for kids in itertools.product(*(planted_shapes(p) for p in parts)):
            found.add(tuple(sorted(kids)))
    return tuple(sorted(found))


def _partitions(n: int, largest: int) -> Iterator[tuple[int, ...]]:
    if n == 0:
        yield ()
        return
    for first in range(min(n, largest), 0, -1):
        for rest in _partitions(n - first, first):
            yield (first, *rest)


def tree_shapes(fingertips: int) -> list[tuple[Shape, ...]]:
    """Every tree shape (the root's children) with ``b`` fingertips."""
    found = set()
    for parts in _partitions(fingertips, fingertips):
        for kids in itertools.product(*(planted_shapes(p) for p in parts)):
            found.add(tuple(sorted(kids)))
    return sorted(found)


def shape_parents(roots: tuple[Shape, ...]) -> tuple[int, ...]:
    """Breadth-first parent-pointer array of a tree shape."""
    parents: list[int] = []
    queue = [(s, 0) for s in roots]
    head = 0
    while head < len(queue):
        shape, parent = queue[head]
        head += 1
        parents.append(parent)
        queue.extend((c, len(parents)) for c in shape)
    return tuple(parents)


def compositions(total: int, parts: int, lo: int = 1, hi: int = 5) -> Iterator[tuple[int, ...]]:
    """Every ``parts``-tuple of ``lo..hi`` adding up to ``total``."""
    if parts == 0:
        if total == 0:
            yield ()
        return
    for j in range(max(lo, total - hi * (parts - 1)), min(hi, total - lo * (parts - 1)) + 1):
        for rest in compositions(total - j, parts - 1, lo, hi):
            yield (j, *rest)


def baseline_atlas(
    positions: int, fingertips: int, edges: range, *, check: str = "tree"
) -> tuple[int, set]:
    """``(number of candidates, canonical forms of the solvable ones)``."""
    joints = task_joints(positions, fingertips)
    candidates = 0
    solvable = set()
    for roots in tree_shapes(fingertips):
        parents = shape_parents(roots)
        if len(parents) not in edges:
            continue
        seen = set()
        for jarr in compositions(joints, len(parents)):
            t = Topology(parents, jarr)
            form = canonical_form(t)
            if form in seen:
                continue
            seen.add(form)
            candidates += 1
            ok = is_solvable(t) if check == "tree" else solvability(t, method="walk").solvable
            if ok:
                solvable.add(form)
    return candidates, solvable
