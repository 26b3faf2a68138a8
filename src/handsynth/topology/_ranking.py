"""Ranking atlas entries (or topologies) by design preferences.

Each key maps a topology to a number; smaller ranks first. A ``-`` before a key name
reverses it (``-palms``: most palms first). Sorting is stable, so entries that tie on
every key keep their enumeration order.

Keys
----
``edges``      fewest edges (serial chains)
``palms``      fewest palms
``even``       most even joints per edge (smallest population variance of the joint
               counts); ``variance`` is the same key
``wrist``      fewest joints on the wrist (the edges common to all branches)
``depth``      fewest edges on the longest root-to-fingertip path
``max-joints`` smallest largest edge
``joints``     fewest joints in total
``prismatic``  fewest prismatic joints
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from fractions import Fraction
from typing import TypeVar

from handsynth.errors import InputError
from handsynth.topology._model import Topology

T = TypeVar("T")


def _variance(t: Topology) -> Fraction:
    counts = t.joint_counts
    mean = Fraction(sum(counts), len(counts))
    return sum((Fraction(c) - mean) ** 2 for c in counts) / len(counts)


RANK_KEYS: dict[str, Callable[[Topology], int | Fraction]] = {
    "edges": lambda t: t.n_edges,
    "palms": lambda t: len(t.palms),
    "even": _variance,
    "variance": _variance,
    "wrist": lambda t: sum(t.joint_counts[k - 1] for k in t.common_edges),
    "depth": lambda t: max(len(b) for b in t.branches),
    "max-joints": lambda t: max(t.joint_counts),
    "joints": lambda t: t.n_joints,
    "prismatic": lambda t: sum(j.count("P") for j in t.joints),
}


def parse_rank_keys(text: str | Sequence[str]) -> list[str]:
    """``"edges,palms,-even"`` -> ``["edges", "palms", "-even"]``, checking every name."""
    items = [s.strip() for s in text.split(",")] if isinstance(text, str) else list(text)
    keys = [s for s in items if s]
    if not keys:
        raise InputError("rank: no key given (use e.g. edges,palms,even)")
    for k in keys:
        if k.lstrip("-") not in RANK_KEYS:
            raise InputError(f"rank key {k!r}: use one of {', '.join(RANK_KEYS)}")
    return keys


def _topology_of(item: object) -> Topology:
    if isinstance(item, Topology):
        return item
    topology = getattr(item, "topology", None)
    if not isinstance(topology, Topology):
        raise InputError(f"cannot rank {type(item).__name__}: not a topology or atlas entry")
    return topology


def rank_key(by: str | Sequence[str]) -> Callable[[object], tuple]:
    """The sort key of :func:`rank` for these key names."""
    keys = parse_rank_keys(by)
    funcs = [(RANK_KEYS[k.lstrip("-")], -1 if k.startswith("-") else 1) for k in keys]

    def key(item: object) -> tuple:
        t = _topology_of(item)
        return tuple(sign * f(t) for f, sign in funcs)

    return key


def rank(entries: Iterable[T], by: str | Sequence[str] = ("edges", "palms", "even")) -> list[T]:
    """Entries (or topologies) sorted by the keys ``by``, stably.

    ``by``: key names in priority order, as a list or a comma-separated string; see the
    module docstring.
    """
    return sorted(entries, key=rank_key(by))
