"""Hand topologies: model, notation, canonical form, enumeration, solvability, mobility."""

from handsynth.topology._check import CheckResult, check_topology
from handsynth.topology._mobility import (
    MobilityReport,
    MobilityRequirement,
    MobilitySubgraph,
    meets_mobility,
    mobility_check,
    mobility_report,
    parse_contact,
    parse_mobility,
    parse_palm_mobility,
)
from handsynth.topology._model import (
    JOINT_TYPES,
    Topology,
    check_topology_arrays,
    format_edge_joints,
    parse_edge_joints,
)
from handsynth.topology._solvability import (
    PlantedStats,
    SolvabilityReport,
    Subgraph,
    edge_weight,
    is_solvable,
    planted_stats,
    root_margin,
    solvability,
    solvability_weights,
    subgraph_positions,
    tree_positions,
)

__all__ = [
    "JOINT_TYPES",
    "CheckResult",
    "MobilityReport",
    "MobilityRequirement",
    "MobilitySubgraph",
    "PlantedStats",
    "SolvabilityReport",
    "Subgraph",
    "Topology",
    "check_topology",
    "check_topology_arrays",
    "edge_weight",
    "format_edge_joints",
    "is_solvable",
    "meets_mobility",
    "mobility_check",
    "mobility_report",
    "parse_contact",
    "parse_edge_joints",
    "parse_mobility",
    "parse_palm_mobility",
    "planted_stats",
    "root_margin",
    "solvability",
    "solvability_weights",
    "subgraph_positions",
    "tree_positions",
]
