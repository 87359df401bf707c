"""What the analysis returns: every stage's arrays, the regions and portals, and the grid's frame."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..voxels.grid import VoxelGrid
from .labeling import opening_labeling


@dataclass(frozen=True)
class AnalysisResult:
    """Everything :func:`core.analyze` computes, in voxel units, indexed like ``grid.solid``.

    Attributes
    ----------
    grid : :class:`core.VoxelGrid`, the grid analysed: its ``solid`` and its frame in the world
        (``origin``, ``voxel_size``), so world-space calls take the result alone.
    distance : D∞ (Definition 2), 0 on S.
    opening : Ω∞ (Definition 4), 0 on S.
    forest : int64, flat C-order index of the parent (Definition 7); self on roots and S.
        Made on first access from ``parents``.
    parents : the same forest as the core keeps it: int32 (int64 for 2**31 voxels or more).
    opening_labels : int32, LΩ (Definitions 5-6), 0 on S; computed on first access.
    region_roots : int32, region-root labels (Definition 8) on root voxels, 0 elsewhere.
    labels : int32, the regions at the chosen ``merge`` level, 0 on S (``merge=0``: the
        paper's regions, ``paper_labels``).
    portals : tuple of :class:`core.Portal` of ``labels``, sorted by region pair (Definition 12).
    regions : tuple of :class:`core.Region`, the region graph of ``labels``, in label order.
    border : the border convention used.
    labeling : the leaves' labeling: ``"forest"`` (Definition 9 with the connectivity rule),
        ``"opening"`` (LΩ, Definition 6) or ``"watershed"``.
    stats : dict with seconds per stage, region and portal counts (``regions`` at the chosen
        level, ``paper_regions`` the leaves), and what the connectivity rule did
        (``reassigned_voxels``, ``detached_parts``).
    paper_labels : int32, the leaves of the hierarchy; ``labels`` is ``mapping[paper_labels]``
        for ``mapping = core.cut_hierarchy(hierarchy, merge)``.
    leaf_roots : int32, the roots whose opening a region reports (``region_roots``, or the
        LΩ regions themselves).
    hierarchy : :class:`core.RegionHierarchy` over ``paper_labels``.
    merge : the level ``labels`` is cut at (0 = ``paper_labels``).
    leaf_portals : tuple of :class:`core.Portal` of ``paper_labels`` (``portals`` at
        ``merge=0``), from which :func:`core.merge_regions` finds the portals of any level.
    leaf_regions : tuple of :class:`core.Region`, the region graph of ``paper_labels``.

    Notes
    -----
    ``forest`` (8 bytes a voxel) and ``opening_labels`` (4) are made when first read, so a
    caller that needs only the regions and portals does not pay for them.
    """

    grid: VoxelGrid = field(repr=False)
    distance: np.ndarray = field(repr=False)
    opening: np.ndarray = field(repr=False)
    parents: np.ndarray = field(repr=False)
    region_roots: np.ndarray = field(repr=False)
    labels: np.ndarray = field(repr=False)
    portals: tuple = field(repr=False)
    regions: tuple = field(repr=False)
    border: str
    labeling: str
    stats: dict
    paper_labels: np.ndarray = field(default=None, repr=False)
    leaf_roots: np.ndarray = field(default=None, repr=False)
    hierarchy: object = field(default=None, repr=False)
    merge: float = 0.0
    leaf_portals: tuple = field(default=None, repr=False)
    leaf_regions: tuple = field(default=None, repr=False)

    @cached_property
    def forest(self) -> np.ndarray:
        return self.parents.astype(np.int64)

    @cached_property
    def opening_labels(self) -> np.ndarray:
        if self.labeling == "opening":
            return self.paper_labels
        return opening_labeling(self.opening)

    @property
    def origin(self) -> np.ndarray:
        return self.grid.origin

    @property
    def voxel_size(self) -> float:
        return self.grid.voxel_size

    @property
    def nbytes(self) -> int:
        """Bytes held by the arrays made so far (portal faces included)."""
        arrays = [self.distance, self.opening, self.parents, self.region_roots, self.labels]
        arrays += [a for a in (self.paper_labels, self.leaf_roots)
                   if a is not None and all(a is not b for b in arrays)]
        arrays += [self.__dict__[k] for k in ("forest", "opening_labels") if k in self.__dict__]
        shown = {id(p) for p in self.portals}  # at merge=0 the leaves' portals are the same objects
        portals = list(self.portals) + [p for p in (self.leaf_portals or ()) if id(p) not in shown]
        return sum(a.nbytes for a in arrays) + sum(p.faces.nbytes for p in portals)

    def region_at(self, point) -> int:
        """Label of the region holding world ``point``, or a clear ValueError if it is outside
        the grid or inside geometry."""
        ijk = self.grid.voxel_of(point)
        lab = int(self.labels[ijk])
        if lab == 0:
            raise ValueError(f"point {np.asarray(point, float).tolist()} is inside geometry (voxel "
                             f"{list(ijk)} is a scene voxel); move it into empty space")
        return lab
