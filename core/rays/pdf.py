"""The solid-angle pdf of portal rays: a uniform point on axis-aligned squares, seen from a point.

The squares are voxel faces, or the ``k x k`` sub-squares of voxel faces: every square of one
side length ``s`` lies on the lattice of that spacing anchored at the grid's origin, in a plane
``x[axis] = origin[axis] + m s``. So the squares a ray crosses are found per plane, by the
lattice cell the ray meets it in, instead of testing every ray against every square.
"""

from __future__ import annotations

import numpy as np

_OTHERS = np.array([[1, 2], [0, 2], [0, 1]])

# Ray-plane pairs handled at once.
_PAIRS_PER_BLOCK = 1 << 20


def square_pdf(o, d, lattice_origin, centres, axis, side, prob) -> np.ndarray:
    """Solid-angle density of directions ``d`` from ``o`` when a square is chosen with
    probability ``prob`` and a point uniformly on it.

    Parameters
    ----------
    o : (3,) world origin of the rays.
    d : (n, 3) unit directions.
    lattice_origin : (3,) world point the squares' lattice is anchored at (the grid's origin).
    centres : (k, 3) world centres of the squares; axis : (k,) the axis each is normal to;
    side : (k,) side lengths, each a voxel size divided by a whole number.
    prob : (k,) probability of each square (summing to 1 over the sampled ones).

    Returns
    -------
    (n,) float64: the sum over every square the ray crosses (at t > 0) of
    ``prob / side**2 * t**2 / |cos|``; 0 for a direction that crosses none.

    Notes
    -----
    A point y uniform on square f has area density ``prob_f / A_f``; seen from ``o`` an area
    element dA at distance t subtends ``dA |cos| / t**2``. A ray can cross several squares of
    a folded portal, so the densities of all crossings add up.
    """
    o = np.asarray(o, np.float64)
    d = np.asarray(d, np.float64).reshape(-1, 3)
    out = np.zeros(len(d))
    for s in np.unique(side):
        m = side == s
        out += _lattice_pdf(o, d, np.asarray(lattice_origin, np.float64), centres[m], axis[m], float(s), prob[m])
    return out


def _lattice_pdf(o, d, g0, centres, axis, s, prob):
    """:func:`square_pdf` for squares of one side ``s``, all on the lattice of spacing ``s``."""
    cell = np.rint((centres - g0) / s - 0.5).astype(np.int64)           # lattice cell of each centre
    rows = np.arange(len(centres))
    plane = np.rint((centres[rows, axis] - g0[axis]) / s).astype(np.int64)
    u, v = cell[rows, _OTHERS[axis, 0]], cell[rows, _OTHERS[axis, 1]]
    lo = min(plane.min(), u.min(), v.min())
    span = max(plane.max(), u.max(), v.max()) - lo + 1
    key = ((axis * span + plane - lo) * span + u - lo) * span + v - lo
    order = np.argsort(key)
    key, dens = key[order], (prob / (s * s))[order]
    planes = np.unique(np.column_stack([axis, plane]), axis=0)            # (P, 2)
    out = np.zeros(len(d))
    block = max(1, _PAIRS_PER_BLOCK // len(planes))
    pa, pm = planes[:, 0], planes[:, 1]
    for b in range(0, len(d), block):
        dd = d[b:b + block]
        da = dd[:, pa]                                                    # (n, P)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (g0[pa] + pm * s - o[pa])[None, :] / da
        ok = np.isfinite(t) & (t > 0)
        t = np.where(ok, t, 0.0)
        cu = np.floor((o[_OTHERS[pa, 0]][None] + t * dd[:, _OTHERS[pa, 0]] - g0[_OTHERS[pa, 0]][None]) / s)
        cv = np.floor((o[_OTHERS[pa, 1]][None] + t * dd[:, _OTHERS[pa, 1]] - g0[_OTHERS[pa, 1]][None]) / s)
        cu, cv = cu.astype(np.int64) - lo, cv.astype(np.int64) - lo
        ok &= (cu >= 0) & (cu < span) & (cv >= 0) & (cv < span)
        want = ((pa * span + pm - lo)[None, :] * span + cu) * span + cv
        at = np.clip(np.searchsorted(key, want), 0, len(key) - 1)
        ok &= key[at] == want
        with np.errstate(divide="ignore", invalid="ignore"):
            contrib = np.where(ok, dens[at] * t * t / np.abs(da), 0.0)
        out[b:b + block] = contrib.sum(axis=1)
    return out
