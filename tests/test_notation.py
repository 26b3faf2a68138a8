"""Topology notation: parsing, printing, breadth-first numbering, errors, round trips."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handsynth.errors import HandsynthError, NotationError, TopologyError
from handsynth.topology import (
    Topology,
    format_topology,
    is_isomorphic,
    parse_topology,
    topology_from_arrays,
)


def test_both_forms_of_the_two_palm_hand():
    for text in ("2R-(2R,R-(3R,3R,3R),2R)", "2-(2,1-(3,3,3),2)"):
        t = parse_topology(text)
        assert t.parents == (0, 1, 1, 1, 3, 3, 3)
        assert t.joint_counts == (2, 2, 1, 2, 3, 3, 3)
    t = parse_topology("2-(2,1-(3,3,3),2)")
    assert format_topology(t) == "2R-(2R,R-(3R,3R,3R),2R)"
    assert format_topology(t, numeric=True) == "2-(2,1-(3,3,3),2)"


def test_breadth_first_numbering_as_in_the_paper():
    t = parse_topology("2-(1-(2,2),2)")
    assert t.parents == (0, 1, 1, 2, 2)
    assert t.joint_counts == (2, 1, 2, 2, 2)
    deep = parse_topology("0-(1-(1-(1,1),1),1-(1,1))")
    assert deep.parents == (0, 0, 1, 1, 2, 2, 3, 3)


def test_no_wrist_single_edge_and_typed_edges():
    assert parse_topology("0-(2R,2R)").parents == (0, 0)
    assert not parse_topology("0-(2,2)").has_wrist
    single = parse_topology("3R")
    assert single.parents == (0,) and single.joints == ("RRR",)
    assert parse_topology("3") == single
    typed = parse_topology("2RP-(R,RP,P2R)")
    assert typed.joints == ("RRP", "R", "RP", "PRR")
    assert format_topology(typed) == "2RP-(R,RP,P2R)"
    assert format_topology(typed, numeric=True) == "2RP-(1,RP,P2R)"
    assert parse_topology(" 2rp - ( r , 2 ) ").joints == ("RRP", "R", "RR")


def test_serial_trees_only_when_asked():
    t = parse_topology("R-(R)", reduced=False)
    assert t.parents == (0, 1)
    assert format_topology(t) == "R-(R)"
    with pytest.raises(NotationError) as err:
        parse_topology("R-(R)")
    assert err.value.position == 2  # the '(' of the split with one branch


@pytest.mark.parametrize(
    ("text", "position"),
    [
        ("", 0),
        ("2-(", 3),
        ("2-()", 3),
        ("2X", 1),
        ("0", 1),
        ("0-(3,3", 6),
        ("R2", 1),
        ("2-(3,3))", 7),
        ("2-(3;3)", 4),
        ("2-(0,3)", 3),
        ("2-3", 2),
        ("2-(3,,3)", 5),
        ("0R-(3,3)", 0),
    ],
)
def test_malformed_strings_point_at_the_offending_character(text, position):
    with pytest.raises(NotationError) as err:
        parse_topology(text)
    assert err.value.position == position
    assert err.value.text == text
    assert err.value.reason
    assert f"character {position + 1}" in str(err.value)


def test_notation_error_is_a_topology_error():
    with pytest.raises(TopologyError):
        parse_topology("2-(")
    with pytest.raises(HandsynthError):
        parse_topology("Q")
    with pytest.raises(TopologyError):
        parse_topology(42)  # type: ignore[arg-type]


def test_topology_from_arrays_accepts_strings():
    expected = Topology([0, 1, 1, 2, 2], [2, 1, 2, 2, 2])
    for p, j in [
        ("0,1,1,2,2", "2,1,2,2,2"),
        ("{0,1,1,2,2}", "{2,1,2,2,2}"),
        ("[0 1 1 2 2]", "(2, 1, 2, 2, 2)"),
        ([0, 1, 1, 2, 2], ["2R", "R", 2, "RR", 2]),
    ]:
        assert topology_from_arrays(p, j) == expected
    assert topology_from_arrays("0,1", "R,R", reduced=False).parents == (0, 1)
    with pytest.raises(TopologyError, match="entry 2"):
        topology_from_arrays("0,x,1", "1,1,1")
    with pytest.raises(TopologyError, match="empty"):
        topology_from_arrays("{}", "")
    with pytest.raises(TopologyError, match="unbalanced"):
        topology_from_arrays("{0,0", "1,1")


def test_user_numbering_is_kept_and_printing_follows_it():
    # forward-pointing parents: edge 1 hangs from edge 3
    t = Topology([3, 3, 0], [1, 2, 3])
    assert format_topology(t, numeric=True) == "3-(1,2)"
    assert t.parents == (3, 3, 0)


# -- round trips ---------------------------------------------------------------------------
@st.composite
def trees(draw, max_edges=12):
    """Random reduced or unreduced trees with random numbering and joint types."""
    e = draw(st.integers(1, max_edges))
    parents = [0] + [draw(st.integers(0, i - 1)) for i in range(2, e + 1)]
    joints = [draw(st.text(alphabet="RP", min_size=1, max_size=4)) for _ in range(e)]
    perm = draw(st.permutations(range(1, e + 1)))  # renumber: edge k becomes perm[k-1]
    new_parents = [0] * e
    new_joints = [""] * e
    for k in range(1, e + 1):
        p = parents[k - 1]
        new_parents[perm[k - 1] - 1] = 0 if p == 0 else perm[p - 1]
        new_joints[perm[k - 1] - 1] = joints[k - 1]
    return Topology.unreduced(new_parents, new_joints)


@settings(max_examples=150, deadline=None)
@given(trees())
def test_format_then_parse_keeps_the_tree_and_its_child_order(t):
    for numeric in (False, True):
        text = format_topology(t, numeric=numeric)
        back = parse_topology(text, reduced=False)
        assert is_isomorphic(back, t)
        assert format_topology(back, numeric=numeric) == text
        # back is breadth-first numbered: the round trip from it is exact
        assert parse_topology(format_topology(back, numeric=numeric), reduced=False) == back


def test_round_trip_of_reduced_breadth_first_trees_is_exact():
    for text in ("2R-(2R,R-(3R,3R,3R),2R)", "0-(1-(2,RP),P-(R,R,R))", "5R", "0-(R,R)"):
        t = parse_topology(text)
        assert parse_topology(format_topology(t)) == t
        assert parse_topology(format_topology(t, numeric=True)) == t
        assert format_topology(t) == text.replace("0-(1-(2,RP)", "0-(R-(2R,RP)")
