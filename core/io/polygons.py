"""Portals and region overlays as plain polygon data in world units (no bpy).

A portal face row ``(i, j, k, axis)`` is the 2-face between voxel ``(i, j, k)`` and its
``+axis`` neighbour: a unit square on the voxel-corner plane ``ijk[axis] + 1``. Squares of one
plane and one group merge into rectangles (:func:`merge_unit_squares`); :mod:`core.io.ngons`
merges them further into simple polygons. The Blender glue and the exporters consume these.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._runtime.threads import run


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


def rectangles(axis, plane, box, normal, group, frame) -> Polygons:
    """World rectangles from voxel-corner coordinates: one per row of ``axis`` (the normal's
    axis), ``plane`` (its voxel-corner coordinate), ``box`` = ``(u0, v0, u1, v1)`` (the
    corners along the two other axes, in right-handed order), ``normal`` (+1 or -1) and
    ``group``; ``frame`` = ``(origin, voxel_size)`` of the grid."""
    u0, v0, u1, v1 = box
    origin, voxel_size = frame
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


def face_uv(ijk, axis):
    """The two in-plane voxel coordinates (u, v) of each face row's voxel ``ijk``, across ``axis``."""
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
        return rectangles(e, e, (e, e, e, e), e, e, (origin, voxel_size))
    faces = np.concatenate([p.faces for p in portals]).astype(np.int64)
    pid = np.concatenate([np.full(len(p.faces), i, np.int64) for i, p in enumerate(portals)])
    axis = faces[:, 3]
    ijk = faces[:, :3]
    plane = ijk[np.arange(len(ijk)), axis] + 1
    u, v = face_uv(ijk, axis)
    key = (pid * 3 + axis) * (1 << 20) + plane
    k, u0, v0, u1, v1 = merge_unit_squares(key, u, v)
    plane = k % (1 << 20)
    axis = (k >> 20) % 3
    pid = (k >> 20) // 3
    return rectangles(axis, plane, (u0, v0, u1, v1), np.ones_like(axis), pid, (origin, voxel_size))


def overlay_polygons(result, threads: int = 1) -> Polygons:
    """The paper's region visualisation (Section 4) as merged world rectangles.

    Every face between a scene voxel x ∈ S and an empty voxel y ∈ E gets the label of y;
    the rectangle faces y (its normal points from x to y) and ``group`` is that label.
    Squares merge as in :func:`merge_unit_squares` (runs, then identical runs stacked), the runs
    along the in-plane axis that is last in memory, so that the faces come out of the grid
    already in run order and only the runs, not the faces, are sorted. The six sides (three
    axes, two normals) run on ``threads`` threads; the result is the same for any count.
    """
    solid, labels = result.grid.solid, result.labels
    labelled = labels > 0
    sides = [(a, normal) for a in range(3) if solid.shape[a] > 1 for normal in (1, -1)]
    done = run([lambda a=a, n=n: _side_rectangles(solid, labels, labelled, a, n) for a, n in sides], threads)
    found = [(a, normal, r) for (a, normal), r in zip(sides, done) if r is not None]
    if not found:
        e = np.zeros(0, np.int64)
        return rectangles(e, e, (e, e, e, e), e, e, (result.origin, result.voxel_size))
    # (u, v) of a face across axis a are its (y, z), (z, x), (x, y): the stack axis is u but
    # across y, where the runs go along u (z)
    cols = [np.concatenate(c) for c in zip(*[
        (np.full(len(r[0]), a), r[0] + 1, *(r[1:5] if a != 1 else (r[2], r[1], r[4], r[3])),
         np.full(len(r[0]), normal), r[5]) for a, normal, r in found])]
    axis, plane, u0, v0, u1, v1, normal, label = cols
    return rectangles(axis, plane, (u0, v0, u1, v1), normal, label, (result.origin, result.voxel_size))


def _side_rectangles(solid, labels, labelled, a: int, normal: int):
    """:func:`_stacked_runs` of the faces across axis ``a`` whose empty voxel lies on the
    ``normal`` side of their scene voxel; None where there is none."""
    shape, n = solid.shape, solid.shape[a]
    strides = (shape[1] * shape[2], shape[2], 1)
    lo = (slice(None),) * a + (slice(0, n - 1),)
    hi = (slice(None),) * a + (slice(1, n),)
    m, step = (solid[lo] & labelled[hi], strides[a]) if normal > 0 else (solid[hi] & labelled[lo], 0)
    if a == 2:  # the runs go along y: the mask in (x, z, y) order
        m = np.ascontiguousarray(m.transpose(0, 2, 1))
    c0, c1, c2 = np.unravel_index(np.flatnonzero(m), m.shape)
    if not c0.size:
        return None
    i, j, k = (c0, c2, c1) if a == 2 else (c0, c1, c2)  # the face's lower voxel
    lab = labels.reshape(-1)[i * strides[0] + j * strides[1] + k + step].astype(np.int64)  # the empty side
    plane, stack = (c0, c1) if a == 0 else (c1, c0)
    return _stacked_runs(plane, stack, c2, lab, max(shape))


def _stacked_runs(plane, stack, run, lab, size: int):
    """Rectangles of unit squares given in run order (consecutive ``run`` coordinates of one
    plane, stack row and label are adjacent): ``(plane, s0, r0, s1, r1, label)``, ``s1`` and
    ``r1`` exclusive. ``size`` bounds every coordinate."""
    brk = np.ones(plane.size, bool)
    brk[1:] = (run[1:] != run[:-1] + 1) | (stack[1:] != stack[:-1]) | (plane[1:] != plane[:-1]) \
        | (lab[1:] != lab[:-1])
    start = np.flatnonzero(brk)
    end = np.r_[start[1:], plane.size]
    p, st, lab, r0, r1 = plane[start], stack[start], lab[start], run[start], run[end - 1] + 1
    # identical runs (label, plane, r0, r1) on consecutive stack rows become one rectangle
    bits = int(size + 1).bit_length()
    if 4 * bits + int(lab.max()).bit_length() <= 62:
        order = np.argsort((((lab << bits | p) << bits | r0) << bits | r1) << bits | st, kind="stable")
    else:
        order = np.lexsort((st, r1, r0, p, lab))
    p, st, lab, r0, r1 = p[order], st[order], lab[order], r0[order], r1[order]
    brk = np.ones(p.size, bool)
    brk[1:] = (lab[1:] != lab[:-1]) | (p[1:] != p[:-1]) | (r0[1:] != r0[:-1]) | (r1[1:] != r1[:-1]) \
        | (st[1:] != st[:-1] + 1)
    start = np.flatnonzero(brk)
    end = np.r_[start[1:], p.size]
    return p[start], st[start], r0[start], st[end - 1] + 1, r1[start], lab[start]


def mesh_arrays(polys: Polygons):
    """Unshared vertices and quad faces of polygons: ``(vertices (4n, 3), faces (n, 4))``."""
    n = len(polys)
    return polys.corners.reshape(-1, 3), np.arange(4 * n, dtype=np.int64).reshape(n, 4)
