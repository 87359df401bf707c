"""OpenPortals core: portals in the empty space of a voxelized scene (Noël & Biri, ISMM 2015).

Pure NumPy (plus connected-components-3d); never imports Blender. The subpackages follow the
data, in the order it flows:

- :mod:`core.voxels` - world triangles to a leak-free voxel grid (:func:`voxelize`, the one
  triangle policy, :func:`keep_reachable`, :func:`leak_report`);
- :mod:`core.analysis` - the paper's stages: D∞ (Definition 2), Ω∞ and the opening forest
  (4, 7), LΩ, region roots and Lf (5-9), portals and the region graph (10-12), all run by
  :func:`analyze`, whose :class:`AnalysisResult` knows its grid's frame in the world; then
  the region hierarchy over the paper's regions (:func:`region_hierarchy`,
  :func:`merge_regions`: ``merge=0`` is the paper, the default the spaces a person would name);
- :mod:`core.rays` - Section 4: rays against the triangles (:class:`RayScene`, Embree via
  embreex or NumPy), routes, :func:`sample_local_rays` and :func:`sample_portal_rays` (with
  solid-angle pdfs), :func:`trace_outcomes`, :func:`ray_bundle`, :func:`check_passage`;
- :mod:`core.lights` - the openings to the world as rectangles for a renderer's light
  portals (:func:`light_portals`; :func:`extract_light_portals` from the triangles, in
  the frame of a building not square to the world's axes);
- :mod:`core.io` - polygons in world units, PLY, the JSON region graph, pictures;
- :mod:`core.scenes` - the sample scenes as plain arrays.

:class:`Settings` and :func:`extract` (triangles to an :class:`Extraction`) are the one
pipeline call that the add-on, the command line, the demo and the tests share;
:mod:`core.budget` holds the memory figures and :func:`suggest_resolution`; :func:`shutdown` stops
the worker processes that large analyses start (the private :mod:`core._runtime` runs them).
"""

from . import budget, scenes
from ._runtime.workers import shutdown
from .analysis import (
                       DEFAULT_MERGE,
                       AnalysisResult,
                       ForestLabeling,
                       OpeningForest,
                       Portal,
                       Region,
                       RegionHierarchy,
                       analyze,
                       chessboard_distance,
                       cut_hierarchy,
                       extract_portals,
                       forest_labeling,
                       forest_roots,
                       merge_regions,
                       opening_forest,
                       opening_labeling,
                       passage_radius,
                       region_graph,
                       region_hierarchy,
                       region_roots,
                       watershed_labels,
)
from .budget import estimate_bytes, suggest_resolution
from .extract import Cancelled, Extraction, Job, extract
from .lights import LightPortal, LightPortals, extract_light_portals, light_portals, wall_frame
from .rays import (
                       OUTCOMES,
                       PassageClosedWarning,
                       RayBundle,
                       RayHits,
                       RayOutcomes,
                       Rays,
                       RayScene,
                       Route,
                       ShadowWarning,
                       Through,
                       check_passage,
                       ray_bundle,
                       reaches_box,
                       route,
                       sample_local_rays,
                       sample_portal_rays,
                       sample_rays,
                       trace_outcomes,
)
from .settings import Settings
from .voxels import Mesh, VoxelGrid, clean_mesh, keep_reachable, leak_report, voxelize

__all__ = [
    # voxels
    "Mesh", "RayHits", "RayScene", "VoxelGrid", "clean_mesh", "keep_reachable", "leak_report", "voxelize",
    # analysis
    "AnalysisResult", "ForestLabeling", "OpeningForest", "Portal", "Region", "analyze", "chessboard_distance",
    "extract_portals", "forest_labeling", "forest_roots", "opening_forest", "opening_labeling",
    "region_graph", "region_roots",
    # the region hierarchy (the spaces a person would name) and the watershed labeling
    "DEFAULT_MERGE", "RegionHierarchy", "cut_hierarchy", "merge_regions", "passage_radius",
    "region_hierarchy", "watershed_labels",
    # rays
    "OUTCOMES", "PassageClosedWarning", "RayBundle", "RayOutcomes", "Rays", "Route", "ShadowWarning", "Through",
    "check_passage", "ray_bundle", "reaches_box", "route", "sample_local_rays", "sample_portal_rays",
    "sample_rays", "trace_outcomes",
    # light portals
    "LightPortal", "LightPortals", "extract_light_portals", "light_portals", "wall_frame",
    # the pipeline
    "Cancelled", "Extraction", "Job", "Settings", "budget", "estimate_bytes", "extract", "scenes",
    "shutdown", "suggest_resolution",
]
