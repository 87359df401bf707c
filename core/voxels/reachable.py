"""The empty space that matters: what seeds can reach, and what leaks to the outside.

- :func:`keep_reachable` makes scene every empty voxel no seed (camera, lights, cursor) reaches
  through faces of empty voxels: the outside of a closed building and sealed cavities cost nothing.
- :func:`keep_space` keeps the one space that counts (the camera's and the lights', else the
  largest): the air sealed inside columns, thick walls and closed boxes is left out and counted.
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


def connected_spaces(solid, border: str = "empty") -> np.ndarray:
    """The 6-connected empty spaces of a grid, labelled 1..n (0 on the scene); with
    ``border="empty"`` every space touching the grid's border is one: the outside, joined
    beyond the grid, however the border cuts it into slabs."""
    labels = cc3d.connected_components(~as_solid(solid), connectivity=6, out_dtype=np.uint32).astype(np.int64)
    out = border_values(labels) if border == "empty" else ()
    if len(out) > 1:
        table = np.arange(int(labels.max()) + 1)
        table[out] = out[0]
        labels = table[labels]
    return labels


#: An enclosed space holding this share of the empty volume counts before a larger outside.
INSIDE_SHARE = 0.1


def _largest(labels, size, border):
    """The label of the space that counts without seeds (see :func:`keep_space`)."""
    out = border_values(labels) if border == "empty" else ()
    if len(out):
        inside = size.copy()
        inside[out] = 0
        if inside.max() >= INSIDE_SHARE * size.sum():
            return int(inside.argmax())
    return int(size.argmax())


def keep_space(solid, seeds=None, border: str = "empty"):
    """Keep the empty space that counts; make the rest scene and count it as sealed.

    Parameters
    ----------
    solid : (nx, ny, nz) bool array, True = scene.
    seeds : (k, 3) int voxel indices or None. The spaces holding an empty seed (the camera,
        the lights) count; None: the largest space counts, but the outside only when no
        enclosed space holds :data:`INSIDE_SHARE` of the empty volume (a closed level in the
        void around it, a closed building in its padding: the inside counts).
    border : {"empty", "solid"}: with "empty", the air the grid's border cuts off around the
        scene is one space, the outside (:func:`connected_spaces`).

    Returns
    -------
    (solid, sealed_voxels, sealed_spaces): the new grid, and the empty voxels and the spaces
    made scene (air sealed inside columns, thick walls, closed boxes).

    Raises
    ------
    ValueError as :func:`keep_reachable` for seeds outside the grid or all inside the scene.

    Examples
    --------
    >>> import numpy as np
    >>> s = np.ones((7, 3, 3), bool); s[1:4, 1, 1] = False; s[5, 1, 1] = False  # 3 + 1 sealed
    >>> kept, voxels, spaces = keep_space(s)
    >>> int((~kept).sum()), voxels, spaces
    (3, 1, 1)
    """
    solid = as_solid(solid)
    labels = connected_spaces(solid, border)
    size = np.bincount(labels.reshape(-1))
    size[0] = 0
    if seeds is not None:
        reached = keep_reachable(solid, seeds)  # checks the seeds, with the user's messages
        keep = np.unique(labels[~reached])
    else:
        keep = np.array([_largest(labels, size, border)] if size.any() else [], np.int64)
    kept = np.isin(labels, keep) & (labels > 0)
    spaces = int((size > 0).sum()) - len(np.setdiff1d(keep, [0]))
    return ~kept, int(size.sum() - size[keep].sum()), spaces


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
