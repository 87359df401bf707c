"""Portals and region overlays as plain polygon data in world units (no bpy).

A portal face row ``(i, j, k, axis)`` is the 2-face between voxel ``(i, j, k)`` and its
``+axis`` neighbour: a unit square on the voxel-corner plane ``ijk[axis] + 1``. Squares of one
plane and one group merge into rectangles (:func:`merge_unit_squares`); :mod:`core.io.ngons`
merges them further into simple polygons. The Blender glue and the exporters consume these.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Polygons:
    """Axis-aligned rectangles in world units.

    Attributes
    ----------
    corners : (n, 4, 3) float64, counter-clockwise seen from the side ``normal`` points to.
    axis : (n,) int8, the axis the rectangle is perpendicular to.
    normal : (n,) int8, +1 or -1 along ``axis``.
    group : (n,) int32, what the rectangle belongs to (portal index, or region label).
    area : (n,) float64, world units squared.
    """

    corners: np.ndarray = field(repr=False)
    axis: np.ndarray = field(repr=False)
    normal: np.ndarray = field(repr=False)
    group: np.ndarray = field(repr=False)
    area: np.ndarray = field(repr=False)

    def __len__(self):
        return int(self.axis.shape[0])


def merge_unit_squares(key, u, v):
    """Merge unit squares of a grid plane into rectangles (greedy, run-length then stack).

    Squares are unit cells at integer ``(u, v)``; squares with different ``key`` (plane,
    group) never merge. Runs along ``u`` are found first, then identical runs on consecutive
    ``v`` rows are stacked: every square is covered exactly once, and a full rectangle of
    squares becomes one rectangle. Fully vectorised.

    Returns
    -------
    key, u0, v0, u1, v1 : arrays, one entry per rectangle, ``u1``/``v1`` exclusive.

    Examples
    --------
    >>> k = np.zeros(6, int); u = np.array([0, 1, 2, 0, 1, 2]); v = np.array([0, 0, 0, 1, 1, 1])
    >>> [a.tolist() for a in merge_unit_squares(k, u, v)]
    [[0], [0], [0], [3], [2]]
    """
    key = np.asarray(key, np.int64)
    u = np.asarray(u, np.int64)
    v = np.asarray(v, np.int64)
    if key.size == 0:
        e = np.zeros(0, np.int64)
        return e, e, e, e, e
    order = np.lexsort((u, v, key))
    key, u, v = key[order], u[order], v[order]
    brk = np.ones(key.size, bool)
    brk[1:] = (key[1:] != key[:-1]) | (v[1:] != v[:-1]) | (u[1:] != u[:-1] + 1)
    start = np.flatnonzero(brk)
    end = np.r_[start[1:], key.size]
    rk, rv, ru0 = key[start], v[start], u[start]
    ru1 = u[end - 1] + 1
    order = np.lexsort((rv, ru1, ru0, rk))
    rk, rv, ru0, ru1 = rk[order], rv[order], ru0[order], ru1[order]
    brk = np.ones(rk.size, bool)
    brk[1:] = (rk[1:] != rk[:-1]) | (ru0[1:] != ru0[:-1]) | (ru1[1:] != ru1[:-1]) | (rv[1:] != rv[:-1] + 1)
    start = np.flatnonzero(brk)
    end = np.r_[start[1:], rk.size]
    return rk[start], ru0[start], rv[start], ru1[start], rv[end - 1] + 1


def _rectangles(axis, plane, u0, v0, u1, v1, normal, group, origin, voxel_size):
    """World corners of rectangles given in voxel-corner coordinates."""
    n = axis.size
    corners = np.zeros((n, 4, 3), np.float64)
    for a in range(3):
        sel = axis == a
        if not sel.any():
            continue
        ua, va = [(1, 2), (2, 0), (0, 1)][a]  # (u, v, axis) is right-handed
        uu = np.stack([u0[sel], u1[sel], u1[sel], u0[sel]], 1)
        vv = np.stack([v0[sel], v0[sel], v1[sel], v1[sel]], 1)
        flip = normal[sel] < 0  # reverse the winding so the face looks along -axis
        uu[flip] = uu[flip][:, ::-1]
        vv[flip] = vv[flip][:, ::-1]
        c = np.zeros((sel.sum(), 4, 3), np.float64)
        c[..., a] = plane[sel][:, None]
        c[..., ua] = uu
        c[..., va] = vv
        corners[sel] = c
    corners = np.asarray(origin, np.float64) + corners * float(voxel_size)
    area = (u1 - u0) * (v1 - v0) * float(voxel_size) ** 2
    return Polygons(corners, axis.astype(np.int8), normal.astype(np.int8),
                    group.astype(np.int32), area.astype(np.float64))


def _uv(ijk, axis):
    ua = np.array([1, 2, 0])[axis]
    va = np.array([2, 0, 1])[axis]
    r = np.arange(len(ijk))
    return ijk[r, ua], ijk[r, va]


def portal_polygons(result) -> Polygons:
    """The opening portals (Definition 12) as merged world rectangles, ``group`` = portal index.

    A portal face row ``(i, j, k, axis)`` is the 2-face between voxel ``(i, j, k)`` and its
    ``+axis`` neighbour: it lies on the voxel-corner plane ``ijk[axis] + 1``. Normals point
    from the lower-labelled region ``a`` to ``b`` where possible; a face's orientation is not
    meaningful for a portal, so all faces of one plane share ``+axis``.
    """
    portals, origin, voxel_size = result.portals, result.origin, result.voxel_size
    if not portals:
        e = np.zeros(0, np.int64)
        return _rectangles(e, e, e, e, e, e, e, e, origin, voxel_size)
    faces = np.concatenate([p.faces for p in portals]).astype(np.int64)
    pid = np.concatenate([np.full(len(p.faces), i, np.int64) for i, p in enumerate(portals)])
    axis = faces[:, 3]
    ijk = faces[:, :3]
    plane = ijk[np.arange(len(ijk)), axis] + 1
    u, v = _uv(ijk, axis)
    key = (pid * 3 + axis) * (1 << 20) + plane
    k, u0, v0, u1, v1 = merge_unit_squares(key, u, v)
    plane = k % (1 << 20)
    axis = (k >> 20) % 3
    pid = (k >> 20) // 3
    return _rectangles(axis, plane, u0, v0, u1, v1, np.ones_like(axis), pid, origin, voxel_size)


def overlay_polygons(result) -> Polygons:
    """The paper's region visualisation (Section 4) as merged world rectangles.

    Every face between a scene voxel x ∈ S and an empty voxel y ∈ E gets the label of y;
    the rectangle faces y (its normal points from x to y) and ``group`` is that label.
    """
    solid, labels = result.grid.solid, result.labels
    origin, voxel_size = result.origin, result.voxel_size
    keys, us, vs = [], [], []
    for a in range(3):
        if solid.shape[a] < 2:
            continue
        n = solid.shape[a]
        lo_s = np.take(solid, np.arange(n - 1), axis=a)
        hi_s = np.take(solid, np.arange(1, n), axis=a)
        lo_l = np.take(labels, np.arange(n - 1), axis=a)
        hi_l = np.take(labels, np.arange(1, n), axis=a)
        for direction, m, lab in ((+1, lo_s & (hi_l > 0), hi_l), (-1, hi_s & (lo_l > 0), lo_l)):
            ijk = np.argwhere(m)
            if not len(ijk):
                continue
            ax = np.full(len(ijk), a, np.int64)
            u, v = _uv(ijk, ax)
            plane = ijk[:, a] + 1
            L = lab[m].astype(np.int64)
            keys.append(((L * 3 + a) * 2 + (direction > 0)) * (1 << 20) + plane)
            us.append(u)
            vs.append(v)
    if not keys:
        e = np.zeros(0, np.int64)
        return _rectangles(e, e, e, e, e, e, e, e, origin, voxel_size)
    k, u0, v0, u1, v1 = merge_unit_squares(np.concatenate(keys), np.concatenate(us), np.concatenate(vs))
    plane = k % (1 << 20)
    rest = k >> 20
    normal = np.where(rest % 2 == 1, 1, -1)
    rest = rest // 2
    axis = rest % 3
    label = rest // 3
    return _rectangles(axis, plane, u0, v0, u1, v1, normal, label, origin, voxel_size)


def mesh_arrays(polys: Polygons):
    """Unshared vertices and quad faces of polygons: ``(vertices (4n, 3), faces (n, 4))``."""
    n = len(polys)
    return polys.corners.reshape(-1, 3), np.arange(4 * n, dtype=np.int64).reshape(n, 4)
