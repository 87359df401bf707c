"""After the analysis: the openings as rectangles for a renderer's light portals (Cycles)."""

from .portals import LightPortal, LightPortals, light_portals, light_portals_of_labels

__all__ = ["LightPortal", "LightPortals", "light_portals", "light_portals_of_labels"]
