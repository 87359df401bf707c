"""After the analysis: the openings as rectangles for a renderer's light portals (Cycles)."""

from .frame import turn, turned, wall_frame
from .pipeline import extract_light_portals
from .portals import LightPortal, LightPortals, light_portals, light_portals_of_labels
from .rooms import Rooms, openings_of_rooms
from .sun import Sun, find_sun, without_sun

__all__ = ["LightPortal", "LightPortals", "extract_light_portals", "light_portals", "light_portals_of_labels",
           "Rooms", "Sun", "openings_of_rooms", "find_sun", "turn", "turned", "wall_frame", "without_sun"]
