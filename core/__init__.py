"""OpenPortals core: portals in the empty space of a voxelized scene (Noël & Biri, ISMM 2015).

Pure NumPy (plus connected-components-3d); never imports Blender. Stages, in the order
data flows through them:

- :func:`chessboard_distance` - D∞ (Definition 2)
- :func:`opening_forest` - Ω∞ and an opening forest Ωf (Definitions 4 and 7)
- :func:`opening_labeling`, :func:`region_roots`, :func:`forest_labeling` - LΩ, region roots, Lf (5-9)
- :func:`extract_portals`, :func:`region_graph` - opening portals and the region graph (10-12)

:func:`voxelize` (leak-free, 6-separating) and :func:`keep_reachable` turn a triangle mesh into
the grid the stages read; :class:`RayScene` casts rays at a mesh (Embree via embreex, or NumPy).

:func:`analyze` runs them all and is what the add-on, the command line and the tests call.

After the analysis: :func:`sample_rays` (local or through portals, with solid-angle pdfs) and
:func:`trace_outcomes` (what each ray does against the real triangles) - Section 4;
:func:`check_passage` and :func:`leak_report` say where the method fails (closed gaps, leaks);
:mod:`core.samples` holds the sample scenes as plain arrays, :mod:`core.synthetic` synthetic
grids, :mod:`core.picture` region colours and PNG pictures, :mod:`core.budget` the memory
figures.
"""

from .distance import chessboard_distance
from .labeling import ForestLabeling, forest_labeling, forest_roots, opening_labeling, region_roots
from .opening import OpeningForest, opening_forest
from .pipeline import AnalysisResult, analyze
from .portals import Portal, Region, extract_portals, region_graph

from . import budget, picture

# --- rays and voxelization (issue 3) ---
from .budget import estimate_bytes, suggest_resolution
from .raytrace import RayHits, RayScene
from .voxelize import VoxelGrid, keep_reachable, voxelize

# --- sample scenes and ray sampling (issue 5) ---
from . import samples
from .sampling import RayOutcomes, Rays, sample_rays, trace_outcomes
from .diagnostics import PassageClosedWarning, check_passage, leak_report

__all__ = [
    "AnalysisResult", "ForestLabeling", "OpeningForest", "Portal", "Region",
    "analyze", "chessboard_distance", "extract_portals", "forest_labeling", "forest_roots",
    "opening_forest", "opening_labeling", "region_graph", "region_roots",
]

__all__ += ["RayHits", "RayScene", "VoxelGrid", "estimate_bytes", "keep_reachable", "suggest_resolution", "voxelize"]
__all__ += ["PassageClosedWarning", "RayOutcomes", "Rays", "check_passage", "leak_report",
            "sample_rays", "samples", "trace_outcomes"]

# --- region hierarchy and watershed labeling (issue 12) ---
from .hierarchy import DEFAULT_MERGE, RegionHierarchy, cut_hierarchy, passage_radius, region_hierarchy
from .pipeline import merge_regions
from .watershed import watershed_labels

__all__ += ["DEFAULT_MERGE", "RegionHierarchy", "cut_hierarchy", "merge_regions", "passage_radius",
            "region_hierarchy", "watershed_labels"]
