"""The topology model: validation, branches, palms, sub-topologies, re-rooting."""

import numpy as np
import pytest

from handsynth.errors import TopologyError
from handsynth.topology import Topology, format_edge_joints, parse_edge_joints

FIVE_FINGERS = Topology([0, 1, 1, 1, 3, 3, 3], [2, 2, 1, 2, 3, 3, 3])


def test_structure_of_the_two_palm_hand():
    t = FIVE_FINGERS
    assert t.n_edges == 7
    assert t.n_joints == 16
    assert t.fingertips == (2, 4, 5, 6, 7)
    assert t.palms == (1, 3)
    assert t.has_wrist
    assert t.common_edges == (1,)
    assert t.branches == ((1, 2), (1, 4), (1, 3, 5), (1, 3, 6), (1, 3, 7))
    assert t.children(0) == (1,)
    assert t.children(3) == (5, 6, 7)
    assert t.subtree_edges(3) == (5, 6, 7)


def test_path_matrix_rows_are_branches():
    mat = FIVE_FINGERS.path_matrix
    assert mat.shape == (5, 7)
    for row, branch in zip(mat, FIVE_FINGERS.branches, strict=True):
        assert set(np.flatnonzero(row) + 1) == set(branch)


def test_reroot_matches_the_papers_worked_example():
    # Paper: {0,1,1,1,3,3,3} -> remove wrist -> re-root at edge 6 -> {-1,3,6,3,6,0,6}.
    wristless, original = FIVE_FINGERS.without_wrist()
    assert original == (2, 3, 4, 5, 6, 7)
    rerooted = wristless.reroot(original.index(6) + 1)
    back = {0: 0, **{n: original[n - 1] for n in range(1, 7)}}
    assert tuple(back[p] for p in rerooted.parents) == (3, 6, 3, 6, 0, 6)


def test_reroot_reverses_joint_order_on_the_path():
    t = Topology([0, 1, 1], ["RP", "R", "PR"])
    wristless, _ = t.without_wrist()
    r = wristless.reroot(2)
    assert r.joints[1] == "RP"  # the new root's own edge, reversed
    assert r.joints[0] == "R"


def test_forward_pointing_parents_are_accepted_and_never_renumbered():
    t = Topology([3, 3, 0], [1, 2, 2])
    assert t.fingertips == (1, 2)
    assert t.palms == (3,)
    assert t.branches == ((3, 1), (3, 2))


def test_subtree_renumbers_but_reports_original_edges():
    sub, edges = FIVE_FINGERS.subtree(3)
    assert edges == (5, 6, 7)
    assert sub.parents == (0, 0, 0)
    assert sub.joint_counts == (3, 3, 3)


@pytest.mark.parametrize(
    ("parents", "joints", "message"),
    [
        ([0, 5], [1, 1], "out of range"),
        ([2, 1], [1, 1], "cycle"),
        ([0, 1], [1, 1], "single child"),
        ([0, 0], [0, 1], "at least one joint"),
        ([0], [1, 2], "2"),
        ([], [], "at least one edge"),
        ([0, 0], ["RX", "R"], "unexpected 'X'"),
        ([0, 2.5], [1, 1], "not an integer"),
    ],
)
def test_invalid_arrays_are_named(parents, joints, message):
    with pytest.raises(TopologyError, match=message):
        Topology(parents, joints)


def test_unreduced_trees_allow_serial_vertices():
    t = Topology.unreduced([0, 1], [1, 1])
    assert t.fingertips == (2,)


@pytest.mark.parametrize(
    ("token", "types"),
    [(3, "RRR"), ("3", "RRR"), ("3R", "RRR"), ("RP", "RP"), ("2RP", "RRP"), ("P", "P")],
)
def test_edge_tokens(token, types):
    assert parse_edge_joints(token) == types


def test_edge_token_formatting_round_trips():
    for types in ["R", "RRR", "RP", "RRP", "PRR", "PP"]:
        assert parse_edge_joints(format_edge_joints(types)) == types
    assert format_edge_joints("RRR", numeric=True) == "3"
