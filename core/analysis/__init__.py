"""Stages 2-5, the paper's Sections 3.1-3.4: distance, opening and forest, labelings, portals;
then the region hierarchy over the paper's regions (the spaces a person would name)."""

from .distance import chessboard_distance
from .hierarchy import DEFAULT_MERGE, RegionHierarchy, cut_hierarchy, passage_radius, region_hierarchy
from .labeling import ForestLabeling, forest_labeling, forest_roots, opening_labeling, region_roots
from .opening import OpeningForest, opening_forest
from .pipeline import analyze, merge_regions
from .portals import Portal, Region, extract_portals, region_graph
from .result import AnalysisResult
from .watershed import watershed_labels

__all__ = ["DEFAULT_MERGE", "AnalysisResult", "ForestLabeling", "OpeningForest", "Portal", "Region",
           "RegionHierarchy", "analyze", "chessboard_distance", "cut_hierarchy", "extract_portals",
           "forest_labeling", "forest_roots", "merge_regions", "opening_forest", "opening_labeling",
           "passage_radius", "region_graph", "region_hierarchy", "region_roots", "watershed_labels"]
