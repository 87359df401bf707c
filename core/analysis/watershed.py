"""The paper's future-work labeling: a watershed of the opening map seeded by the region roots."""

from __future__ import annotations

import numpy as np


def _neighbours(flat: np.ndarray, shape) -> tuple:
    """The 6-neighbours (flat C-order indices) of ``flat`` that lie inside the grid, per axis
    and direction: a list of (source positions, neighbour indices)."""
    coords = np.unravel_index(flat, shape)
    strides = (shape[1] * shape[2], shape[2], 1)
    out = []
    for axis in range(3):
        c = coords[axis]
        for step in (-1, 1):
            ok = (c > 0) if step < 0 else (c < shape[axis] - 1)
            pos = np.flatnonzero(ok)
            out.append((pos, flat[pos] + step * strides[axis]))
    return out


def watershed_labels(opening: np.ndarray, region_roots: np.ndarray, solid: np.ndarray) -> np.ndarray:
    """Label the empty space by flooding the opening map from the region roots, largest first.

    Parameters
    ----------
    opening : (nx, ny, nz) unsigned array, Ω∞ (Definition 4), 0 on S.
    region_roots : (nx, ny, nz) int32, region-root labels (Definition 8), 0 elsewhere.
    solid : (nx, ny, nz) bool, the scene voxels S.

    Returns
    -------
    (nx, ny, nz) int32 labels, 0 on S: every empty voxel takes the label of a region root.

    Notes
    -----
    The paper's Section 5 proposes "region roots ... as seeds for a watershed propagation on
    the opening map". This is the marker-based watershed of ``-Ω`` by immersion: for each
    opening value L from the largest down, the labelled set grows by breadth-first steps
    through 6-adjacent empty voxels of opening at least L, until nothing more is reached; a
    voxel reached by several labels in one step takes the smallest. Every empty voxel is
    labelled: a voxel of opening L lies in a maximal ball of radius L, whose centre is a root
    or has a larger opening, and the ball (a cube of voxels of opening at least L) joins them
    by a 6-path. Each region is 6-connected (it grows one face at a time from its root) and
    holds its region root.

    Examples
    --------
    >>> import numpy as np
    >>> om = np.array([[[3, 3, 1, 2, 2]]], np.uint8)
    >>> rr = np.array([[[1, 0, 0, 0, 2]]], np.int32)
    >>> watershed_labels(om, rr, om == 0).tolist()
    [[[1, 1, 1, 2, 2]]]
    """
    shape = opening.shape
    om = opening.reshape(-1)
    lab = region_roots.reshape(-1).astype(np.int32).copy()
    lab[solid.reshape(-1)] = 0
    empty = ~solid.reshape(-1)
    levels = np.unique(om[empty & (lab == 0)])[::-1]
    held = np.flatnonzero(lab)  # labelled voxels that may still spread
    for level in levels:
        front, held = held, []
        while front.size:
            src_all, dst_all = [], []
            for pos, nb in _neighbours(front, shape):
                free = (lab[nb] == 0) & empty[nb]
                src_all.append(front[pos[free]])
                dst_all.append(nb[free])
            src, dst = np.concatenate(src_all), np.concatenate(dst_all)
            low = om[dst] < level
            held.append(src[low])  # may spread later, at a lower level
            src, dst = src[~low], dst[~low]
            if not dst.size:
                break
            order = np.lexsort((lab[src], dst))
            dst, src = dst[order], src[order]
            first = np.ones(dst.size, bool)
            first[1:] = dst[1:] != dst[:-1]
            lab[dst[first]] = lab[src[first]]
            front = dst[first]
        held = np.unique(np.concatenate(held)) if held else np.empty(0, np.int64)
    return lab.reshape(shape)
