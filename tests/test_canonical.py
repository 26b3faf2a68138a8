"""Canonical form and isomorphism of topologies."""

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from handsynth.topology import (
    Topology,
    canonical_form,
    canonical_topology,
    format_topology,
    is_isomorphic,
    parse_topology,
)


def _renumbered(t: Topology, perm: list[int]) -> Topology:
    """The same tree with edge k renamed perm[k-1] (child order changes with it)."""
    e = t.n_edges
    parents = [0] * e
    joints = [""] * e
    for k in range(1, e + 1):
        p = t.parents[k - 1]
        parents[perm[k - 1] - 1] = 0 if p == 0 else perm[p - 1]
        joints[perm[k - 1] - 1] = t.joints[k - 1]
    return Topology(parents, joints, reduced=t.reduced)


def test_reordering_children_gives_the_same_form():
    a = parse_topology("2-(2,1-(3,3,3),2)")
    b = parse_topology("2-(1-(3,3,3),2,2)")
    c = parse_topology("2-(2,2,1-(3,3,3))")
    assert canonical_form(a) == canonical_form(b) == canonical_form(c)
    assert is_isomorphic(a, b) and is_isomorphic(b, c)
    assert len({canonical_form(x) for x in (a, b, c)}) == 1


def test_different_hands_differ():
    base = parse_topology("2-(1-(2,2),2)")
    assert not is_isomorphic(base, parse_topology("2-(1-(2,3),1)"))
    assert not is_isomorphic(base, parse_topology("2-(2-(1,2),2)"))  # joints moved up a level
    assert not is_isomorphic(parse_topology("0-(RP,2R)"), parse_topology("0-(PR,2R)"))
    assert not is_isomorphic(base, parse_topology("0-(2,2,2)"))
    # same multiset of edges, different shape
    assert not is_isomorphic(parse_topology("1-(1-(1,1),1)"), parse_topology("0-(1-(1,1,1),1)"))


def test_canonical_topology_is_breadth_first_and_keeps_the_input():
    t = Topology([0, 0, 2, 2, 2], [3, 2, 2, 3, 2])  # 0-(3,2-(2,3,2))
    c = canonical_topology(t)
    assert c.parents == (0, 0, 1, 1, 1)
    assert c.joint_counts == (2, 3, 2, 2, 3)  # palms first, fingertips by joint count
    assert t.parents == (0, 0, 2, 2, 2)  # the input is not renumbered
    assert canonical_topology(c) == c
    assert is_isomorphic(c, t)
    # breadth-first: parents never decrease and point backwards
    assert all(p < i for i, p in enumerate(c.parents, start=1))
    assert list(c.parents) == sorted(c.parents)


def test_canonical_order_matches_the_papers_arrays():
    # the paper's 0-(3,2-(2,2,3)) is p={0,0,1,1,1}, j={2,3,2,2,3}
    c = canonical_topology(parse_topology("0-(3,2-(2,2,3))"))
    assert (c.parents, c.joint_counts) == ((0, 0, 1, 1, 1), (2, 3, 2, 2, 3))
    assert format_topology(c, numeric=True) == "0-(2-(2,2,3),3)"


def test_unreduced_trees_have_forms_too():
    a = Topology.unreduced([0, 1, 1, 2], [1, 1, 1, 2])
    b = Topology.unreduced([0, 1, 1, 3], [1, 1, 1, 2])
    assert is_isomorphic(a, b)
    assert canonical_topology(a).reduced is False


@st.composite
def labelled_trees(draw):
    e = draw(st.integers(1, 14))
    parents = [0] + [draw(st.integers(0, i - 1)) for i in range(2, e + 1)]
    joints = [draw(st.sampled_from(["R", "RR", "RRR", "RP", "PR", "P"])) for _ in range(e)]
    perm = draw(st.permutations(range(1, e + 1)))
    return Topology.unreduced(parents, joints), list(perm)


@settings(max_examples=200, deadline=None)
@given(labelled_trees())
def test_form_is_invariant_under_renumbering(case):
    t, perm = case
    moved = _renumbered(t, perm)
    assert canonical_form(moved) == canonical_form(t)
    assert canonical_topology(moved) == canonical_topology(t)
    hash(canonical_form(t))


def test_form_separates_non_isomorphic_trees():
    # all rooted trees with 6 edges and joints in {1, 2}: the form must agree with an
    # independent string encoding on which pairs are the same
    rng = random.Random(3)
    seen: dict[str, tuple] = {}
    for _ in range(3000):
        e = 6
        parents = [0] + [rng.randrange(i) for i in range(1, e)]
        joints = [rng.choice("12") for _ in range(e)]
        t = Topology.unreduced(parents, joints)
        kids: dict[int, list[int]] = {}
        for i, p in enumerate(parents, start=1):
            kids.setdefault(p, []).append(i)

        def enc(k: int, kids=kids, joints=joints) -> str:
            return joints[k - 1] + "[" + "".join(sorted(enc(c) for c in kids.get(k, []))) + "]"

        text = "".join(sorted(enc(c) for c in kids[0]))
        form = canonical_form(t)
        if text in seen:
            assert seen[text] == form
        seen[text] = form
    assert len(set(seen.values())) == len(seen)
