"""handsynth: type, structural and dimensional synthesis of robotic hands with tree topologies."""

from handsynth.errors import HandsynthError
from handsynth.topology import Topology

__all__ = ["HandsynthError", "Topology"]
__version__ = "0.1.0"
