"""One entry point for the whole analysis: distance, opening + forest, labelings, portals."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from . import budget
from ._validate import as_solid, check_border
from .distance import chessboard_distance
from .labeling import forest_labeling, forest_roots, opening_labeling, region_roots
from .opening import opening_forest
from .parallel import resolve_threads
from .portals import extract_portals, region_graph

STAGES = ("distance", "opening", "labels", "portals")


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
    labels : int32, the regions (Definition 9 with the connectivity rule), 0 on S.
    portals : tuple of :class:`core.Portal`, sorted by region pair (Definition 12).
    regions : tuple of :class:`core.Region`, the region graph, in label order.
    border : the border convention used.
    stats : dict with seconds per stage, region and portal counts, and what the
        connectivity rule did (``reassigned_voxels``, ``detached_parts``).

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
        arrays += [self.__dict__[k] for k in ("forest", "opening_labels") if k in self.__dict__]
        return sum(a.nbytes for a in arrays) + sum(p.faces.nbytes for p in self.portals)


def analyze(solid, border: str = "empty", *, max_bytes=None, threads=None) -> AnalysisResult:
    """Run the paper's Sections 3.1-3.4 on a voxel grid.

    Parameters
    ----------
    solid : (nx, ny, nz) array of bool (True = scene voxel S)
        Any shape with every axis at least 1. Integer or float arrays holding only 0 and 1
        are accepted; a non-contiguous view is copied.
    border : {"empty", "solid"}
        What lies outside the grid: nothing (``"empty"``, the paper's convention; the grid
        must then hold a scene voxel) or scene (``"solid"``, as if padded by one layer of S).
    max_bytes : int or None
        Memory the analysis may use. A grid that needs more is refused before anything is
        allocated, with the bytes it needs and the largest resolution that fits. None:
        :func:`core.budget.default_analysis_max_bytes`, a share of the available memory.
    threads : int or None
        Threads for the distance and opening sweeps; None uses every core. The
        result is the same for any count.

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
    border = check_border(border)
    threads = resolve_threads(threads)
    if np.ndim(solid) == 3:  # before as_solid, which may copy; it refuses other ranks
        budget.check_analysis(np.shape(solid), max_bytes, threads)
    solid = as_solid(solid)
    times = {}
    t = time.perf_counter()
    dist = chessboard_distance(solid, border=border, threads=threads)
    budget.release_free_memory()
    times["distance"] = time.perf_counter() - t

    t = time.perf_counter()
    of = opening_forest(dist, threads=threads)
    budget.release_free_memory()
    times["opening"] = time.perf_counter() - t

    t = time.perf_counter()
    roots = forest_roots(of.opening, dist)
    rr = region_roots(of.opening, roots)
    del roots
    budget.release_free_memory()
    fl = forest_labeling(of.forest, rr, solid, of.opening)
    labels, moved, parts = fl.labels, fl.reassigned_voxels, fl.detached_parts
    del fl  # its definition_labels would stay alive through the portals (4 bytes a voxel)
    budget.release_free_memory()
    times["labels"] = time.perf_counter() - t

    t = time.perf_counter()
    portals = extract_portals(labels)
    regions = region_graph(labels, portals, rr, of.opening)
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
    return AnalysisResult(distance=dist, opening=of.opening, parents=of.forest, region_roots=rr,
                          labels=labels, portals=portals, regions=regions, border=border,
                          stats=stats)
