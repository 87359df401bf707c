"""One entry point for the whole analysis: distance, opening + forest, labelings, portals."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ._validate import as_solid, check_border
from .distance import chessboard_distance
from .labeling import forest_labeling, forest_roots, opening_labeling, region_roots
from .opening import opening_forest
from .watershed import watershed_labels
from .portals import extract_portals, region_graph
from .hierarchy import DEFAULT_MERGE, cut_hierarchy, region_hierarchy

STAGES = ("distance", "opening", "labels", "portals", "hierarchy")
LABELINGS = ("forest", "watershed")


@dataclass(frozen=True)
class AnalysisResult:
    """Everything :func:`analyze` computes, in voxel units, indexed like ``solid``.

    Attributes
    ----------
    distance : D∞ (Definition 2), 0 on S.
    opening : Ω∞ (Definition 4), 0 on S.
    forest : int64, flat C-order index of the parent (Definition 7); self on roots and S.
        Made on first access from ``parents``.
    parents : the same forest as the core keeps it: int32 (int64 for 2**31 voxels or more).
    opening_labels : int32, LΩ (Definitions 5-6), 0 on S; computed on first access.
    region_roots : int32, region-root labels (Definition 8) on root voxels, 0 elsewhere.
    labels : int32, the regions at the chosen ``merge`` level, 0 on S (``merge=0``: Definition
        9 with the connectivity rule, or the watershed labeling).
    portals : tuple of :class:`core.Portal` of ``labels``, sorted by region pair (Definition 12).
    regions : tuple of :class:`core.Region`, the region graph of ``labels``, in label order.
    border : the border convention used.
    stats : dict with seconds per stage, region and portal counts (``regions`` at the chosen
        level, ``paper_regions`` the leaves), and what the connectivity rule did
        (``reassigned_voxels``, ``detached_parts``).
    paper_labels : int32, the leaves of the hierarchy: Definition 9 with the connectivity
        rule (``labeling="forest"``) or the watershed labeling; ``labels`` is
        ``mapping[paper_labels]`` for ``mapping = core.cut_hierarchy(hierarchy, merge)``.
    hierarchy : :class:`core.RegionHierarchy` over ``paper_labels``.
    merge : the level ``labels`` is cut at (0 = ``paper_labels``).
    labeling : ``"forest"`` (Definition 9) or ``"watershed"``.

    Notes
    -----
    ``forest`` (8 bytes a voxel) and ``opening_labels`` (4) are made when first read, so a
    caller that needs only the regions and portals does not pay for them.
    """

    distance: np.ndarray = field(repr=False)
    opening: np.ndarray = field(repr=False)
    parents: np.ndarray = field(repr=False)
    region_roots: np.ndarray = field(repr=False)
    labels: np.ndarray = field(repr=False)
    portals: tuple = field(repr=False)
    regions: tuple = field(repr=False)
    border: str
    stats: dict
    paper_labels: np.ndarray = field(default=None, repr=False)
    hierarchy: object = field(default=None, repr=False)
    merge: float = 0.0
    labeling: str = "forest"

    @cached_property
    def forest(self) -> np.ndarray:
        return self.parents.astype(np.int64)

    @cached_property
    def opening_labels(self) -> np.ndarray:
        return opening_labeling(self.opening)

    @property
    def nbytes(self) -> int:
        """Bytes held by the arrays made so far (portal faces included)."""
        arrays = [self.distance, self.opening, self.parents, self.region_roots, self.labels]
        if self.paper_labels is not None and self.paper_labels is not self.labels:
            arrays.append(self.paper_labels)
        arrays += [self.__dict__[k] for k in ("forest", "opening_labels") if k in self.__dict__]
        return sum(a.nbytes for a in arrays) + sum(p.faces.nbytes for p in self.portals)


def analyze(solid, border: str = "empty", merge: float = DEFAULT_MERGE,
            labeling: str = "forest") -> AnalysisResult:
    """Run the paper's Sections 3.1-3.4 on a voxel grid, then merge regions (core.hierarchy).

    Parameters
    ----------
    solid : (nx, ny, nz) array of bool (True = scene voxel S)
        Any shape with every axis at least 1. Integer or float arrays holding only 0 and 1
        are accepted; a non-contiguous view is copied.
    border : {"empty", "solid"}
        What lies outside the grid: nothing (``"empty"``, the paper's convention; the grid
        must then hold a scene voxel) or scene (``"solid"``, as if padded by one layer of S).
    merge : float in [0, 1]
        The level of the region hierarchy to return (:func:`core.cut_hierarchy`): 0 gives the
        paper's regions exactly; the default (0.45, ``core.DEFAULT_MERGE``) joins slivers,
        passages and recesses to a neighbour and merges two regions when the largest ball
        passing between them is more than 55 % as wide as the largest ball of the larger one
        (see :mod:`core.hierarchy` for the rule and what it means in metres).
    labeling : {"forest", "watershed"}
        The leaves: the opening-forest labeling (Definition 9, the paper's) or the paper's
        future-work watershed of the opening map seeded by the region roots
        (:func:`core.watershed_labels`).

    Returns
    -------
    AnalysisResult

    Examples
    --------
    Two rooms joined by a one-voxel door:

    >>> import numpy as np
    >>> s = np.zeros((9, 5, 5), bool); s[4] = True; s[4, 2, 2] = False
    >>> res = analyze(s, border="solid", merge=0)
    >>> int(res.labels.max()), [p.regions for p in res.portals]
    (3, [(1, 2), (2, 3)])
    >>> [p.regions for p in analyze(s, border="solid").portals]  # merged: the doorway joins a room
    [(1, 2)]
    """
    solid = as_solid(solid)
    border = check_border(border)
    if labeling not in LABELINGS:
        raise ValueError(f"labeling must be one of {LABELINGS}; got {labeling!r}")
    times = {}
    t = time.perf_counter()
    dist = chessboard_distance(solid, border=border)
    times["distance"] = time.perf_counter() - t

    t = time.perf_counter()
    of = opening_forest(dist)
    times["opening"] = time.perf_counter() - t

    t = time.perf_counter()
    roots = forest_roots(of.opening, dist)
    rr = region_roots(of.opening, roots)
    fl = forest_labeling(of.forest, rr, solid, of.opening)
    leaves = fl.labels if labeling == "forest" else watershed_labels(of.opening, rr, solid)
    times["labels"] = time.perf_counter() - t

    t = time.perf_counter()
    portals = extract_portals(leaves, of.opening)
    regions = region_graph(leaves, portals, rr, of.opening)
    times["portals"] = time.perf_counter() - t

    t = time.perf_counter()
    tree = region_hierarchy(leaves, of.opening, rr, portals, regions)
    times["hierarchy"] = time.perf_counter() - t
    stats = {"shape": tuple(int(n) for n in solid.shape), "seconds": times,
             "regions": len(regions), "portals": len(portals), "paper_regions": len(regions),
             "reassigned_voxels": fl.reassigned_voxels, "detached_parts": fl.detached_parts}
    res = AnalysisResult(distance=dist, opening=of.opening, parents=of.forest, region_roots=rr,
                         labels=leaves, portals=portals, regions=regions, border=border,
                         stats=stats, paper_labels=leaves, hierarchy=tree, merge=0.0,
                         labeling=labeling)
    return merge_regions(res, merge) if merge != 0 else res


def merge_regions(result: AnalysisResult, merge: float = DEFAULT_MERGE) -> AnalysisResult:
    """Another level of the region hierarchy, without recomputing distance and opening.

    Parameters
    ----------
    result : :class:`AnalysisResult` from :func:`analyze` (any ``merge``).
    merge : float in [0, 1], as in :func:`analyze`.

    Returns
    -------
    AnalysisResult equal to ``analyze(solid, border, merge=merge, labeling=...)``: new
    ``labels``, ``portals``, ``regions``, ``merge`` and region/portal counts in ``stats``.
    """
    t = time.perf_counter()
    mapping = cut_hierarchy(result.hierarchy, merge)
    leaves = result.paper_labels
    labels = leaves if float(merge) == 0 else mapping[leaves]
    portals = extract_portals(labels, result.opening)
    regions = region_graph(labels, portals, result.region_roots, result.opening)
    stats = dict(result.stats, regions=len(regions), portals=len(portals))
    stats["seconds"] = dict(stats["seconds"], merge=time.perf_counter() - t)
    return replace(result, labels=labels, portals=portals, regions=regions, merge=float(merge),
                   stats=stats)
