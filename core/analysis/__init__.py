"""Stages 2-5, the paper's Sections 3.1-3.4: distance, opening and forest, labelings, portals."""

from .distance import chessboard_distance
from .labeling import ForestLabeling, forest_labeling, forest_roots, opening_labeling, region_roots
from .opening import OpeningForest, opening_forest
from .pipeline import analyze
from .portals import Portal, Region, extract_portals, region_graph
from .result import AnalysisResult

__all__ = ["AnalysisResult", "ForestLabeling", "OpeningForest", "Portal", "Region", "analyze",
           "chessboard_distance", "extract_portals", "forest_labeling", "forest_roots", "opening_forest",
           "opening_labeling", "region_graph", "region_roots"]
