"""One entry point for the whole analysis: distance, opening + forest, labelings, portals."""

from __future__ import annotations

import time

import numpy as np

from ..budget import check_analysis, release_free_memory
from ..voxels.grid import VoxelGrid, as_solid
from .distance import chessboard_distance
from .labeling import forest_labeling, forest_roots, opening_labeling, region_roots
from .opening import opening_forest
from .parallel import resolve_threads
from .portals import extract_portals, region_graph
from .result import AnalysisResult
from .validate import check_border

STAGES = ("distance", "opening", "labels", "portals")
LABELINGS = ("forest", "opening")


def check_labeling(labeling: str) -> str:
    if labeling not in LABELINGS:
        raise ValueError(f"labeling must be one of {LABELINGS}; got {labeling!r}")
    return labeling


def analyze(grid, border: str = "empty", *, labeling: str = "forest", max_bytes=None,
            threads=None) -> AnalysisResult:
    """Run the paper's Sections 3.1-3.4 on a voxel grid.

    Parameters
    ----------
    grid : :class:`core.VoxelGrid`, or an (nx, ny, nz) array of bool (True = scene voxel S)
        A bare array gets the unit frame (origin 0, voxel size 1). Any shape with every axis
        at least 1; integer or float arrays holding only 0 and 1 are accepted; a
        non-contiguous view is copied.
    border : {"empty", "solid"}
        What lies outside the grid: nothing (``"empty"``, the paper's convention; the grid
        must then hold a scene voxel) or scene (``"solid"``, as if padded by one layer of S).
    labeling : {"forest", "opening"}
        The regions ``labels`` holds: the opening-forest labeling Lf (Definition 9, with the
        connectivity rule), or the opening labeling LΩ (Definition 6).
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
    >>> res = analyze(s, border="solid")
    >>> int(res.labels.max()), [p.regions for p in res.portals]
    (3, [(1, 2), (2, 3)])
    """
    border, labeling = check_border(border), check_labeling(labeling)
    threads = resolve_threads(threads)
    shape = np.shape(grid.solid if isinstance(grid, VoxelGrid) else grid)
    if len(shape) == 3:  # before as_solid, which may copy; it refuses other ranks
        check_analysis(shape, max_bytes, threads)
    if not isinstance(grid, VoxelGrid):
        grid = VoxelGrid(as_solid(grid))
    else:
        grid = grid.with_solid(as_solid(grid.solid))
    return analyze_checked(grid, border, labeling, threads)


def analyze_checked(grid: VoxelGrid, border: str, labeling: str, threads: int = 1) -> AnalysisResult:
    """:func:`analyze` after its arguments are checked (``grid.solid`` from ``as_solid``)."""
    solid = grid.solid
    times = {}
    t = time.perf_counter()
    dist = chessboard_distance(solid, border=border, threads=threads)
    release_free_memory()
    times["distance"] = time.perf_counter() - t

    t = time.perf_counter()
    of = opening_forest(dist, threads=threads)
    release_free_memory()
    times["opening"] = time.perf_counter() - t

    t = time.perf_counter()
    rr = region_roots(of.opening, forest_roots(of.opening, dist))
    release_free_memory()
    fl = forest_labeling(of.forest, rr, solid, of.opening)
    moved, parts = fl.reassigned_voxels, fl.detached_parts
    labels = fl.labels if labeling == "forest" else opening_labeling(of.opening)
    del fl  # its definition_labels would stay alive through the portals (4 bytes a voxel)
    release_free_memory()
    times["labels"] = time.perf_counter() - t

    t = time.perf_counter()
    portals = extract_portals(labels)
    # LΩ regions are their own roots: every voxel of an opening region has the same opening
    regions = region_graph(labels, portals, rr if labeling == "forest" else labels, of.opening)
    times["portals"] = time.perf_counter() - t

    stats = {
        "shape": tuple(int(n) for n in solid.shape),
        "seconds": times,
        "regions": len(regions),
        "portals": len(portals),
        "reassigned_voxels": moved,
        "detached_parts": parts,
        "threads": threads,
    }
    return AnalysisResult(grid=grid, distance=dist, opening=of.opening, parents=of.forest, region_roots=rr,
                          labels=labels, portals=portals, regions=regions, border=border,
                          labeling=labeling, stats=stats)
