"""Fewer light portals: the openings of one wall under one rectangle.

Every portal costs Cycles a little at each light sample (the pdf of every portal is evaluated),
so several small portals on one wall may cost more than one over them all, which also guides the
light through the wall between them (wasted samples). :func:`merged_by_wall` makes the one
rectangle; ``docs/light_portals.md`` has the measurement that says when it pays.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .portals import LightPortal, LightPortals

PLANE = 0.05            # rectangles this close (world units) along their normal are on one wall
FACING = np.radians(1.0)  # ... and facing the same way within this


def _same_wall(a, b, plane, facing):
    return float(a.normal @ b.normal) >= np.cos(facing) and abs(float((a.centre - b.centre) @ a.normal)) <= plane


def _over(group):
    """The rectangle over every rectangle of ``group`` (one wall), in the first one's axes."""
    k = group[0]
    eu, ev = k.u / np.linalg.norm(k.u), k.v / np.linalg.norm(k.v)
    corners = np.array([r.centre + su * r.u + sv * r.v - k.centre
                        for r in group for su in (-1, 1) for sv in (-1, 1)])
    a, b = corners @ eu, corners @ ev
    centre = k.centre + eu * (a.max() + a.min()) / 2 + ev * (b.max() + b.min()) / 2
    u, v = eu * float(np.ptp(a)) / 2, ev * float(np.ptp(b)) / 2
    held = tuple(sorted({p for r in group for p in r.portals}))
    return LightPortal(centre, k.normal, u, v, float(np.ptp(a) * np.ptp(b)), k.axis, held, k.regions)


def merged_by_wall(portals: LightPortals, *, plane=PLANE, facing=FACING) -> LightPortals:
    """``portals`` with the openings to the world of each wall merged into one rectangle over them.

    Parameters
    ----------
    portals : :class:`LightPortals` (``core.extract_light_portals``).
    plane : rectangles within this distance (world units) along their normal are on one wall.
    facing : ... and with normals within this angle (radians).

    Returns
    -------
    LightPortals, its ``exterior`` one rectangle per wall (largest first); ``interior`` unchanged.

    Examples
    --------
    >>> import numpy as np
    >>> def window(x):
    ...     return LightPortal(np.array([x, 0.0, 1.5]), np.array([0.0, 1, 0]), np.array([0.5, 0, 0]),
    ...                        np.array([0, 0, 0.5]), 1.0, 1, (), (0, 0))
    >>> lp = merged_by_wall(LightPortals((window(1.0), window(3.0))))
    >>> [(r.centre.tolist(), r.size) for r in lp.exterior]
    [([2.0, 0.0, 1.5], (3.0, 1.0))]
    """
    if plane < 0 or not 0 <= facing < np.pi / 2:
        raise ValueError(f"plane must be a distance >= 0 and facing an angle in [0, pi/2); got {plane}, {facing}")
    groups = []
    for r in portals.exterior:
        g = next((g for g in groups if _same_wall(g[0], r, plane, facing)), None)
        if g is None:
            groups.append([r])
        else:
            g.append(r)
    out = [g[0] if len(g) == 1 else _over(g) for g in groups]
    return replace(portals, exterior=tuple(sorted(out, key=lambda r: -r.area)))
