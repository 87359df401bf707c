"""The empty space that matters: what seeds can reach, and what leaks to the outside.

- :func:`keep_reachable` makes scene every empty voxel no seed (camera, lights, cursor) reaches
  through faces of empty voxels: the outside of a closed building and sealed cavities cost nothing.
- :func:`leak_report` says how much empty space is joined to the grid's border (open or
  leaking, non-watertight meshes) and which named inside points leak.
"""

from __future__ import annotations

import cc3d
import numpy as np

from .grid import as_solid, border_values


def keep_reachable(solid, seeds) -> np.ndarray:
    """Make scene every empty voxel not 6-connected to a seed voxel.

    Parameters
    ----------
    solid : (nx, ny, nz) bool array, True = scene.
    seeds : (k, 3) int voxel indices (camera, lights, 3D cursor: ``grid.to_voxel(xyz)``).

    Returns
    -------
    (nx, ny, nz) bool array, a new grid: ``solid`` plus all empty space no seed can reach
    through faces of empty voxels (the outside of a closed building, sealed cavities).

    Raises
    ------
    ValueError if a seed is outside the grid, or if every seed is inside the scene (no empty
    space would be left).

    Examples
    --------
    >>> import numpy as np
    >>> s = np.zeros((5, 1, 1), bool); s[2] = True
    >>> keep_reachable(s, [[0, 0, 0]])[:, 0, 0].tolist()
    [False, False, True, True, True]
    """
    solid = as_solid(solid)
    seeds = np.asarray(seeds)
    if seeds.ndim == 1:
        seeds = seeds[None]
    if seeds.ndim != 2 or seeds.shape[1] != 3 or seeds.shape[0] == 0 or seeds.dtype.kind not in "iu":
        raise ValueError("seeds must be a non-empty (k, 3) array of integer voxel indices; "
                         f"got {seeds.shape}, {seeds.dtype}")
    outside = ~((seeds >= 0) & (seeds < np.asarray(solid.shape))).all(axis=1)
    if outside.any():
        raise ValueError(
            f"{int(outside.sum())} seed(s) lie outside the {solid.shape} grid (first: {seeds[outside][0].tolist()}); "
            "the camera, lights or cursor must be inside the voxelized bounds"
        )
    free = seeds[~solid[tuple(seeds.T)]]
    if len(free) == 0:
        raise ValueError(
            f"all {len(seeds)} seed(s) fall on scene voxels (inside a wall or an object), so no "
            "empty space is reachable; move them into the open or use a finer resolution"
        )
    labels = cc3d.connected_components(~solid, connectivity=6)
    keep = np.unique(labels[tuple(free.T)])
    return ~np.isin(labels, keep)


def leak_report(grid, points=None) -> dict:
    """How much empty space is joined to the grid's border (the outside), and which points leak.

    Parameters
    ----------
    grid : :class:`core.VoxelGrid`.
    points : dict name -> (3,) world point meant to be *inside* a closed space, optional.

    Returns
    -------
    dict with ``outside_share`` (share of empty voxels 6-connected to the grid border),
    ``components`` (6-connected empty components), ``leaking`` (names of ``points`` joined to
    the outside) and ``sealed`` (the others).
    """
    solid = np.asarray(grid.solid)
    lab = cc3d.connected_components(~solid, connectivity=6)
    outside = border_values(lab)
    empty = int((~solid).sum())
    share = float(np.isin(lab, outside).sum() / max(empty, 1))
    leaking, sealed = [], []
    for name, p in (points or {}).items():
        ijk = grid.to_voxel(p)
        if not grid.contains(ijk) or solid[tuple(ijk)]:
            continue
        (leaking if lab[tuple(ijk)] in outside else sealed).append(name)
    return dict(outside_share=share, components=int(lab.max()), leaking=leaking, sealed=sealed)
