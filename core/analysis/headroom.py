"""Headroom and lintels: does a merge step join spaces of different height, or pass under a lintel?

Two cues from the room-segmentation literature, computed from the grid alone (z up):

* *Headroom*: each empty voxel's column span, the number of empty voxels in its vertical run
  (from the surface below to the surface above). A node's height is the median span over its
  voxels. An aisle under a 7 m vault and a nave under a 20 m vault are different spaces even
  where the arcade between them is wide open: a step between nodes whose heights differ by a
  factor of :data:`HEADROOM_RATIO` or more is raised to ``1 - lower / higher``, and to at
  least :data:`HEADROOM_LEVEL`, above the default cut: at 1.5-1.8 times ``1 - lower / higher``
  alone is 0.33-0.45, and generated basilicas with aisles 1.6-1.7 times lower than the nave
  joined them at the default cut (docs/regions.md, "Basilicas").
* *Lintel*: a node's ceiling is the median, over its voxels, of the height of the surface
  above them. An opening whose top lies at least ``lintel`` voxels below the ceilings of the
  nodes on both sides is a boundary: its step is raised to :data:`LINTEL_LEVEL`.

:func:`headroom_levels` applies both to the steps of a merge tree after it is built (like the
section ratio, :mod:`core.analysis.constriction`), then keeps every step at or above the steps
under it, so a cut is still a partition by one threshold.

* *Nooks*: the shallow step (:mod:`core.analysis.hierarchy`, step 3) joins a region with little
  depth behind its portals to its widest neighbour at level 0, before any cue is judged. The
  space under a table is such a region, and it is a space of its own (the paper's Fig. 6):
  :class:`LowNooks` keeps a shallow node out of that step where its median column span is
  under :data:`NOOK_HEIGHT` of the neighbour's, most of its voxels lie under a ceiling no
  thicker than the lintel depth with empty space above it (a table top, not the wall over a
  door or a hatch), and it opens on two sides or more (a window recess or a niche opens on
  one). It is then judged as a passage, by the cues above.
"""

from __future__ import annotations

import numpy as np

from .constriction import incident_portals

#: Heights differing by this factor or more make a boundary (level ``1 - lower / higher``).
HEADROOM_RATIO = 1.5
#: The least level of a step between nodes whose heights differ by HEADROOM_RATIO or more.
HEADROOM_LEVEL = 0.5
#: The level of a step that passes under a lintel.
LINTEL_LEVEL = 0.75
#: The lintel depth in world units, taken as metres (Blender's), as in VoxIR.
LINTEL_DEPTH = 0.2
#: A shallow node lower than this share of the node it would join, open on two sides or more,
#: is a nook (the space under a table) and stays out of the shallow step.
NOOK_HEIGHT = 0.5
#: A side (-x, +x, -y, +y) of a node is open where it holds this share of the node's open side faces.
NOOK_SIDE = 0.1
#: The thin-ceiling share of a node is counted on about this many of its columns.
NOOK_COLUMNS = 4096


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


def thin_ceiling_counts(labels: np.ndarray, n: int, depth: int, slab: int = 8) -> np.ndarray:
    """(n + 1,) int64: per label 0..n, its voxels whose ceiling (the first non-empty voxel
    above, z up) is at most ``depth`` voxels thick with empty space above it.

    >>> lab = np.array([[[1, 1, 0, 2, 2, 0, 0, 3]]], np.int32)
    >>> thin_ceiling_counts(lab, 3, 1).tolist(), thin_ceiling_counts(lab, 2, 2).tolist()
    ([0, 2, 0, 0], [0, 2, 2])
    """
    lab = np.asarray(labels)
    nz = lab.shape[2]
    z = np.arange(nz + 1, dtype=np.int32)
    out = np.zeros(n + 1, np.int64)
    for x in range(0, lab.shape[0], slab):
        part = lab[x:x + slab]
        e = np.concatenate([part > 0, np.zeros(part.shape[:2] + (1,), bool)], axis=2)  # nothing above the grid
        above = np.minimum.accumulate(np.where(e, np.int32(nz), z)[..., ::-1], axis=2)[..., ::-1]
        again = np.minimum.accumulate(np.where(e, z, np.int32(nz + 1))[..., ::-1], axis=2)[..., ::-1]
        again = np.concatenate([again, np.full(part.shape[:2] + (1,), nz + 1, np.int32)], axis=2)
        top = np.take_along_axis(again, above, axis=2)[..., :nz]  # the first empty voxel over the ceiling
        ceiling = above[..., :nz]
        thin = e[..., :nz] & (ceiling < nz) & (top <= nz - 1) & (top - ceiling <= depth)
        out += np.bincount(part[thin].astype(np.int64), minlength=n + 1)
    return out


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


def headroom_levels(left, right, level, voxel_count, labels, portals, lintel=None, histograms=None) -> np.ndarray:
    """The levels of a merge tree's steps raised by the headroom and lintel cues (module notes).

    Parameters
    ----------
    left, right, level : (m,) the tree's steps (as in :class:`core.RegionHierarchy`).
    voxel_count : (n + m + 1,) each node's volume in voxels.
    labels : (nx, ny, nz) int, the leaves 1..n (0 on the scene).
    portals : the leaves' :class:`core.Portal` tuple.
    lintel : depth in voxels below both ceilings that makes an opening's top a lintel (None:
        no lintel test).
    histograms : :func:`leaf_histograms` of ``labels``, where the caller has them.

    Returns
    -------
    (m,) float64 levels, at least ``level``, non-decreasing from child to parent step. Only the
    passage steps (level > 0) are judged; the slivers, shallow regions and the outside stay.
    """
    m = len(level)
    n = len(voxel_count) - 1 - m
    leaf_s, leaf_c = leaf_histograms(labels, n) if histograms is None else histograms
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
                out[s] = max(out[s], 1.0 - lo / hi, HEADROOM_LEVEL)
            top = int(tops[cross].max())
            if lintel is not None and top >= 0 and top <= min(_median(ca), _median(cb)) - lintel:
                out[s] = max(out[s], LINTEL_LEVEL)
        for x in (a, b):
            if x > n:
                out[s] = max(out[s], out[x - n - 1])
    return out


class LowNooks:
    """The nook test of the shallow step (module notes) on a hierarchy being built: ``tree``
    keeps each live node's column-span histogram in ``tree.hist`` and its steps in ``tree.steps``."""

    def __init__(self, labels, portals, tree, depth: int, boxes):
        self.labels, self.portals, self.tree, self.depth, self.boxes = labels, portals, tree, depth, boxes
        self.incident = incident_portals(portals, tree.n + 1)
        self._sides = {}

    def thin_share(self, leaves) -> float:
        """The share of the voxels of ``leaves`` under a thin ceiling (:func:`thin_ceiling_counts`),
        counted in their bounding box and the columns over it, on at most about
        :data:`NOOK_COLUMNS` evenly spaced columns."""
        b = self.boxes[sorted(leaves)]
        (x0, y0, z0), (x1, y1) = b[:, 0].min(0), b[:, 1, :2].max(0)  # a ceiling is above: z from z0 up
        step = max(1, int(np.sqrt((x1 - x0) * (y1 - y0) / NOOK_COLUMNS)))  # every step-th column
        part = self.labels[x0:x1:step, y0:y1:step, z0:]
        counts = thin_ceiling_counts(part, self.tree.n, self.depth)
        held = np.bincount(part.reshape(-1).astype(np.int64), minlength=self.tree.n + 1)
        return float(counts[sorted(leaves)].sum()) / max(1, int(held[sorted(leaves)].sum()))

    def leaves(self, node) -> set:
        n, out, todo = self.tree.n, set(), [node]
        while todo:
            x = todo.pop()
            if x <= n:
                out.add(x)
            else:
                todo += [int(y) for y in self.tree.steps[x - n - 1][:2]]
        return out

    def _portal_sides(self, k):
        """Faces of portal k per side (-x, +x, -y, +y) of its first region, and of its second."""
        if k not in self._sides:
            p = self.portals[k]
            f = np.asarray(p.faces)
            f = f[f[:, 3] < 2]
            first_low = self.labels[f[:, 0], f[:, 1], f[:, 2]] == p.regions[0]  # the face's -side voxel
            self._sides[k] = (np.bincount(2 * f[:, 3] + first_low, minlength=4),
                              np.bincount(2 * f[:, 3] + ~first_low, minlength=4))
        return self._sides[k]

    def open_sides(self, leaves) -> int:
        """How many of the sides (-x, +x, -y, +y) the node of ``leaves`` opens on."""
        count = np.zeros(4, np.int64)
        for k in set().union(*(self.incident[x] for x in leaves)):
            a, b = self.portals[k].regions
            if (a in leaves) != (b in leaves):
                count += self._portal_sides(k)[0 if a in leaves else 1]
        return int((count >= max(NOOK_SIDE * count.sum(), 1)).sum())

    def keeps_apart(self, a, b) -> bool:
        """Is live node ``a`` a nook beside ``b``: lower than NOOK_HEIGHT of it, mostly under a
        thin ceiling, open on two sides?"""
        lo, hi = _median(self.tree.hist[a]), _median(self.tree.hist[b])
        if not 0 < lo < NOOK_HEIGHT * hi:
            return False
        leaves = self.leaves(a)
        return self.open_sides(leaves) >= 2 and self.thin_share(leaves) >= 0.5
