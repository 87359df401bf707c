"""The JSON region graph written beside the portal meshes (no bpy), and its reader.

Schema: docs/addon.md ("Export schema"). World units throughout, the grid's frame included,
so a renderer can place the regions and portals without the .blend.
"""

from __future__ import annotations

import json

import numpy as np

SCHEMA = "openportals.region-graph"
SCHEMA_VERSION = 2  # 2: "polygons" are the portals' simple polygons (any corner count), not rectangles


def region_graph_dict(extraction):
    """The JSON sidecar as a dict (see docs/addon.md, "Export schema")."""
    g = extraction.grid
    vs = g.voxel_size
    ng = extraction.portal_ngons
    rings = np.split(np.round(ng.vertices, 9), np.cumsum(ng.sizes)[:-1]) if len(ng) else []
    portals = []
    for i, p in enumerate(extraction.portals):
        sel = np.flatnonzero(ng.group == i)
        portals.append({
            "id": i,
            "name": portal_name(p.regions),
            "regions": [int(p.regions[0]), int(p.regions[1])],
            "area": float(p.area) * vs * vs,
            "face_count": int(p.face_count),
            "centroid": [float(x) for x in p.centroid],
            "normal": [float(x) for x in p.normal],
            "passage_radius": int(p.passage_radius),
            "passage_radius_world": float(p.passage_radius) * vs,
            "polygons": [rings[j].tolist() for j in sel],
            "polygon_axes": ng.axis[sel].astype(int).tolist(),
        })
    regions = [{
        "label": int(r.label),
        "voxel_count": int(r.voxel_count),
        "volume": float(r.world_volume),
        "opening": int(r.root_opening),
        "opening_world": float(r.root_opening) * vs,
        "neighbours": {str(int(k)): float(a) * vs * vs for k, a in r.neighbours.items()},
    } for r in extraction.regions]
    return {
        "schema": SCHEMA,
        "version": SCHEMA_VERSION,
        "grid": {"origin": [float(x) for x in g.origin], "voxel_size": float(vs),
                 "shape": list(g.shape), "border": extraction.settings.border,
                 "labeling": extraction.settings.labeling, "merge": float(extraction.settings.merge)},
        "units": {"length": "scene units (Blender: metres)", "area": "scene units squared",
                  "volume": "scene units cubed", "opening": "voxels (opening_world: scene units)"},
        "regions": regions,
        "portals": portals,
        "stats": extraction.stats,
    }


def write_json(path, extraction):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(region_graph_dict(extraction), f, indent=1)
    return path


def read_json(path):
    """Load a sidecar and check its schema name and version."""
    with open(path, encoding="utf-8") as f:
        d = json.load(f)
    if d.get("schema") != SCHEMA or int(d.get("version", 0)) > SCHEMA_VERSION:
        raise ValueError(f"{path}: not an OpenPortals region graph (version {SCHEMA_VERSION})")
    return d


def portal_name(regions):
    a, b = regions
    return f"Portal {a}-{b}"
