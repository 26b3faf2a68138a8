"""Hand topologies: model, notation, canonical form, enumeration, solvability, mobility."""

from handsynth.topology._model import (
    JOINT_TYPES,
    Topology,
    check_topology_arrays,
    format_edge_joints,
    parse_edge_joints,
)

__all__ = [
    "JOINT_TYPES",
    "Topology",
    "check_topology_arrays",
    "format_edge_joints",
    "parse_edge_joints",
]
