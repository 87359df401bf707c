"""Results as plain data for others: polygons in world units, PLY, the JSON region graph, pictures."""

from .export import export, read_export
from .graph import read_json, region_graph_dict, write_json
from .ngons import NGons, portal_ngons
from .picture import region_colours, region_colours_linear, write_png
from .ply import read_ply, write_ply
from .polygons import Polygons, overlay_polygons, portal_polygons

__all__ = ["NGons", "Polygons", "export", "overlay_polygons", "portal_ngons", "portal_polygons", "read_export",
           "read_json", "read_ply", "region_colours", "region_colours_linear", "region_graph_dict", "write_json",
           "write_ply", "write_png"]
