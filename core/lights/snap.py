"""Snapping an opening's rectangle to the scene's surfaces: rays in the tunnel, at most a voxel.

The voxel fit (:mod:`core.lights.openings`) puts each edge of an opening, and its plane, at the
middle of the wall's boundary voxel: up to half a voxel off, and on a 1 m window half a voxel a
side is 5 % of it, which a light portal pays for (a portal smaller than its window, or set in
front of it, guides less of the world's light). With the scene's triangles the rectangle is
measured instead:

- **Each edge**: rays along the edge's outward direction, from two voxels inside the voxel fit's
  edge, at most three voxels long (the wall's innermost slice of voxels can be ragged, so the
  voxel fit's edge may lie up to a voxel and a half out), on a lattice of lines across the opening (the middle 80 % of
  the other lateral extent) and depths through the wall's tunnel. On each line the nearest hit
  over the depths is the narrowest point of the hole there (a frame, a sill); the edge goes to
  the widest of the lines, so the rectangle covers the hole (one a little larger costs a portal
  nothing, one smaller costs light).
- **The plane**: rays towards the wall beside the opening, from one voxel in front of the voxel
  fit's plane, two voxels long; the median hit is the wall's face.

Where no ray hits within its reach (an edge that is not a surface), the voxel fit stays, so a
snapped edge is never more than two voxels inside the voxel fit's or one outside it, and the
plane never more than one voxel from it.
"""

from __future__ import annotations

import numpy as np

from .openings import lateral

LINES, DEPTHS = 9, 8   # rays per edge: lines across the opening x depths through the tunnel
SPAN = 0.8             # the lines cover this middle share of the opening's other side
INWARD = 2             # an edge may move this many voxels into the opening, one out of it


def _pairs(axis):
    """The two lateral axes of ``axis``, each with the other: [(b, c), (c, b)]."""
    b, c = lateral(axis)
    return [(b, c), (c, b)]


def snap_rectangle(rays, axis, centre, half, tunnel, face, vs):
    """Refine one opening's box; returns ``(centre (3,), half (3,))``, world units.

    Parameters
    ----------
    rays : a :class:`core.rays.triangles.RayScene` of the scene's triangles.
    axis : int, the opening's normal axis.
    centre : (3,) the voxel fit's centre; ``centre[axis]`` is its plane.
    half : (3,) its half extents (0 along ``axis``).
    tunnel : (lo, hi) world coordinates along ``axis`` of the hole through the wall.
    face : +1 or -1, the side (along ``axis``) the wall's face at the plane looks to; 0 for
        no face (an opening between rooms, whose plane is the middle of its wall).
    vs : voxel edge, world units.
    """
    centre, half = np.array(centre, float), np.array(half, float)
    out_c, out_h = centre.copy(), half.copy()
    depths = np.linspace(tunnel[0], tunnel[1], DEPTHS) if tunnel[1] > tunnel[0] else np.array([tunnel[0]])
    for b, c in _pairs(axis):
        across = centre[c] + half[c] * SPAN * np.linspace(-1, 1, LINES)
        lo, hi = centre[b] - half[b], centre[b] + half[b]
        for sign in (-1, 1):
            edge = hi if sign > 0 else lo
            found = _edge(rays, axis, b, c, edge, sign, across, depths, vs)
            if found is not None:
                lo, hi = (lo, found) if sign > 0 else (found, hi)
        if hi - lo > vs:  # never a rectangle narrower than a voxel from a stray hit
            out_c[b], out_h[b] = (lo + hi) / 2, (hi - lo) / 2
    if face:
        plane = _plane(rays, axis, centre, half, face, vs)
        if plane is not None:
            out_c[axis] = plane
    return out_c, out_h


def _edge(rays, axis, b, c, edge, sign, across, depths, vs):
    """The edge along ``b`` on side ``sign``: widest line of the narrowest depth, or None."""
    aa, dd = np.meshgrid(across, depths, indexing="ij")
    o = np.zeros((aa.size, 3))
    o[:, c], o[:, axis], o[:, b] = aa.ravel(), dd.ravel(), edge - sign * INWARD * vs
    d = np.zeros_like(o)
    d[:, b] = sign
    dist = rays.first_hit(o, d, tmax=(INWARD + 1) * vs).distance.reshape(aa.shape)
    near = dist.min(axis=1)                      # each line: its narrowest depth
    near = near[np.isfinite(near)]
    if not near.size:
        return None
    return float(edge - sign * INWARD * vs + sign * near.max())


def _plane(rays, axis, centre, half, face, vs):
    """The wall's face beside the opening (median hit), or None."""
    pts = []
    for b, c in _pairs(axis):
        along = centre[c] + half[c] * SPAN * np.linspace(-1, 1, LINES)
        for sign in (-1, 1):
            for step in (1.0, 2.0):
                p = np.zeros((LINES, 3))
                p[:, c], p[:, b] = along, centre[b] + sign * (half[b] + step * vs)
                pts.append(p)
    o = np.concatenate(pts)
    o[:, axis] = centre[axis] + face * vs
    d = np.zeros_like(o)
    d[:, axis] = -face
    dist = rays.first_hit(o, d, tmax=2 * vs).distance
    dist = dist[np.isfinite(dist)]
    if dist.size < len(o) // 4:  # too few rays meet a wall there to call it its face
        return None
    return float(centre[axis] + face * vs - face * np.median(dist))
