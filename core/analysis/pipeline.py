"""One entry point for the whole analysis: distance, opening + forest, labelings, portals."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .._runtime.chunked import lookup
from .._runtime.memory import kept_pages, release_free_memory, small_pages
from .._runtime.threads import resolve_threads
from ..budget import check_analysis
from ..voxels.grid import VoxelGrid, as_solid, border_values
from .distance import check_border, chessboard_distance
from .headroom import lintel_voxels
from .hierarchy import DEFAULT_MERGE, check_merge, cut_hierarchy, region_hierarchy
from .labeling import forest_labeling, forest_region_roots, opening_labeling
from .opening import opening_forest
from .portals import extract_portals, merged_portals, merged_regions, region_graph
from .result import AnalysisResult
from .watershed import watershed_labels

STAGES = ("distance", "opening", "labels", "portals", "hierarchy")
LABELINGS = ("forest", "opening", "watershed")


def check_labeling(labeling: str) -> str:
    if labeling not in LABELINGS:
        raise ValueError(f"labeling must be one of {LABELINGS}; got {labeling!r}")
    return labeling


def analyze(grid, border: str = "empty", *, merge: float = DEFAULT_MERGE, labeling: str = "forest",
            max_bytes=None, threads=None) -> AnalysisResult:
    """Run the paper's Sections 3.1-3.4 on a voxel grid, then merge its regions into the
    spaces a person would name (:mod:`core.analysis.hierarchy`).

    Parameters
    ----------
    grid : :class:`core.VoxelGrid`, or an (nx, ny, nz) array of bool (True = scene voxel S)
        A bare array gets the unit frame (origin 0, voxel size 1). Any shape with every axis
        at least 1; integer or float arrays holding only 0 and 1 are accepted; a
        non-contiguous view is copied.
    border : {"empty", "solid"}
        What lies outside the grid: nothing (``"empty"``, the paper's convention; the grid
        must then hold a scene voxel) or scene (``"solid"``, as if padded by one layer of S).
    merge : float in [0, 1]
        The level of the region hierarchy to return (:func:`core.cut_hierarchy`): 0 gives the
        paper's regions exactly; the default (0.45, ``core.DEFAULT_MERGE``) joins slivers,
        passages and recesses to a neighbour and merges two regions when the largest ball
        passing between them is more than 55 % as wide as the largest ball of the larger one
        (see :mod:`core.analysis.hierarchy` for the rule and what it means in metres).
    labeling : {"forest", "opening", "watershed"}
        The leaves of the hierarchy (``paper_labels``): the opening-forest labeling Lf
        (Definition 9, with the connectivity rule), the opening labeling LΩ (Definition 6), or
        the paper's future-work watershed of the opening map seeded by the region roots
        (:func:`core.watershed_labels`).
    max_bytes : int or None
        Memory the analysis may use. A grid that needs more is refused before anything is
        allocated, with the bytes it needs and the largest resolution that fits. None:
        :func:`core.budget.default_analysis_max_bytes`, a share of the available memory.
    threads : int or None
        Threads for the distance and opening sweeps; None uses every core. The result is the
        same for any count.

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
    border, labeling, merge = check_border(border), check_labeling(labeling), check_merge(merge)
    threads = resolve_threads(threads)
    shape = np.shape(grid.solid if isinstance(grid, VoxelGrid) else grid)
    if len(shape) == 3:  # before as_solid, which may copy; it refuses other ranks
        check_analysis(shape, max_bytes, threads)
    if not isinstance(grid, VoxelGrid):
        grid = VoxelGrid(as_solid(grid))
    else:
        solid = as_solid(grid.solid)
        grid = grid if solid is grid.solid else grid.with_solid(solid)
    # Every caller (core.extract, the light portals, the tests) comes through here: the allocator
    # switches hold for all of them (core._runtime.memory).
    with small_pages(), kept_pages():
        return _stages(grid, border, labeling, threads, merge)


def _leaves(labeling, fl, of, rr, solid):
    """The paper's regions of the chosen labeling, and the roots that give their openings."""
    if labeling == "forest":
        return fl.labels, rr
    if labeling == "watershed":
        return watershed_labels(of.opening, rr, solid), rr
    lab = opening_labeling(of.opening)  # LΩ regions are their own roots: one opening each
    return lab, lab


def _stages(grid: VoxelGrid, border: str, labeling: str, threads: int, merge: float) -> AnalysisResult:
    solid = grid.solid
    times = {}
    t = time.perf_counter()
    dist = chessboard_distance(solid, border=border, threads=threads)
    release_free_memory()
    times["distance"] = time.perf_counter() - t

    t = time.perf_counter()
    of = opening_forest(dist, threads=threads)
    # Even inside kept_pages: the opening's freed scratch, in pieces that the region roots'
    # int32 grids do not fit, would stay beside them and raise the peak.
    release_free_memory(force=True)
    times["opening"] = time.perf_counter() - t

    t = time.perf_counter()
    rr, roots_at = forest_region_roots(of.opening, dist)
    release_free_memory()
    fl = forest_labeling(of.forest, rr, solid, of.opening, keep_definition=False, roots_at=roots_at)
    moved, parts = fl.reassigned_voxels, fl.detached_parts
    leaves, roots = _leaves(labeling, fl, of, rr, solid)
    del fl
    release_free_memory()
    times["labels"] = time.perf_counter() - t

    t = time.perf_counter()
    portals = extract_portals(leaves, of.opening, grid.origin, grid.voxel_size)
    # Lf's regions each hold one region root and take its label: its opening is the root's
    known = np.where(roots_at >= 0, of.opening.reshape(-1)[roots_at], 0) if labeling == "forest" else None
    regions = region_graph(leaves, portals, roots, of.opening, grid.voxel_size, root_opening=known)
    release_free_memory()  # the portals' scratch, before the merged labels are made
    times["portals"] = time.perf_counter() - t

    t = time.perf_counter()
    tree = region_hierarchy(leaves, of.opening, roots, portals, regions,
                            outside=border_values(leaves) if border == "empty" else (),
                            lintel=lintel_voxels(grid.voxel_size))
    times["hierarchy"] = time.perf_counter() - t
    stats = {"shape": tuple(int(n) for n in solid.shape), "seconds": times, "regions": len(regions),
             "portals": len(portals), "paper_regions": len(regions), "reassigned_voxels": moved,
             "detached_parts": parts, "threads": threads, "processes": of.processes}
    res = AnalysisResult(grid=grid, distance=dist, opening=of.opening, parents=of.forest, region_roots=rr,
                         labels=leaves, portals=portals, regions=regions, border=border, labeling=labeling,
                         stats=stats, paper_labels=leaves, leaf_roots=roots, hierarchy=tree, merge=0.0,
                         leaf_portals=portals, leaf_regions=regions)
    return merge_regions(res, merge) if merge != 0 else res


def merge_regions(result: AnalysisResult, merge: float = DEFAULT_MERGE) -> AnalysisResult:
    """Another level of the region hierarchy, without recomputing distance and opening.

    Parameters
    ----------
    result : :class:`AnalysisResult` from :func:`analyze` (any ``merge``).
    merge : float in [0, 1], as in :func:`analyze`.

    Returns
    -------
    AnalysisResult equal to ``analyze(grid, border, merge=merge, labeling=...)``: new
    ``labels``, ``portals``, ``regions``, ``merge`` and region and portal counts in ``stats``.
    """
    merge = check_merge(merge)
    t = time.perf_counter()
    leaves, opening, size = result.paper_labels, result.opening, result.voxel_size
    leaf_portals, leaf_regions = result.leaf_portals, result.leaf_regions
    if leaf_portals is None or leaf_regions is None:  # a result made without them
        leaf_portals = extract_portals(leaves, opening, result.origin, size)
        leaf_regions = region_graph(leaves, leaf_portals, result.leaf_roots, opening, size)
    if merge == 0:
        labels, portals, regions = leaves, leaf_portals, leaf_regions
    else:  # the merged labels by a lookup table; their portals and graph from the leaves' (no grid scan)
        mapping = cut_hierarchy(result.hierarchy, merge)
        release_free_memory()  # the last grid is made here: the peak at 512³
        labels = lookup(mapping, leaves)
        portals = merged_portals(leaf_portals, mapping, leaves, opening, result.origin, size)
        regions = merged_regions(leaf_regions, mapping, portals, size)
    stats = dict(result.stats, regions=len(regions), portals=len(portals))
    stats["seconds"] = dict(stats["seconds"], merge=time.perf_counter() - t)
    return replace(result, labels=labels, portals=portals, regions=regions, merge=merge, stats=stats,
                   leaf_portals=leaf_portals, leaf_regions=leaf_regions)
