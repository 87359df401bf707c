"""Portals as simple polygons: one n-gon per hole-free planar patch of portal faces.

Blender meshes take n-gons, so a staircase of voxel faces on one plane becomes one polygon
(its traced boundary) instead of many rectangles; patches with holes or pinches fall back to
the rectangles of :func:`core.io.polygons.merge_unit_squares`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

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


def _trace(u, v):
    """The boundary of a 4-connected set of unit squares at ``(u, v)`` as one counter-clockwise
    loop of corners (collinear corners dropped), or None if it has a hole or a pinch (two squares
    touching only at a corner), which one simple polygon cannot represent. The loop starts at its
    smallest corner (by u, then v)."""
    u = np.asarray(u, np.int64)
    v = np.asarray(v, np.int64)
    u0, v0 = int(u.min()), int(v.min())
    x, y = u - u0 + 1, v - v0 + 1
    span = int(y.max()) + 2
    img = np.zeros((int(x.max()) + 2, span), bool)
    img[x, y] = True
    # each edge of a square where the square beside it is empty, as the keys of its two corners
    # (corner (i, j) is the key (i - u0) * span + (j - v0))
    base = x * span + y - span - 1
    starts, ends = [], []
    for (du, dv), (a0, a1), (b0, b1) in _EDGES:
        free = base[~img[x + du, y + dv]]
        starts.append(free + (a0 * span + a1))
        ends.append(free + (b0 * span + b1))
    start, end = np.concatenate(starts), np.concatenate(ends)
    order = np.argsort(start, kind="stable")
    ordered = start[order]
    if (ordered[1:] == ordered[:-1]).any():
        return None  # pinch: two boundary edges leave one corner
    succ = order[np.searchsorted(ordered, end)].tolist()  # the edge that leaves each edge's end
    first = int(order[0])
    loop, i = [first], succ[first]
    while i != first:
        loop.append(i)
        i = succ[i]
    if len(loop) != len(start):
        return None  # more than one loop: a hole
    key = start[loop]
    ring = np.stack([key // span + u0, key % span + v0], 1)
    prev, after = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
    turn = ((ring[:, 0] - prev[:, 0]) * (after[:, 1] - ring[:, 1])
            != (ring[:, 1] - prev[:, 1]) * (after[:, 0] - ring[:, 0]))
    return ring[turn]


def _rings_to_world(rings, a, pl, nm, origin_scale):
    """(k, 2) rings in (u, v) of one plane -> world (k, 3) rings, reversed for -axis normals."""
    ua, va = [(1, 2), (2, 0), (0, 1)][a]
    out = []
    for ring in rings:
        if nm < 0:
            ring = ring[::-1]
        w = np.empty((len(ring), 3))
        w[:, a] = pl
        w[:, ua] = ring[:, 0]
        w[:, va] = ring[:, 1]
        out.append(w)
    return out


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
    rings = [rect.corners.reshape(-1, 3)]
    sizes = [np.full(len(j), 4, np.int64)]
    info = [np.stack([mj[:, 0], mj[:, 2], mj[:, 3], rect.area], 1).astype(np.float64)]
    # Several rectangles: trace each 4-connected component.
    many = np.flatnonzero(per_key > 1)
    if len(many):
        sq = np.isin(key, ukeys[many])
        kk, uu_all, vv_all = key[sq], u[sq], v[sq]
        order = np.argsort(kk, kind="stable")
        kk, uu_all, vv_all = kk[order], uu_all[order], vv_all[order]
        cut = np.flatnonzero(np.diff(kk)) + 1
        for uu, vv, k0 in zip(np.split(uu_all, cut), np.split(vv_all, cut), kk[np.r_[0, cut]]):
            a, pl, nm, gr = meta[np.searchsorted(ukeys, k0)]
            comp = _components(uu, vv)
            for c in range(1, int(comp.max()) + 1):
                sel = comp == c
                cu, cv = uu[sel], vv[sel]
                u0, u1, v0, v1 = int(cu.min()), int(cu.max()) + 1, int(cv.min()), int(cv.max()) + 1
                if (u1 - u0) * (v1 - v0) == len(cu):
                    loop = np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]])
                else:
                    loop = _trace(cu, cv)
                if loop is not None:  # a simple polygon of unit squares: its area is their count
                    parts, areas = [loop], [len(cu)]
                else:
                    _, q0, t0, q1, t1 = merge_unit_squares(np.zeros(len(cu)), cu, cv)
                    parts = [np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
                             for x0, y0, x1, y1 in zip(q0, t0, q1, t1)]
                    areas = (q1 - q0) * (t1 - t0)
                rings += _rings_to_world(parts, a, pl, nm, None)
                sizes.append(np.array([len(p) for p in parts], np.int64))
                info.append(np.array([(a, nm, gr, area) for area in areas], np.float64))
    m = np.concatenate(info)
    verts = np.asarray(origin, np.float64) + np.concatenate(rings) * float(voxel_size)
    return NGons(verts, np.concatenate(sizes), m[:, 0].astype(np.int8),
                 m[:, 1].astype(np.int8), m[:, 2].astype(np.int32), m[:, 3] * float(voxel_size) ** 2)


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
