"""Turn analysis results into plain polygon data (no bpy): portals, region overlays, colours.

Everything here is NumPy in, NumPy out, in world units given the grid's ``origin`` and
``voxel_size``. The Blender glue (:mod:`.objects`) and the exporters (:mod:`.exchange`)
consume the same :class:`Polygons`.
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

    def select(self, mask) -> "Polygons":
        return Polygons(self.corners[mask], self.axis[mask], self.normal[mask],
                        self.group[mask], self.area[mask])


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


def portal_polygons(portals, origin, voxel_size) -> Polygons:
    """The opening portals (Definition 12) as merged world rectangles, ``group`` = portal index.

    A portal face row ``(i, j, k, axis)`` is the 2-face between voxel ``(i, j, k)`` and its
    ``+axis`` neighbour: it lies on the voxel-corner plane ``ijk[axis] + 1``. Normals point
    from the lower-labelled region ``a`` to ``b`` where possible; a face's orientation is not
    meaningful for a portal, so all faces of one plane share ``+axis``.
    """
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


def overlay_polygons(solid, labels, origin, voxel_size) -> Polygons:
    """The paper's region visualisation (Section 4) as merged world rectangles.

    Every face between a scene voxel x ∈ S and an empty voxel y ∈ E gets the label of y;
    the rectangle faces y (its normal points from x to y) and ``group`` is that label.
    """
    solid = np.asarray(solid, bool)
    labels = np.asarray(labels)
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


def region_colors(count: int, seed: int = 0) -> np.ndarray:
    """``count + 1`` distinct RGBA colours (linear), row 0 (scene / no region) grey.

    The core's palette (:func:`core.picture.region_colours`, sRGB, golden-ratio hues), so
    Blender's overlay and the core's pictures colour a region alike.
    """
    from ._core import core

    rgb = core.picture.region_colours(count, seed=7 + seed).astype(np.float64) / 255.0
    rgb = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)  # sRGB -> linear
    out = np.concatenate([rgb, np.ones((count + 1, 1))], 1)
    out[0] = (0.5, 0.5, 0.5, 1.0)
    return out.astype(np.float32)


def mesh_arrays(polys: Polygons):
    """Unshared vertices and quad faces of polygons: ``(vertices (4n, 3), faces (n, 4))``."""
    n = len(polys)
    return polys.corners.reshape(-1, 3), np.arange(4 * n, dtype=np.int64).reshape(n, 4)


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


def _trace(squares):
    """The boundary of a 4-connected set of unit squares as one counter-clockwise loop of
    corners (collinear corners dropped), or None if it has a hole or a pinch (two squares
    touching only at a corner), which one simple polygon cannot represent."""
    nxt = {}
    for (u, v) in squares:
        for a, b, nb in (((u, v), (u + 1, v), (u, v - 1)), ((u + 1, v), (u + 1, v + 1), (u + 1, v)),
                         ((u + 1, v + 1), (u, v + 1), (u, v + 1)), ((u, v + 1), (u, v), (u - 1, v))):
            if nb not in squares:
                if a in nxt:
                    return None  # pinch: two boundary edges leave one corner
                nxt[a] = b
    start = min(nxt)
    loop, p = [start], nxt[start]
    while p != start:
        loop.append(p)
        p = nxt[p]
    if len(loop) != len(nxt):
        return None  # more than one loop: a hole
    n = len(loop)
    keep = [p for i, p in enumerate(loop)
            if (p[0] - loop[i - 1][0]) * (loop[(i + 1) % n][1] - p[1])
            != (p[1] - loop[i - 1][1]) * (loop[(i + 1) % n][0] - p[0])]
    return np.array(keep)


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


def _shoelace(ring):
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * abs(float(x @ np.r_[y[1:], y[:1]] - y @ np.r_[x[1:], x[:1]]))


def ngons_from_squares(key, u, v, axis, plane, normal, group, origin, voxel_size) -> NGons:
    """Merge unit squares into as few simple polygons as planes and topology allow.

    Squares sharing ``key`` (one plane of one group) are split into 4-connected components;
    a component without holes or pinches becomes one polygon (its traced boundary), any other
    component falls back to :func:`merge_unit_squares` rectangles. ``axis``, ``plane``,
    ``normal``, ``group`` are per square and constant per key. Keys whose squares already make
    one rectangle (most of them) skip the tracing.
    """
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
    rect = _rectangles(mj[:, 0], mj[:, 1], r0[j], s0[j], r1[j], s1[j], mj[:, 2], mj[:, 3], np.zeros(3), 1.0)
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
                    loop = _trace(set(zip(cu.tolist(), cv.tolist())))
                if loop is not None:
                    parts = [loop]
                else:
                    _, q0, t0, q1, t1 = merge_unit_squares(np.zeros(len(cu)), cu, cv)
                    parts = [np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
                             for x0, y0, x1, y1 in zip(q0, t0, q1, t1)]
                rings += _rings_to_world(parts, a, pl, nm, None)
                sizes.append(np.array([len(p) for p in parts], np.int64))
                info.append(np.array([(a, nm, gr, _shoelace(p)) for p in parts], np.float64))
    m = np.concatenate(info)
    verts = np.asarray(origin, np.float64) + np.concatenate(rings) * float(voxel_size)
    return NGons(verts, np.concatenate(sizes), m[:, 0].astype(np.int8),
                 m[:, 1].astype(np.int8), m[:, 2].astype(np.int32), m[:, 3] * float(voxel_size) ** 2)


def _components(u, v):
    """4-connected components of unit squares at (u, v) (labels 1..n per square)."""
    import cc3d
    if len(u) == 1:
        return np.ones(1, np.int64)
    u0, v0 = u.min(), v.min()
    img = np.zeros((u.max() - u0 + 1, v.max() - v0 + 1), np.uint8)
    img[u - u0, v - v0] = 1
    lab = cc3d.connected_components(img, connectivity=4)
    return lab[u - u0, v - v0]


def portal_ngons(portals, origin, voxel_size) -> NGons:
    """The portals as simple polygons (``group`` = portal index): for Blender meshes."""
    if not portals:
        return ngons_from_squares(*(np.zeros(0, np.int64),) * 7, origin, voxel_size)
    faces = np.concatenate([p.faces for p in portals]).astype(np.int64)
    pid = np.concatenate([np.full(len(p.faces), i, np.int64) for i, p in enumerate(portals)])
    axis = faces[:, 3]
    ijk = faces[:, :3]
    plane = ijk[np.arange(len(ijk)), axis] + 1
    u, v = _uv(ijk, axis)
    key = (pid * 3 + axis) * (1 << 20) + plane
    return ngons_from_squares(key, u, v, axis, plane, np.ones_like(axis), pid, origin, voxel_size)


def overlay_ngons(solid, labels, origin, voxel_size) -> NGons:
    """The region overlay (see :func:`overlay_polygons`) as simple polygons, ``group`` = label."""
    solid = np.asarray(solid, bool)
    labels = np.asarray(labels)
    cols = {k: [] for k in ("key", "u", "v", "axis", "plane", "normal", "group")}
    for a in range(3):
        n = solid.shape[a]
        if n < 2:
            continue
        lo_s, hi_s = np.take(solid, np.arange(n - 1), axis=a), np.take(solid, np.arange(1, n), axis=a)
        lo_l, hi_l = np.take(labels, np.arange(n - 1), axis=a), np.take(labels, np.arange(1, n), axis=a)
        for direction, m, lab in ((+1, lo_s & (hi_l > 0), hi_l), (-1, hi_s & (lo_l > 0), lo_l)):
            ijk = np.argwhere(m)
            if not len(ijk):
                continue
            ax = np.full(len(ijk), a, np.int64)
            u, v = _uv(ijk, ax)
            plane = ijk[:, a] + 1
            L = lab[m].astype(np.int64)
            cols["key"].append(((L * 3 + a) * 2 + (direction > 0)) * (1 << 20) + plane)
            for k, x in (("u", u), ("v", v), ("axis", ax), ("plane", plane),
                         ("normal", np.full(len(ijk), direction)), ("group", L)):
                cols[k].append(x)
    if not cols["key"]:
        return ngons_from_squares(*(np.zeros(0, np.int64),) * 7, origin, voxel_size)
    c = {k: np.concatenate(x) for k, x in cols.items()}
    return ngons_from_squares(c["key"], c["u"], c["v"], c["axis"], c["plane"], c["normal"], c["group"],
                              origin, voxel_size)
