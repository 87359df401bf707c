"""After the analysis: the openings as rectangles for a renderer's light portals (Cycles)."""

from .frame import turn, turned, wall_frame
from .portals import LightPortal, LightPortals, light_portals, light_portals_of_labels

__all__ = ["LightPortal", "LightPortals", "light_portals", "light_portals_of_labels", "turn", "turned", "wall_frame"]
