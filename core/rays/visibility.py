"""Which parts of the chosen portal faces the origin sees, and sees through.

Visibility-aware portal sampling (the paper's concave-region limitation, Section 4): a portal
face may be hidden from the origin, and a face that is seen may still lead straight into the
jamb of a doorway or the floor just beyond it. :func:`visible_faces` keeps whole faces by their
centres; :func:`through_squares` splits each face into ``k x k`` sub-squares and keeps those
whose centre ray from the origin is unobstructed up to the face *and on past it* for a given
length, so the rays sampled on them clear the passage and not only its near side.
"""

from __future__ import annotations

import numpy as np

from .outcomes import voxel_visible

_OTHERS = np.array([[1, 2], [0, 2], [0, 1]])


def visible_faces(result, o, centres, scene=None) -> np.ndarray:
    """Bool (k,): the segment from ``o`` to each face centre is unobstructed, against ``scene``
    triangles (a :class:`core.RayScene`) when given, else through the empty voxels of the grid."""
    if scene is not None:
        v = centres - o
        dist = np.linalg.norm(v, axis=1)
        return ~scene.occluded(np.broadcast_to(o, v.shape), v, tmax=dist * (1 - 1e-6))
    return voxel_visible(result.grid, o, centres)


def subsquares(centres, axis, side, k):
    """The ``k x k`` sub-squares of square faces: centres (m k^2, 3), axis (m k^2,), side
    (m k^2,) and the index of the face each came from (m k^2,).

    Examples
    --------
    >>> c, a, s, f = subsquares(np.zeros((1, 3)), np.array([2]), np.array([1.0]), 2)
    >>> c.tolist()
    [[-0.25, -0.25, 0.0], [-0.25, 0.25, 0.0], [0.25, -0.25, 0.0], [0.25, 0.25, 0.0]]
    >>> s.tolist(), f.tolist()
    ([0.5, 0.5, 0.5, 0.5], [0, 0, 0, 0])
    """
    centres = np.asarray(centres, np.float64)
    m, k = len(centres), int(k)
    offs = (np.arange(k) + 0.5) / k - 0.5
    du, dv = (a.reshape(-1) for a in np.meshgrid(offs, offs, indexing="ij"))
    parent = np.repeat(np.arange(m), k * k)
    out = centres[parent].copy()
    others = _OTHERS[axis[parent]]
    rows = np.arange(len(parent))
    out[rows, others[:, 0]] += np.tile(du, m) * side[parent]
    out[rows, others[:, 1]] += np.tile(dv, m) * side[parent]
    return out, axis[parent], side[parent] / k, parent


def seen_through(result, o, points, beyond, scene=None) -> np.ndarray:
    """Bool (k,): the ray from ``o`` through each point is unobstructed up to the point and for
    ``beyond`` (world length, per point or one) past it; against ``scene`` when given, else
    through the empty voxels of the grid (conservative)."""
    v = np.asarray(points, np.float64) - o
    dist = np.linalg.norm(v, axis=1)
    d = v / np.maximum(dist, 1e-300)[:, None]
    far = dist + np.broadcast_to(np.asarray(beyond, np.float64), dist.shape)
    if scene is not None:
        return ~scene.occluded(np.broadcast_to(o, v.shape), d, tmax=far)
    return voxel_visible(result.grid, o, o + d * far[:, None])


def through_squares(result, o, faces, scene=None, k=4, beyond=2.0):
    """The sub-squares of the chosen portal faces that the origin sees through.

    Parameters
    ----------
    result : :class:`core.AnalysisResult`.
    o : (3,) world origin.
    faces : (centres (m, 3), axis (m,), area (m,), owner (m,)), world, as the sampler builds them.
    scene : :class:`core.RayScene` or None (then the test walks the empty voxels).
    k : int, sub-squares per side of a face on the edge of what is seen (the others are kept
        or dropped whole by their centre ray).
    beyond : float, how far past the face the centre ray must stay clear, in diameters of the
        owner portal's passage (``2 * passage_radius`` voxels, at least 2 voxels).

    Returns
    -------
    (centres, axis, area, owner) of the kept sub-squares, in the same form as ``faces``; empty
    arrays where none is kept.
    """
    centres, axis, area, owner = faces
    vs = result.voxel_size
    parts = []
    for i in np.unique(owner):
        m = owner == i
        radius = result.portals[int(i)].passage_radius
        length = beyond * vs * max(2 * radius, 2)
        c, a, side = _refined(result, o, centres[m], axis[m], np.sqrt(area[m]), int(k), length, scene)
        parts.append((c, a, side * side, np.full(len(c), i)))
    return tuple(np.concatenate(col) for col in zip(*parts))


def _refined(result, o, centres, axis, side, k, length, scene):
    """Faces whose centre ray clears them and every in-plane neighbour agrees, kept whole; the
    faces on the edge of what is seen (or of the portal) split into ``k x k`` squares, each kept
    by its own centre ray. Returns centres, axis, side of what is kept."""
    clear = seen_through(result, o, centres, length, scene)
    if k == 1:
        return centres[clear], axis[clear], side[clear]
    edge = _edge_faces(result.grid.origin, centres, axis, side, clear)
    whole = clear & ~edge
    sub, sub_axis, sub_side, _ = subsquares(centres[edge], axis[edge], side[edge], k)
    keep = seen_through(result, o, sub, length, scene)
    return (np.concatenate([centres[whole], sub[keep]]), np.concatenate([axis[whole], sub_axis[keep]]),
            np.concatenate([side[whole], sub_side[keep]]))


def _edge_faces(g0, centres, axis, side, flag):
    """Bool (m,): faces with an in-plane neighbour of another ``flag``, or none in the set."""
    cell = np.rint((centres - g0) / side[:, None] - 0.5).astype(np.int64)
    rows = np.arange(len(centres))
    cell[rows, axis] = np.rint((centres[rows, axis] - g0[axis]) / side).astype(np.int64)
    lo = cell.min() - 1
    span = cell.max() - lo + 2

    def key(c):
        return ((axis * span + c[:, 0] - lo) * span + c[:, 1] - lo) * span + c[:, 2] - lo
    own = key(cell)
    order = np.argsort(own)
    edge = np.zeros(len(centres), bool)
    for c in range(2):
        for step in (-1, 1):
            nb = cell.copy()
            nb[rows, _OTHERS[axis, c]] += step
            want = key(nb)
            at = order[np.clip(np.searchsorted(own[order], want), 0, len(own) - 1)]
            found = own[at] == want
            edge |= ~found | (flag[at] != flag)
    return edge
