"""Portals as simple polygons: one n-gon per hole-free planar patch of portal faces.

Blender meshes take n-gons, so a staircase of voxel faces on one plane becomes one polygon
(its traced boundary) instead of many rectangles; patches with holes or pinches fall back to
the rectangles of :func:`core.io.polygons.merge_unit_squares`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import cc3d
import numpy as np

from .polygons import face_uv, merge_unit_squares, rectangles


@dataclass(frozen=True)
class NGons:
    """Simple polygons (any number of corners, possibly concave, no holes) in world units.

    Attributes
    ----------
    vertices : (n, 3) float64, the corners of all polygons, polygon after polygon.
    sizes : (m,) int64, corners per polygon (``vertices`` is split by ``cumsum(sizes)``).
    axis, normal, group, area : (m,) as in :class:`Polygons`.
    """

    vertices: np.ndarray = field(repr=False)
    sizes: np.ndarray = field(repr=False)
    axis: np.ndarray = field(repr=False)
    normal: np.ndarray = field(repr=False)
    group: np.ndarray = field(repr=False)
    area: np.ndarray = field(repr=False)

    def __len__(self):
        return int(self.sizes.shape[0])


_EDGES = (((0, -1), (0, 0), (1, 0)), ((1, 0), (1, 0), (1, 1)),  # (beside, start corner, end corner)
          ((0, 1), (1, 1), (0, 1)), ((-1, 0), (0, 1), (0, 0)))     # of a square's edges, counter-clockwise


def ngons_from_squares(key, u, v, squares, frame) -> NGons:
    """Merge unit squares into as few simple polygons as planes and topology allow.

    Squares sharing ``key`` (one plane of one group) are split into 4-connected components;
    a component without holes or pinches becomes one polygon (its traced boundary), any other
    component falls back to :func:`merge_unit_squares` rectangles. ``squares`` is
    ``(axis, plane, normal, group)``, per square and constant per key; ``frame`` is the grid's
    ``(origin, voxel_size)``. Keys whose squares already make one rectangle (most of them)
    skip the tracing.
    """
    axis, plane, normal, group = squares
    origin, voxel_size = frame
    key = np.asarray(key, np.int64)
    u = np.asarray(u, np.int64)
    v = np.asarray(v, np.int64)
    if key.size == 0:
        e = np.zeros(0)
        return NGons(np.zeros((0, 3)), e.astype(np.int64), e.astype(np.int8), e.astype(np.int8),
                     e.astype(np.int32), e)
    ukeys, first = np.unique(key, return_index=True)
    meta = np.stack([np.asarray(x, np.int64)[first] for x in (axis, plane, normal, group)], 1)
    k, r0, s0, r1, s1 = merge_unit_squares(key, u, v)
    ki = np.searchsorted(ukeys, k)
    per_key = np.bincount(ki, minlength=len(ukeys))
    single = per_key[ki] == 1
    # One rectangle per key (most keys): its four corners, vectorised.
    j = np.flatnonzero(single)
    mj = meta[ki[j]]
    rect = rectangles(mj[:, 0], mj[:, 1], (r0[j], s0[j], r1[j], s1[j]), mj[:, 2], mj[:, 3], (np.zeros(3), 1.0))
    rings = [rect.corners.reshape(-1, 3)]  # world units of a unit grid at 0, until the end
    sizes = [np.full(len(j), 4, np.int64)]
    info = [np.stack([mj[:, 0], mj[:, 2], mj[:, 3], rect.area], 1).astype(np.float64)]
    # Several rectangles: every key's boundary loops traced at once; the keys with a hole or a
    # pinch again component by component, as rectangles where a component has one.
    many = np.flatnonzero(per_key > 1)
    if len(many):
        sq = np.isin(key, ukeys[many])
        order = np.argsort(key[sq], kind="stable")
        kq, uu, vv = np.searchsorted(ukeys, key[sq][order]), u[sq][order], v[sq][order]
        loops = _traced_loops(kq, uu, vv)
        bad = np.isin(kq, loops.bad)
        if bad.any():
            loops = _merged(loops, _component_loops(kq[bad], uu[bad], vv[bad]))
        w, rows = _loop_rings(loops, meta)
        rings.append(w)
        sizes.append(loops.sizes)
        info.append(rows)
    m = np.concatenate(info)
    verts = np.asarray(origin, np.float64) + np.concatenate(rings) * float(voxel_size)
    return NGons(verts, np.concatenate(sizes), m[:, 0].astype(np.int8),
                 m[:, 1].astype(np.int8), m[:, 2].astype(np.int32), m[:, 3] * float(voxel_size) ** 2)



def _gather_runs(begin, length, which):
    """The indices of runs ``which`` of a ragged array (run i: ``begin[i]``, ``length[i]`` long),
    run after run."""
    lens = length[which]
    return np.repeat(begin[which] - np.cumsum(lens) + lens, lens) + np.arange(int(lens.sum()))


@dataclass(frozen=True)
class _Loops:
    """Boundary loops of squares of many keys: ``key`` (index into the keys) and the corners
    ``(u, v)`` of each loop's turns, loop after loop, each counter-clockwise from its smallest
    corner; ``sizes`` per loop; ``bad``: the keys with a hole or a pinch, not among the loops."""

    key: np.ndarray
    u: np.ndarray
    v: np.ndarray
    sizes: np.ndarray
    area: np.ndarray
    bad: np.ndarray


def _traced_loops(ki, u, v) -> _Loops:
    """:func:`_trace` of every key's squares at once (``ki`` sorted). A key whose loops all turn
    counter-clockwise is a set of simple polygons, one per 4-connected component, in the order
    of their smallest squares (as ``_components`` numbers them); a clockwise loop is a hole."""
    u0, v0 = int(u.min()) - 1, int(v.min()) - 1
    W, H = int(u.max()) - u0 + 2, int(v.max()) - v0 + 2  # corners and neighbours stay inside
    e = np.zeros(0, np.int64)
    if (int(ki.max()) + 1) * W * H >= 1 << 62:
        return _Loops(e, e, e, e, e, np.unique(ki))
    sid = (ki * W + (u - u0)) * H + (v - v0)
    present = np.sort(sid)
    starts, ends = [], []
    for (du, dv), (a0, a1), (b0, b1) in _EDGES:
        beside = sid + du * H + dv
        at = np.minimum(np.searchsorted(present, beside), len(present) - 1)
        free = sid[present[at] != beside]
        starts.append(free + (a0 * H + a1))
        ends.append(free + (b0 * H + b1))
    start, end = np.concatenate(starts), np.concatenate(ends)
    order = np.argsort(start, kind="stable")
    start, end = start[order], end[order]
    owner = start // (W * H)
    bad = np.unique(owner[1:][start[1:] == start[:-1]])  # a pinch: two edges leave one corner
    keep = ~np.isin(owner, bad)
    start, end, owner = start[keep], end[keep], owner[keep]
    n = len(start)
    succ = np.searchsorted(start, end)
    # each loop's smallest edge index (its smallest corner) by pointer jumping
    root, jump, span = np.arange(n), succ, 1
    while span < n:
        root, jump, span = np.minimum(root, root[jump]), jump[jump], 2 * span
    cu, cv = start // H % W, start % H
    eu, ev = end // H % W, end % H
    twice = np.bincount(root, cu * ev - eu * cv, minlength=n)  # twice each loop's signed area
    roots = np.flatnonzero(root == np.arange(n))
    bad = np.union1d(bad, owner[roots[twice[roots] <= 0]])
    # each edge's distance to its loop's last edge (list ranking), for the loop's order
    nxt = np.where(succ == root, np.arange(n), succ)
    dist = (nxt != np.arange(n)).astype(np.int64)
    for _ in range(max(1, int(n).bit_length())):
        dist, nxt = dist + dist[nxt], nxt[nxt]
    seq = np.lexsort((-dist, root))
    seq = seq[~np.isin(owner[seq], bad)]
    if not len(seq):
        return _Loops(e, e, e, e, e, bad)
    du, dv = (eu - cu)[seq], (ev - cv)[seq]
    first = np.r_[True, root[seq][1:] != root[seq][:-1]]
    head = np.flatnonzero(first)
    length = np.diff(np.r_[head, len(seq)])
    prev = np.arange(len(seq)) - 1
    prev[head] = head + length - 1
    turn = du[prev] * dv != dv[prev] * du
    loop = np.cumsum(first) - 1
    corners = seq[turn]
    return _Loops(owner[seq[head]], cu[corners] + u0, cv[corners] + v0, np.bincount(loop[turn], minlength=len(head)),
                  twice[root[seq[head]]] // 2, bad)


def _loop_rings(loops: _Loops, meta):
    """``loops`` as polygons in grid units: corners (n, 3), reversed for -axis normals, and
    one row ``(axis, normal, group, area)`` per polygon."""
    a, pl, nm, gr = (meta[loops.key, c] for c in range(4))
    per = np.repeat(np.arange(len(loops.sizes)), loops.sizes)
    begin = np.cumsum(loops.sizes) - loops.sizes
    rows = np.arange(len(per))
    src = np.where(nm[per] < 0, 2 * begin[per] + loops.sizes[per] - 1 - rows, rows)
    w = np.empty((len(per), 3))
    av = a[per]
    w[rows, av] = pl[per]
    w[rows, (av + 1) % 3] = loops.u[src]
    w[rows, (av + 2) % 3] = loops.v[src]
    return w, np.stack([a, nm, gr, loops.area], 1).astype(np.float64)


def _merged(a: _Loops, b: _Loops) -> _Loops:
    """The loops of ``a`` and ``b`` (keys apart) in the order of their keys."""
    key = np.concatenate([a.key, b.key])
    sizes = np.concatenate([a.sizes, b.sizes])
    order = np.argsort(key, kind="stable")
    take = _gather_runs(np.cumsum(sizes) - sizes, sizes, order)
    return _Loops(key[order], np.concatenate([a.u, b.u])[take], np.concatenate([a.v, b.v])[take], sizes[order],
                  np.concatenate([a.area, b.area])[order], np.union1d(a.bad, b.bad))


def _component_loops(ki, u, v) -> _Loops:
    """The loops of keys with a hole or a pinch (``ki`` sorted), component by component: each
    4-connected component's traced loop, or its rectangles where it has a hole or a pinch."""
    cut = np.flatnonzero(np.diff(ki)) + 1
    comp, owner, base = [], [], 0
    for cu, cv, k0 in zip(np.split(u, cut), np.split(v, cut), ki[np.r_[0, cut]]):
        c = _components(cu, cv) - 1
        comp.append(c + base)
        owner.append(np.full(int(c.max()) + 1, k0))
        base += int(c.max()) + 1
    cid, owner = np.concatenate(comp), np.concatenate(owner)
    order = np.argsort(cid, kind="stable")
    cid, u, v = cid[order], u[order], v[order]
    loops = _traced_loops(cid, u, v)
    holed = np.isin(cid, loops.bad)
    k, q0, t0, q1, t1 = merge_unit_squares(cid[holed], u[holed], v[holed])
    rects = _Loops(k, np.stack([q0, q1, q1, q0], 1).ravel(), np.stack([t0, t0, t1, t1], 1).ravel(),
                   np.full(len(k), 4, np.int64), (q1 - q0) * (t1 - t0), np.zeros(0, np.int64))
    both = _merged(replace(loops, bad=np.zeros(0, np.int64)), rects)
    return replace(both, key=owner[both.key])

def _components(u, v):
    """4-connected components of unit squares at (u, v) (labels 1..n per square)."""
    if len(u) == 1:
        return np.ones(1, np.int64)
    u0, v0 = u.min(), v.min()
    img = np.zeros((u.max() - u0 + 1, v.max() - v0 + 1), np.uint8)
    img[u - u0, v - v0] = 1
    lab = cc3d.connected_components(img, connectivity=4)
    return lab[u - u0, v - v0]


def portal_ngons(result) -> NGons:
    """The portals as simple polygons (``group`` = portal index): for Blender meshes."""
    portals, origin, voxel_size = result.portals, result.origin, result.voxel_size
    if not portals:
        e = np.zeros(0, np.int64)
        return ngons_from_squares(e, e, e, (e, e, e, e), (origin, voxel_size))
    faces = np.concatenate([p.faces for p in portals]).astype(np.int64)
    pid = np.concatenate([np.full(len(p.faces), i, np.int64) for i, p in enumerate(portals)])
    axis = faces[:, 3]
    ijk = faces[:, :3]
    plane = ijk[np.arange(len(ijk)), axis] + 1
    u, v = face_uv(ijk, axis)
    key = (pid * 3 + axis) * (1 << 20) + plane
    return ngons_from_squares(key, u, v, (axis, plane, np.ones_like(axis), pid), (origin, voxel_size))
