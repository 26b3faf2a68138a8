"""The paper's type synthesis tables, recomputed (expectations typed from the paper)."""

import pytest

from handsynth.topology import (
    MobilityRequirement,
    Topology,
    canonical_form,
    is_solvable,
    parse_topology,
    type_synthesis,
)

# Table "Type synthesis results for selected inputs": m b e | Joints j p Candidates
SELECTED_INPUTS = [
    (3, 2, 2, 4, 2, 1, 1),
    (3, 2, 3, 4, 2, 1, 2),
    (3, 3, 3, 6, 3, 1, 1),
    (5, 2, 3, 6, 6, 1, 4),
    (5, 3, 3, 9, 5, 1, 1),
    (5, 3, 4, 9, 45, 2, 9),
    (5, 3, 5, 9, 46, 1, 19),
    (5, 4, 4, 12, 8, 1, 1),
    (5, 4, 5, 12, 187, 3, 14),
    (5, 4, 6, 12, 478, 3, 72),
    (5, 4, 7, 12, 206, 1, 47),
    (6, 3, 4, 10, 58, 2, 4),
    (6, 3, 5, 10, 76, 1, 13),
    (9, 4, 4, 16, 5, 1, 1),
    (9, 4, 5, 16, 250, 3, 26),
    (9, 4, 6, 16, 1442, 3, 237),
    (9, 4, 7, 16, 1313, 1, 292),
    (13, 2, 3, 9, 11, 1, 6),
    (13, 4, 5, 18, 187, 3, 4),
    (13, 4, 6, 18, 1645, 3, 161),
    (13, 4, 7, 18, 2137, 1, 233),
    (13, 6, 7, 27, 781, 5, 2),
    (21, 2, 3, 10, 10, 1, 10),
    (21, 3, 3, 15, 1, 1, 1),
    (21, 3, 4, 15, 45, 2, 24),
    (21, 5, 5, 25, 1, 1, 1),
    (21, 5, 6, 25, 168, 4, 57),
]


@pytest.mark.parametrize(("m", "b", "e", "joints", "j", "p", "candidates"), SELECTED_INPUTS)
def test_type_synthesis_results_for_selected_inputs(m, b, e, joints, j, p, candidates):
    result = type_synthesis(m, b, e, mode="paper")
    row = result.row(e)
    assert (row.joints, row.joint_arrays, row.parent_arrays, row.solvable) == (
        joints,
        j,
        p,
        candidates,
    )
    assert len(result.entries) == candidates
    assert all(entry.solvable for entry in result.entries)


# Table "Solvable topologies for 5 positions, 3 to 5 fingertips" (e <= 5). The table
# prints the label {0,0,1,1,1} beside the tenth b = 4, e = 5 row and no label for
# {0,1,1,1,1}; the text names 0-(3,2-(2,2,3)) = {0,0,1,1,1},{2,3,2,2,3}, and the last five
# arrays under {0,0,1,1,1} would put a 1R or 2R fingertip on the root (unsolvable), so
# they belong to the wrist with four fingers {0,1,1,1,1}.
SOLVABLE_5_POSITIONS = {
    (0, 0, 0): [(3, 3, 3)],
    (0, 0, 1, 1): [(1, 3, 2, 3), (2, 3, 1, 3), (2, 3, 2, 2), (3, 3, 1, 2)],
    (0, 1, 1, 1): [(1, 2, 3, 3), (2, 1, 3, 3), (2, 2, 2, 3), (3, 1, 2, 3), (3, 2, 2, 2)],
    (0, 1, 1, 2, 2): [
        (1, 1, 2, 2, 3),
        (1, 1, 3, 1, 3),
        (1, 1, 3, 2, 2),
        (1, 2, 2, 1, 3),
        (1, 2, 2, 2, 2),
        (1, 2, 3, 1, 2),
        (1, 3, 2, 1, 2),
        (2, 1, 1, 2, 3),
        (2, 1, 2, 1, 3),
        (2, 1, 2, 2, 2),
        (2, 1, 3, 1, 2),
        (2, 2, 1, 1, 3),
        (2, 2, 1, 2, 2),
        (2, 2, 2, 1, 2),
        (2, 3, 1, 1, 2),
        (3, 1, 1, 1, 3),
        (3, 1, 1, 2, 2),
        (3, 1, 2, 1, 2),
        (3, 2, 1, 1, 2),
    ],
    (0, 0, 0, 0): [(3, 3, 3, 3)],
    (0, 0, 0, 1, 1): [(1, 3, 3, 2, 3), (2, 3, 3, 1, 3), (2, 3, 3, 2, 2), (3, 3, 3, 1, 2)],
    (0, 0, 1, 1, 1): [
        (1, 3, 2, 3, 3),
        (2, 3, 1, 3, 3),
        (2, 3, 2, 2, 3),
        (3, 3, 1, 2, 3),
        (3, 3, 2, 2, 2),
    ],
    (0, 1, 1, 1, 1): [
        (1, 2, 3, 3, 3),
        (2, 1, 3, 3, 3),
        (2, 2, 2, 3, 3),
        (3, 1, 2, 3, 3),
        (3, 2, 2, 2, 3),
    ],
    (0, 0, 0, 0, 0): [(3, 3, 3, 3, 3)],
}
TABLE_COUNTS = {(3, 3): 1, (3, 4): 9, (3, 5): 19, (4, 4): 1, (4, 5): 14, (5, 5): 1}


def _table_pairs() -> set:
    return {(p, j) for p, js in SOLVABLE_5_POSITIONS.items() for j in js}


def test_the_45_solvable_topologies_for_5_positions():
    pairs = _table_pairs()
    assert len(pairs) == 45
    found = set()
    for b in (3, 4, 5):
        result = type_synthesis(5, b, "1-5", mode="paper")
        for e in range(b, 6):
            assert result.row(e).solvable == TABLE_COUNTS.get((b, e), 0)
        found |= {(entry.parents, entry.joints) for entry in result.entries}
    assert found == pairs
    # the alternative reading of the table's labels gives unsolvable hands
    for j in SOLVABLE_5_POSITIONS[(0, 1, 1, 1, 1)]:
        assert not is_solvable(Topology((0, 0, 1, 1, 1), j))


def test_complete_mode_finds_the_same_45_topologies():
    # up to five edges the paper's rules miss nothing and count nothing twice
    expected = {canonical_form(Topology(p, j)) for p, j in _table_pairs()}
    found = []
    for b in (3, 4, 5):
        found += [canonical_form(t) for t in type_synthesis(5, b, "1-5").topologies]
    assert len(found) == len(set(found)) == 45
    assert set(found) == expected


def test_design_example_counts_for_up_to_nine_edges():
    # "for b=3, a total of 29 solvable non-isomorphic topologies. For b=4 there are 134
    # ... and for b=5 ... 728"; minimum e is 4 for b=4 and 5 for b=5
    for b, total, e_min in [(3, 29, 3), (4, 134, 4), (5, 728, 5)]:
        result = type_synthesis(5, b, "1-9", mode="paper")
        assert result.summary.solvable == total
        assert min(r.edges for r in result.rows if r.solvable) == e_min


def test_design_example_topology_is_listed():
    selected = parse_topology("2-(1-(2,2),2)")
    assert (selected.parents, selected.joint_counts) == ((0, 1, 1, 2, 2), (2, 1, 2, 2, 2))
    entries = type_synthesis(5, 3, 5, mode="paper").entries
    assert (selected.parents, selected.joint_counts) in {(e.parents, e.joints) for e in entries}
    forms = {canonical_form(t) for t in type_synthesis(5, 3, 5).topologies}
    assert canonical_form(selected) in forms
    # "the simplest ... 0-(3,3,3)"; "some of the most complex ... 3-(2,1-(1,2)) ... or the
    # 0-(3,2-(2,2,3))"
    for text in ("0-(3,3,3)", "3-(2,1-(1,2))", "0-(3,2-(2,2,3))"):
        t = parse_topology(text)
        atlas = type_synthesis(5, t.n_fingertips, t.n_edges).topologies
        assert canonical_form(t) in {canonical_form(x) for x in atlas}


def test_all_topologies_for_two_fingertips_and_three_positions():
    # Figure: 0-(2R,2R), R-(2R,R) and 2R-(R,R)
    expected = {canonical_form(parse_topology(t)) for t in ("0-(2R,2R)", "R-(2R,R)", "2R-(R,R)")}
    for mode in ("paper", "complete"):
        result = type_synthesis(3, 2, "2-3", mode=mode)
        assert {canonical_form(t) for t in result.topologies} == expected
        assert result.summary.solvable == 3


@pytest.mark.parametrize(
    ("m", "b", "e", "arrays"),
    [
        (
            5,
            4,
            6,
            [
                ((0, 0, 1, 1, 2, 2), (1, 1, 2, 3, 2, 3)),
                ((0, 1, 1, 1, 2, 2), (3, 1, 1, 3, 3, 1)),
                ((0, 1, 1, 2, 2, 2), (3, 2, 1, 3, 2, 1)),
                ((0, 1, 1, 2, 2, 2), (2, 2, 2, 2, 2, 2)),
            ],
        ),
        (
            13,
            4,
            5,
            [
                ((0, 1, 1, 1, 1), (2, 4, 4, 4, 4)),
                ((0, 1, 1, 1, 1), (3, 4, 4, 4, 3)),
                ((0, 1, 1, 1, 1), (4, 3, 4, 4, 3)),
                ((0, 1, 1, 1, 1), (4, 4, 4, 4, 2)),
            ],
        ),
        (
            21,
            5,
            6,
            [
                ((0, 0, 0, 0, 1, 1), (2, 5, 5, 5, 4, 4)),
                ((0, 0, 0, 1, 1, 1), (3, 5, 5, 2, 5, 5)),
                ((0, 0, 1, 1, 1, 1), (4, 5, 3, 5, 3, 5)),
                ((0, 1, 1, 1, 1, 1), (5, 5, 3, 4, 3, 5)),
            ],
        ),
    ],
)
def test_examples_of_type_synthesis_are_in_the_atlas(m, b, e, arrays):
    # the table lists them in arbitrary child order: compare up to isomorphism
    forms = {canonical_form(t) for t in type_synthesis(m, b, e).topologies}
    for p, j in arrays:
        assert canonical_form(Topology(p, j)) in forms


# -- mobility examples ("Structural synthesis for free-finger and object-contact tasks") ----
EXAMPLE_1 = {((0, 0, 0), (3, 3, 3)), ((0, 0, 1, 1), (1, 3, 2, 3)), ((0, 1, 1, 1), (1, 2, 3, 3))}


@pytest.mark.parametrize("mode", ["paper", "complete"])
def test_mobility_example_1(mode):
    # m=5, b=3, e 2..4, point contacts with friction (c=3), M=6 exactly, palms >= 5
    req = MobilityRequirement(
        contact=3, mobility=6, mobility_exact=True, palm_mobility=5, palm_exact=False
    )
    result = type_synthesis(5, 3, "2-4", mode=mode, requirement=req)
    assert result.summary.solvable == 10  # "10 of them were solvable"
    ok = {(e.parents, e.joints) for e in result.mobility_ok_entries}
    assert {canonical_form(Topology(*x)) for x in ok} == {
        canonical_form(Topology(*x)) for x in EXAMPLE_1
    }
    assert result.summary.mobility_ok == 3
    if mode == "paper":
        assert ok == EXAMPLE_1
    wristed = [e for e in result.mobility_ok_entries if e.topology.has_wrist]
    assert len(wristed) == 1 and wristed[0].topology.joint_counts[0] == 1
    assert all(e.mobility is not None and e.mobility.M == 6 for e in result.entries)


@pytest.mark.parametrize("mode", ["paper", "complete"])
def test_mobility_example_2(mode):
    # m=9, b=3, e 2..5, soft fingers (c=2), M >= 6, default palm rule
    req = MobilityRequirement(contact=2, mobility=6, mobility_exact=False)
    result = type_synthesis(9, 3, "2-5", mode=mode, requirement=req)
    assert result.summary.solvable == 78  # "78 are solvable"
    assert [(e.parents, e.joints) for e in result.mobility_ok_entries] == [((0, 0, 0), (4, 4, 4))]


def test_mobility_example_3_palm_mobility_exactly_3():
    # p={0,0,1,1}, M=6, the 2-finger palm (edge 1) with M1 = 3 exactly
    req = MobilityRequirement(contact=3, mobility=6, palm_mobility={1: 3}, palm_exact={1: True})
    result = type_synthesis(5, 3, 4, mode="paper", requirement=req)
    palm_hands = [e for e in result.entries if e.parents == (0, 0, 1, 1)]
    assert [e.joints for e in palm_hands] == [
        (1, 3, 2, 3),
        (2, 3, 1, 3),
        (2, 3, 2, 2),
        (3, 3, 1, 2),
    ]
    assert [e.mobility.palms[0].M for e in palm_hands] == [5, 4, 4, 3]
    assert [e.joints for e in palm_hands if e.mobility_ok] == [(3, 3, 1, 2)]
