"""Exports of a kinematic design: URDF, drawing geometry, an interactive HTML viewer."""

from handsynth.export._geometry import HandDrawing, hand_drawing, joint_anchors
from handsynth.export._urdf import design_urdf
from handsynth.export._viewer import viewer_html

__all__ = [
    "HandDrawing",
    "design_urdf",
    "hand_drawing",
    "joint_anchors",
    "viewer_html",
]
