"""The section ratio of a merge step: does a portal narrow the way in width *or* in height?

The passage rule of :mod:`core.analysis.hierarchy` compares the widest ball through a portal
with the larger region's widest ball. Under a low ceiling the room's ball is bounded by the
ceiling, so a wide arch's ball is nearly as large as the room's and a ratio of ball radii
does not see that the arch narrows the way across the room. The section ratio compares the
portal's area with the cross-section of the spaces on both sides instead:

    ``section ratio = portal faces along their main axis a / min(section(A), section(B))``

where a node's section across ``a`` is its volume over its extent along ``a`` (its mean
cross-section, in voxel faces). A room cut through its middle gives about 1; a door in a
wall, an arcade open over half its length, an arch under a lintel give the open share of
the wall between the two spaces, a count of hundreds of faces that does not flip with
rounding the way a ratio of two small radii does. A step's level becomes
``max(passage level, 1 - section ratio)``; slivers, shallow regions and the outside (the
level-0 steps) are left as they are. The levels are then made non-decreasing up the tree,
so every cut is still a partition by one threshold.
"""

from __future__ import annotations

import cc3d
import numpy as np


def incident_portals(portals, nodes: int) -> list:
    """For each of ``nodes`` nodes of the hierarchy, the indices of the leaf portals touching it
    (filled for the leaves; the merge steps unite their children's)."""
    incident = [set() for _ in range(nodes)]
    for k, p in enumerate(portals):
        incident[p.regions[0]].add(k)
        incident[p.regions[1]].add(k)
    return incident


def leaf_boxes(labels: np.ndarray, n: int) -> np.ndarray:
    """(n + 1, 2, 3) int64 voxel bounding boxes ``[lo, hi)`` of labels 0..n (0 where absent)."""
    out = np.zeros((n + 1, 2, 3), np.int64)
    boxes = cc3d.statistics(np.ascontiguousarray(labels))["bounding_boxes"]
    for i, b in enumerate(boxes[: n + 1]):
        if b is not None:
            out[i] = [[s.start for s in b], [s.stop for s in b]]
    return out


def section_levels(left, right, level, voxel_count, boxes, portals) -> np.ndarray:
    """The levels of a merge tree's steps with the section ratio (see the module notes).

    Parameters
    ----------
    left, right, level : (m,) the tree's steps (as in :class:`core.RegionHierarchy`).
    voxel_count : (n + m + 1,) each node's volume in voxels.
    boxes : (n + 1, 2, 3) the leaves' bounding boxes (:func:`leaf_boxes`).
    portals : the leaves' :class:`core.Portal` tuple.

    Returns
    -------
    (m,) float64 levels, at least ``level`` and non-decreasing from child to parent step.
    """
    n, m = len(boxes) - 1, len(level)
    box = np.zeros((n + m + 1, 2, 3), np.int64)
    box[: n + 1] = boxes
    along = np.array([np.bincount(p.faces[:, 3], minlength=3) for p in portals], np.int64).reshape(-1, 3)
    incident = incident_portals(portals, n + m + 1)
    out = np.asarray(level, np.float64).copy()
    for s in range(m):
        a, b, c = int(left[s]), int(right[s]), n + 1 + s
        box[c, 0] = np.minimum(box[a, 0], box[b, 0])
        box[c, 1] = np.maximum(box[a, 1], box[b, 1])
        small, large = sorted((incident[a], incident[b]), key=len)
        cross = [k for k in small if k in large]
        large.symmetric_difference_update(small)  # the portals of the joined node
        incident[c], incident[a], incident[b] = large, set(), set()
        if out[s] > 0 and cross:
            faces = along[cross].sum(axis=0)
            ax = int(np.argmax(faces))
            section = min(voxel_count[x] / max(int(box[x, 1, ax] - box[x, 0, ax]), 1) for x in (a, b))
            out[s] = max(out[s], 1.0 - min(1.0, faces[ax] / max(section, 1.0)))
        for x in (a, b):  # children first: a step is never below the steps under it
            if x > n:
                out[s] = max(out[s], out[x - n - 1])
    return out


def in_level_order(n, left, right, level, *node_values):
    """The steps sorted by level (stably: children stay before parents, since a child's level
    is never above its parent's), their nodes renumbered; ``node_values`` are (n + m + 1,)
    per-node arrays, permuted alike. Returns ``(left, right, level, *node_values)``."""
    order = np.argsort(level, kind="stable")
    new = np.arange(n + 1 + len(level))
    new[n + 1 + order] = n + 1 + np.arange(len(level))
    values = []
    for v in node_values:
        w = np.array(v, copy=True)
        w[new] = v
        values.append(w)
    return (new[np.asarray(left)[order]], new[np.asarray(right)[order]], np.asarray(level)[order], *values)


def widest_gap_cut(level, lo: float = 0.25, hi: float = 0.75) -> float:
    """A ``merge`` value chosen for stability: the middle of the widest gap between the tree's
    step levels inside ``[lo, hi]`` (the window's ends count as levels), where the region count
    stays constant over the longest range of ``merge`` (persistence).

    >>> widest_gap_cut([0.0, 0.1, 0.3, 0.4, 0.7, 0.9])
    0.55
    """
    lev = np.asarray(level, np.float64)
    inside = np.unique(np.concatenate([[lo, hi], lev[(lev > lo) & (lev < hi)]]))
    k = int(np.argmax(np.diff(inside)))
    return round(float(inside[k] + inside[k + 1]) / 2.0, 6)
