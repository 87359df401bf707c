"""A merge tree over the opening-forest regions (Definition 9): regions a person would name.

The paper's regions are exact but split plain rooms where two region roots of close opening
are not connected (Section 4, "neighbor regions with close opening"), and leave slivers of a
few voxels along walls. This module keeps those regions as the leaves of a tree and merges
neighbours across portals that are not constrictions.

The rule (measured on the sample scenes, ``bench/regions.py``, docs/regions.md):

0. *The outside*: with ``border="empty"`` the regions that hold a voxel of the grid's border
   are joined, through the empty world beyond the grid, to the largest of them (6-connected
   through that world, not inside the grid): the pockets of padding air sealed between a
   wall's outer face and the border, the slabs of air the border cuts off around a building
   seen through its windows, a roofless room under the sky. Beyond the grid nothing narrows
   the way between them, so this is the passage rule below at level 0.
1. *Passage radius* of a portal: the largest opening found on both sides of one of its faces,
   ``max over faces (x, y) of min(Ω(x), Ω(y))``, the radius of the biggest ball that gets
   through it (:func:`passage_radius`).
2. *Slivers and pockets* (regions holding less than :data:`SLIVER_SHARE` of the empty volume
   of their connected space) join, smallest first, the neighbour they share the most faces
   with. Level 0.
3. *Shallow regions*, whose volume divided by their portal area (the mean depth behind their
   portals) is under :data:`SHALLOW_DEPTH` times their own root opening, have no room for
   their own largest ball behind their portals: the inside of a doorway in a thick wall, the
   gap between two columns, a window recess, the air over a table. Each joins the neighbour
   it opens onto most widely (the most shared faces) and, where it opens as widely onto two
   (the gap between two columns, as wide towards the nave as towards the aisle), the larger
   space (the larger root opening): the gap is part of the arcade of the nave, and its voxels
   on the nave's side stay in the nave. Level 0. With step 6, a low nook under a thin ceiling
   open on two sides (the space under a table) stays out (:class:`~.headroom.LowNooks`).
4. Then neighbours A, B merge in order of ``p / max(rA, rB)``, where p is the passage radius
   of the portal between them and rA, rB their root openings (for a merged node: the largest
   root opening and the largest passage radius of its parts). The step's level is
   ``1 - p / max(rA, rB)``: 0 for a cut through the middle of a room, close to 1 for a door.
5. *Section ratio* (:mod:`core.analysis.constriction`): a step of step 4 is raised to
   ``1 - portal faces / min(section A, section B)`` where that is higher, a node's section
   being its volume over its extent along the portal's axis: the open share of the wall
   between the two spaces, which sees an arch under a low ceiling or an arcade that the
   ball ratio does not.
6. *Headroom and lintels* (:mod:`core.analysis.headroom`): a passage step between nodes whose
   median column heights differ by 1.5 times or more is raised to ``1 - lower / higher``, at
   least 0.5 (an aisle beside a nave), and one through an opening whose top lies 0.2 m or more below both
   nodes' median ceilings (a lintel) to 0.75.

``cut_hierarchy(tree, merge=t)`` applies every step of level below t (so ``merge=0`` is the
paper's regions, and any positive value applies steps 2 and 3). In world terms, two regions
merge when the biggest ball that passes between them is more than ``1 - t`` times as wide as
the biggest ball that fits in the larger one *and* the opening covers more than ``1 - t`` of
the smaller one's mean cross-section (at 0.45: 55 % of the wall between them; an arch 2 m
wide and 2.2 m high between rooms 6 m wide and 3 m high, 24 %, stays a boundary). At the
default 0.45 (more than 55 %), in rooms 2.4-2.6 m high (ball radius 1.2-1.3 m): a door 0.9 m
wide (radius 0.45 m, 35 %) and an archway 1.2 m wide (0.6 m, 46 %) stay boundaries, as does the
0.5 m space under a table (0.25 m, 20 %); a hall narrowing from 2.6 m to 1.6 m beside a stair
(62 %) and a room cut through its middle (about 100 %) merge. A step is never below the steps under it (step 5
raises it to them where needed), so every cut is a partition by one threshold.
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np

from ..voxels.grid import face_voxels
from .constriction import in_level_order, leaf_boxes, section_levels
from .headroom import LowNooks, headroom_levels, leaf_histograms

#: Regions under this share of the empty volume of their 6-connected space are slivers.
SLIVER_SHARE = 2e-3
#: Regions whose volume over portal area is under this times their root opening are shallow.
SHALLOW_DEPTH = 1.0
#: The default ``merge`` (see :func:`cut_hierarchy`), chosen in docs/regions.md.
DEFAULT_MERGE = 0.45


@dataclass(frozen=True)
class RegionHierarchy:
    """The merge tree over regions 1..n (the leaves).

    Attributes
    ----------
    leaves : int, the number n of leaf regions (labels 1..n).
    left, right : (m,) int64, the two nodes each merge step joins (leaves are 1..n, the node
        made by step s is n + 1 + s).
    level : (m,) float64, the step's level in [0, 1), non-decreasing: 0 for slivers and
        shallow regions, else
        ``1 - passage radius / larger root opening``.
    root_opening : (n + m + 1,) int64, largest root opening (voxels) of each node; 0 unused.
    voxel_count : (n + m + 1,) int64, each node's volume in voxels.
    """

    leaves: int
    left: np.ndarray = field(repr=False)
    right: np.ndarray = field(repr=False)
    level: np.ndarray = field(repr=False)
    root_opening: np.ndarray = field(repr=False)
    voxel_count: np.ndarray = field(repr=False)

    @property
    def node(self) -> np.ndarray:
        """(m,) int64, the node each step makes."""
        return self.leaves + 1 + np.arange(len(self.left), dtype=np.int64)


def passage_radius(labels: np.ndarray, opening: np.ndarray, portal) -> int:
    """The passage radius of a portal: the largest Ω found on both sides of one of its faces.

    Parameters
    ----------
    labels : (nx, ny, nz) int array, the labeling the portal comes from (gives the shape).
    opening : (nx, ny, nz) array, Ω∞ (Definition 4).
    portal : :class:`core.Portal`, or a (k, 4) array of face rows (i, j, k, axis).

    Returns
    -------
    int, ``max over faces (x, y) of min(Ω(x), Ω(y))`` in voxels: the radius of the largest
    maximal ball that reaches both sides of one face is at most this.

    Examples
    --------
    >>> import numpy as np
    >>> om = np.array([[[3, 2, 1, 0, 1]]], np.uint8)
    >>> passage_radius(np.array([[[1, 1, 2, 0, 3]]]), om, np.array([[0, 0, 1, 2]]))
    1
    """
    faces = np.asarray(getattr(portal, "faces", portal))
    if faces.size == 0:
        return 0
    lo, hi = face_voxels(np.shape(labels), faces)
    om = np.asarray(opening).reshape(-1)
    return int(np.minimum(om[lo], om[hi]).max())


def region_components(n, portals):
    """Per region label 0..n, its connected empty space in the region graph: the smallest label
    joined to it by portals (union-find; index 0, the scene, unused)."""
    parent = np.arange(n + 1)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for p in portals:
        a, b = find(p.regions[0]), find(p.regions[1])
        if a != b:
            parent[max(a, b)] = min(a, b)
    return np.array([find(i) for i in range(n + 1)])


class _Tree:
    """Mutable state while building: node attributes and the edges between live nodes.

    Edges are kept per *slot*: a join keeps the slot of whichever node has more neighbours and
    moves the other's edges into it, so it costs the smaller node's neighbours, not the larger's
    (thousands of slivers or border pockets joining one room rebuilt the room's edges each time:
    the Cornell box at 384 voxels, 39,250 paper regions, spent 3 minutes here). Each edge's
    ``[passage radius, shared faces]`` list is shared by its two ends.
    """

    def __init__(self, regions, portals, radii):
        n = len(regions)
        self.n = n
        self.r = [0] + [int(g.root_opening) for g in regions]
        self.vol = [0] + [int(g.voxel_count) for g in regions]
        self._adj = {i: {} for i in range(1, n + 1)}  # slot -> {slot: [passage, faces]}
        self._slot = list(range(n + 1))  # node -> its slot
        self._node = list(range(n + 1))  # slot -> the live node that holds it
        for p, rad in zip(portals, radii):
            a, b = p.regions
            self._adj[a][b] = self._adj[b][a] = [rad, int(p.face_count)]
        self.alive = set(range(1, n + 1))
        self.steps = []  # (left, right, level)
        self.hist = None  # {live node: column-span histogram} for the nook test, if any

    def neighbours(self, a) -> dict:
        """``{node: [passage radius, shared faces]}`` of live node ``a``."""
        node = self._node
        return {node[s]: e for s, e in self._adj[self._slot[a]].items()}

    def faces(self, a) -> int:
        """Faces of all the portals of live node ``a``."""
        return sum(e[1] for e in self._adj[self._slot[a]].values())

    def join(self, a, b, level):
        c = self.n + 1 + len(self.steps)
        self.steps.append((a, b, level))
        self.r.append(max(self.r[a], self.r[b]))
        self.vol.append(self.vol[a] + self.vol[b])
        if self.hist is not None:
            self.hist[c] = self.hist.pop(a) + self.hist.pop(b)
        keep, gone = self._slot[a], self._slot[b]
        if len(self._adj[keep]) < len(self._adj[gone]):
            keep, gone = gone, keep
        into, away = self._adj[keep], self._adj.pop(gone)
        into.pop(gone, None)
        for s, e in away.items():
            if s == keep:
                continue
            other = self._adj[s]
            del other[gone]
            cur = into.get(s)
            if cur is None:
                into[s] = other[keep] = e
            else:
                cur[0], cur[1] = max(cur[0], e[0]), cur[1] + e[1]
        self._slot.append(keep)
        self._node[keep] = c
        self.alive -= {a, b}
        self.alive.add(c)
        return c

    def level(self, a, b):
        rad = self._adj[self._slot[a]][self._slot[b]][0]
        top = max(self.r[a], self.r[b], 1)
        return max(0.0, 1.0 - rad / top)


def _merge_outside(tree, outside):
    """Step 0 of the rule: the regions on the grid's border are one space, the world around
    the scene, joined beyond the grid by empty space as wide as one likes (a passage radius
    without bound: level 0). Each joins the largest of them, smallest first: the pockets sealed
    between a wall's outer face and the border, the slabs of air the border cuts off around a
    building, a roofless room under the sky."""
    out = [int(a) for a in outside if 0 < int(a) <= tree.n]
    if len(out) < 2:
        return
    node = largest = max(out, key=lambda a: (tree.vol[a], -a))
    for a in sorted(set(out) - {largest}, key=lambda a: (tree.vol[a], a)):
        node = tree.join(node, a, 0.0)


def _merge_slivers(tree, limit_of):
    """Step 2 of the rule: slivers join the neighbour sharing the most faces, smallest first."""
    heap = [(tree.vol[i], i) for i in tree.alive]
    heapq.heapify(heap)
    while heap:
        vol, a = heapq.heappop(heap)
        if a not in tree.alive or vol >= limit_of[a]:
            continue
        nbs = tree.neighbours(a)
        if not nbs:
            continue
        # most shared faces, then the larger root opening, then the smaller node
        b = min(nbs, key=lambda nb: (-nbs[nb][1], -tree.r[nb], nb))
        c = tree.join(a, b, 0.0)
        limit_of[c] = limit_of[a]
        heapq.heappush(heap, (tree.vol[c], c))


def _merge_shallow(tree, nooks=None):
    """Step 3 of the rule: passages and recesses join the neighbour they open most widely onto
    (most shared faces), the larger root opening where two tie; not the low nooks that
    ``nooks`` (a :class:`core.analysis.headroom.LowNooks`) keeps apart."""
    def depth(a):  # mean depth behind the portals, in units of the node's own largest ball
        return tree.vol[a] / max(tree.faces(a), 1) / max(tree.r[a], 1)

    for a in sorted(tree.alive, key=lambda a: (depth(a), a)):
        if a not in tree.alive or depth(a) >= SHALLOW_DEPTH:
            continue
        nbs = tree.neighbours(a)
        if not nbs:
            continue
        b = min(nbs, key=lambda nb: (-nbs[nb][1], -tree.r[nb], nb))
        if nooks is None or not nooks.keeps_apart(a, b):
            tree.join(a, b, 0.0)


def _merge_by_passage(tree):
    """Step 4 of the rule: merge along the lowest level, with a lazy priority queue."""
    heap = []
    for a in tree.alive:
        for b in tree.neighbours(a):
            if a < b:
                heap.append((tree.level(a, b), a, b))
    heapq.heapify(heap)
    while heap:
        lev, a, b = heapq.heappop(heap)
        if a not in tree.alive or b not in tree.alive:
            continue
        now = tree.level(a, b)
        if now > lev:  # an end merged since: the level grew; requeue
            heapq.heappush(heap, (now, a, b))
            continue
        c = tree.join(a, b, lev)
        for nb in tree.neighbours(c):
            heapq.heappush(heap, (tree.level(c, nb), min(c, nb), max(c, nb)))


def region_hierarchy(labels: np.ndarray, opening: np.ndarray, region_roots: np.ndarray,
                     portals, regions, outside=(), section: bool = True, lintel=None) -> RegionHierarchy:
    """Build the merge tree over the regions of a labeling (see the module notes for the rule).

    Parameters
    ----------
    labels : (nx, ny, nz) int32, the regions (Definition 9), 0 on S.
    opening : (nx, ny, nz), Ω∞ (Definition 4).
    region_roots : (nx, ny, nz) int32, region roots (Definition 8), unused (read from ``regions``).
    portals : tuple of :class:`core.Portal` of ``labels`` (``core.extract_portals``).
    regions : tuple of :class:`core.Region` of ``labels`` (``core.region_graph``).
    outside : labels of the regions that are the world around the scene (step 0), e.g. those
        holding a voxel of the grid's border when nothing outside it is scene.
    section : apply step 5, the section ratio (False: the ball ratio alone, for comparison).
    lintel : apply step 6, headroom and lintels (:mod:`core.analysis.headroom`), with a lintel
        this many voxels deep (None: not applied).

    Returns
    -------
    RegionHierarchy

    Examples
    --------
    A closed room 12 voxels long, labelled as two halves: the cut is as wide as the room, so
    the step has level 0 and any positive ``merge`` joins them:

    >>> import numpy as np, core
    >>> s = np.ones((14, 7, 7), bool); s[1:-1, 1:-1, 1:-1] = False
    >>> lab = np.where(s, 0, 1 + (np.arange(14) >= 7)[:, None, None]).astype(np.int32)
    >>> res = core.analyze(s, merge=0)
    >>> por = core.extract_portals(lab, res.opening)
    >>> reg = core.region_graph(lab, por, res.region_roots, res.opening)
    >>> tree = region_hierarchy(lab, res.opening, res.region_roots, por, reg)
    >>> tree.level.tolist(), cut_hierarchy(tree, 0.45).tolist(), cut_hierarchy(tree, 0).tolist()
    ([0.0], [0, 1, 1], [0, 1, 2])
    """
    del region_roots  # the root openings come with ``regions``
    n = len(regions)
    radii = [p.passage_radius or passage_radius(labels, opening, p) for p in portals]
    tree = _Tree(regions, portals, radii)
    comp = region_components(n, portals)
    space = np.bincount(comp, weights=[0] + [g.voxel_count for g in regions], minlength=n + 1)
    limit_of = {i: SLIVER_SHARE * space[comp[i]] for i in range(1, n + 1)}
    histograms = leaf_histograms(labels, n) if lintel is not None else None  # step 6's, and step 3's nooks
    tree.hist = None if histograms is None else dict(enumerate(histograms[0]))
    _merge_outside(tree, outside)
    for c, (a, _, _) in enumerate(tree.steps, start=n + 1):  # the outside's nodes: their space's
        limit_of[c] = limit_of[int(a)]
    _merge_slivers(tree, limit_of)
    boxes = leaf_boxes(labels, n) if section or lintel is not None else None
    _merge_shallow(tree, LowNooks(labels, portals, tree, lintel, boxes) if histograms is not None else None)
    _merge_by_passage(tree)
    steps = np.array(tree.steps, dtype=float).reshape(-1, 3)
    left, right = steps[:, 0].astype(np.int64), steps[:, 1].astype(np.int64)
    vol = np.array(tree.vol, np.int64)
    level = steps[:, 2]
    if section:  # step 5
        level = section_levels(left, right, level, vol, boxes, portals)
    if lintel is not None:  # step 6
        level = headroom_levels(left, right, level, vol, labels, portals, lintel, histograms)
    left, right, level, r, vol = in_level_order(n, left, right, level, np.array(tree.r, np.int64), vol)
    return RegionHierarchy(leaves=n, left=left, right=right, level=level, root_opening=r, voxel_count=vol)


def check_merge(merge) -> float:
    """``merge`` as a float in [0, 1], or a clear ValueError naming the range."""
    try:
        value = float(merge)
    except (TypeError, ValueError):
        value = float("nan")
    if isinstance(merge, bool) or not 0.0 <= value <= 1.0:
        raise ValueError(f"merge must be a number from 0 (the paper's regions) to 1 (merge all); got {merge!r}")
    return value


def cut_hierarchy(hierarchy: RegionHierarchy, merge: float) -> np.ndarray:
    """The labels of one level of the tree: every step with level below ``merge`` applied.

    Parameters
    ----------
    hierarchy : :class:`RegionHierarchy`.
    merge : float in [0, 1]. 0 merges nothing (the leaves exactly); any positive value joins
        the slivers and shallow regions; ``t`` also merges neighbours whose passage radius exceeds ``1 - t`` times
        the larger root opening; 1 merges every connected group.

    Returns
    -------
    (n + 1,) int32 mapping: leaf label -> merged label (1..k, numbered by their smallest
    leaf; 0 stays 0), so the merged labeling is ``mapping[labels]``.
    """
    merge = check_merge(merge)
    n = hierarchy.leaves
    top = np.arange(n + 1 + len(hierarchy.left))
    use = hierarchy.level < merge if merge < 1.0 else np.ones(len(hierarchy.left), bool)
    steps = np.flatnonzero(use)
    top[hierarchy.left[steps]] = n + 1 + steps  # each node is a child of at most one step
    top[hierarchy.right[steps]] = n + 1 + steps
    while True:  # pointer jumping to each node's topmost applied ancestor
        up = top[top]
        if np.array_equal(up, top):
            break
        top = up
    leaf_top = top[: n + 1]
    _, first = np.unique(leaf_top[1:], return_index=True)
    order = np.argsort(first)  # number merged regions by their smallest leaf
    rank = np.zeros(len(top), np.int32)
    rank[np.unique(leaf_top[1:])[order]] = np.arange(1, len(order) + 1, dtype=np.int32)
    out = rank[leaf_top]
    out[0] = 0
    return out
