"""One settings object for a whole extraction, checked once, where it is made.

The panel (:mod:`openportals_addon.properties`), the command line and the tests build a
:class:`Settings`; :func:`core.extract` and everything below it trust it. The label, help
and range of each setting a user sets are declared once, in :mod:`core.options`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ._runtime.threads import resolve_threads
from .analysis.distance import check_border
from .analysis.hierarchy import DEFAULT_MERGE, check_merge
from .analysis.pipeline import check_labeling
from .budget import DEFAULT_MAX_BYTES
from .options import OPTIONS
from .voxels.voxelize import check_size

#: What empty space an extraction models (:attr:`Settings.space`).
SPACES = ("reachable", "all")


@dataclass(frozen=True)
class Settings:
    """What one extraction needs.

    Attributes
    ----------
    resolution : int, voxels along the longest side of the bounds (1..32767), used unless
        ``voxel_size`` or ``narrowest_opening`` is given.
    voxel_size : float or None, the voxel edge in world units.
    narrowest_opening : float or None, world units: the width of the narrowest door, gap or
        window that must stay open; the resolution is then the one that puts three voxels
        across it (:func:`core.suggest_resolution`), within the memory budget.
    padding : int, empty voxels around the meshes' box (not around explicit ``bounds``).
    bounds : ((xmin, ymin, zmin), (xmax, ymax, zmax)) or None, the world box to model.
    fill : bool, treat meshes as closed solids and make their inside scene.
    seeds : tuple of (x, y, z) world points or None: the camera and the lights; the empty
        space 6-connected to one of them is the space that counts.
    space : {"reachable", "all"}: model only the space that counts (the seeds', else the
        largest 6-connected empty space; the air the border cuts off around the scene is one
        space, the outside) and count the rest as sealed (:func:`core.voxels.reachable.keep_space`),
        or every empty voxel (the paper).
    border : {"empty", "solid"}, what lies outside the grid (:func:`core.analyze`).
    labeling : {"forest", "opening", "watershed"}, the paper's regions: Lf (Definition 9, the
        paper's method), LΩ (Definition 6), or the watershed of its future work.
    merge : float in [0, 1], the level of the region hierarchy (0: the paper's regions; the
        default, :data:`core.DEFAULT_MERGE`, the spaces a person would name).
    max_bytes : int, refuse grids whose voxelizing and analysis would need more memory.
    threads : int or None, threads for the analysis' sweeps (None: every core); the result is
        the same for any count.

    Raises
    ------
    ValueError when a value is out of range, naming the range.
    """

    resolution: int = OPTIONS["resolution"].default
    voxel_size: float | None = None
    narrowest_opening: float | None = None
    padding: int = 1
    bounds: tuple | None = None
    fill: bool = False
    seeds: tuple | None = None
    space: str = "reachable"
    border: str = "empty"
    labeling: str = "forest"
    merge: float = DEFAULT_MERGE
    max_bytes: int = DEFAULT_MAX_BYTES
    threads: int | None = None

    def __post_init__(self):
        res, size, padding, bounds = check_size(None if self.voxel_size is not None else self.resolution,
                                                self.voxel_size, self.padding, self.bounds)
        if self.narrowest_opening is not None:
            w = _number(self.narrowest_opening)
            if not (math.isfinite(w) and w > 0):
                raise ValueError("the narrowest opening must be a positive width (> 0); "
                                 f"got {self.narrowest_opening!r}")
            object.__setattr__(self, "narrowest_opening", w)
        if self.threads is not None:
            object.__setattr__(self, "threads", resolve_threads(self.threads))
        check_border(self.border)
        if self.space not in SPACES:
            raise ValueError(f"space must be one of {SPACES}; got {self.space!r}")
        check_labeling(self.labeling)
        object.__setattr__(self, "merge", check_merge(self.merge))
        if isinstance(self.max_bytes, bool) or not isinstance(self.max_bytes, (int, np.integer)) or self.max_bytes <= 0:
            raise ValueError(f"the memory budget must be a positive number of bytes (> 0); got {self.max_bytes!r}")
        if res is not None:
            object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "voxel_size", size)
        object.__setattr__(self, "padding", padding)
        object.__setattr__(self, "bounds", None if bounds is None else tuple(map(tuple, bounds.tolist())))
        object.__setattr__(self, "fill", bool(self.fill))
        object.__setattr__(self, "max_bytes", int(self.max_bytes))
        object.__setattr__(self, "seeds", _points(self.seeds))

    def replace(self, **changes) -> "Settings":
        """A copy with ``changes`` applied, checked like a new one."""
        return replace(self, **changes)


def _number(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def _points(seeds):
    if seeds is None:
        return None
    p = np.asarray(seeds, dtype=np.float64) if len(seeds) else np.zeros((0, 3))
    p = p.reshape(-1, 3) if p.size % 3 == 0 and p.ndim <= 2 else p
    if p.ndim != 2 or p.shape[1] != 3 or not np.isfinite(p).all():
        raise ValueError(f"seeds must be world points (x, y, z) with finite coordinates; got {seeds!r}")
    return tuple(map(tuple, p.tolist()))
