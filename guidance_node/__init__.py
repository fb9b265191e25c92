"""Guidance: the spiral-dive depth and yaw references (pure core; the node: ``.ros.node``)."""

from guidance_node.profiles import GuidanceConfig, Ramp, Reference, SpiralReference

__all__ = ["GuidanceConfig", "Ramp", "Reference", "SpiralReference"]
