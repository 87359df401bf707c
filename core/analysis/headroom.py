"""Headroom and lintels: does a merge step join spaces of different height, or pass under a lintel?

Two cues from the room-segmentation literature, computed from the grid alone (z up):

* *Headroom*: each empty voxel's column span, the number of empty voxels in its vertical run
  (from the surface below to the surface above). A node's height is the median span over its
  voxels. An aisle under a 7 m vault and a nave under a 20 m vault are different spaces even
  where the arcade between them is wide open: a step between nodes whose heights differ by a
  factor of :data:`HEADROOM_RATIO` or more is raised to ``1 - lower / higher``.
* *Lintel*: a node's ceiling is the median, over its voxels, of the height of the surface
  above them. An opening whose top lies at least ``lintel`` voxels below the ceilings of the
  nodes on both sides is a boundary: its step is raised to :data:`LINTEL_LEVEL`.

:func:`headroom_levels` applies both to the steps of a merge tree after it is built (like the
section ratio, :mod:`core.analysis.constriction`), then keeps every step at or above the steps
under it, so a cut is still a partition by one threshold.
"""

from __future__ import annotations

import numpy as np

from .constriction import incident_portals

#: Heights differing by this factor or more make a boundary (level ``1 - lower / higher``).
HEADROOM_RATIO = 1.5
#: The level of a step that passes under a lintel.
LINTEL_LEVEL = 0.75
#: The lintel depth in world units, taken as metres (Blender's), as in VoxIR.
LINTEL_DEPTH = 0.2


def lintel_voxels(voxel_size: float) -> int:
    """:data:`LINTEL_DEPTH` in voxels of ``voxel_size``, at least one.

    >>> lintel_voxels(0.05), lintel_voxels(0.5)
    (4, 1)
    """
    return max(1, int(round(LINTEL_DEPTH / float(voxel_size))))


def column_spans(empty: np.ndarray):
    """Per voxel of a (nx, ny, nz) bool grid, z up: ``(span, ceiling)``, the length of its
    vertical run of empty voxels and the z index of the first non-empty voxel above (nz
    where none); 0 on non-empty voxels. int32.

    >>> e = np.array([[[1, 1, 0, 1]]], bool)
    >>> [v.ravel().tolist() for v in column_spans(e)]
    [[2, 2, 0, 1], [2, 2, 0, 4]]
    """
    e = np.asarray(empty, bool)
    nz = e.shape[2]
    z = np.arange(nz, dtype=np.int32)
    above = np.where(e, np.int32(nz), z)  # next solid index at or above each z
    above = np.minimum.accumulate(above[..., ::-1], axis=2)[..., ::-1]
    below = np.maximum.accumulate(np.where(e, np.int32(-1), z), axis=2)  # last solid at or below
    return np.where(e, above - below - 1, 0), np.where(e, above, 0)


def leaf_histograms(labels: np.ndarray, n: int, slab: int = 8):
    """``(spans, ceilings)``, each (n + 1, nz + 1) int32: per label 0..n, the count of its
    voxels at each column span and at each ceiling z (:func:`column_spans`), computed a few
    x planes at a time so that no full-grid temporary is made."""
    lab = np.asarray(labels)
    bins = lab.shape[2] + 1
    hs = np.zeros((n + 1) * bins, np.int64)
    hc = np.zeros((n + 1) * bins, np.int64)
    for x in range(0, lab.shape[0], slab):
        part = lab[x:x + slab]
        span, ceil = column_spans(part > 0)
        keep = part > 0
        base = part[keep].astype(np.int64) * bins
        hs += np.bincount(base + span[keep], minlength=hs.size)
        hc += np.bincount(base + ceil[keep], minlength=hc.size)
    return hs.reshape(n + 1, bins).astype(np.int32), hc.reshape(n + 1, bins).astype(np.int32)


def _median(hist_row) -> int:
    c = np.cumsum(hist_row)
    return int(np.searchsorted(c, c[-1] / 2.0)) if c[-1] else 0


def portal_tops(portals) -> np.ndarray:
    """(k,) int64 per portal: the z index just above its highest side face (axis 0 or 1), -1
    where it has none (a floor or ceiling opening)."""
    out = []
    for p in portals:
        f = np.asarray(p.faces)
        side = f[f[:, 3] != 2]
        out.append(int(side[:, 2].max()) + 1 if len(side) else -1)
    return np.array(out, np.int64)


def headroom_levels(left, right, level, voxel_count, labels, portals, lintel=None) -> np.ndarray:
    """The levels of a merge tree's steps raised by the headroom and lintel cues (module notes).

    Parameters
    ----------
    left, right, level : (m,) the tree's steps (as in :class:`core.RegionHierarchy`).
    voxel_count : (n + m + 1,) each node's volume in voxels.
    labels : (nx, ny, nz) int, the leaves 1..n (0 on the scene).
    portals : the leaves' :class:`core.Portal` tuple.
    lintel : depth in voxels below both ceilings that makes an opening's top a lintel (None:
        no lintel test).

    Returns
    -------
    (m,) float64 levels, at least ``level``, non-decreasing from child to parent step. Only the
    passage steps (level > 0) are judged; the slivers, shallow regions and the outside stay.
    """
    m = len(level)
    n = len(voxel_count) - 1 - m
    leaf_s, leaf_c = leaf_histograms(labels, n)
    hs, hc = dict(enumerate(leaf_s)), dict(enumerate(leaf_c))  # the live nodes' histograms
    tops = portal_tops(portals)
    incident = incident_portals(portals, n + m + 1)
    out = np.asarray(level, np.float64).copy()
    for s in range(m):
        a, b, c = int(left[s]), int(right[s]), n + 1 + s
        sa, sb, ca, cb = hs.pop(a), hs.pop(b), hc.pop(a), hc.pop(b)
        hs[c], hc[c] = sa + sb, ca + cb
        small, large = sorted((incident[a], incident[b]), key=len)
        cross = [k for k in small if k in large]
        large.symmetric_difference_update(small)
        incident[c], incident[a], incident[b] = large, set(), set()
        if out[s] > 0 and cross:
            lo, hi = sorted((_median(sa), _median(sb)))
            if lo > 0 and hi >= HEADROOM_RATIO * lo:
                out[s] = max(out[s], 1.0 - lo / hi)
            top = int(tops[cross].max())
            if lintel is not None and top >= 0 and top <= min(_median(ca), _median(cb)) - lintel:
                out[s] = max(out[s], LINTEL_LEVEL)
        for x in (a, b):
            if x > n:
                out[s] = max(out[s], out[x - n - 1])
    return out
