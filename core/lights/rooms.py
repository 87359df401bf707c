"""Only the rooms that matter: the openings of the rooms a camera stands in, or some objects occupy.

A portal guides the world's light into the room it opens on; in a house of many rooms the
portals of the rooms the camera does not look into cost Cycles samples (every portal is weighed
at every light sample) and give the image little. The region graph says which room an opening
belongs to:

1. The **rooms** are the interior regions of the analysis joined by its portals, except the
   portals that an interior opening (a door, :attr:`LightPortals.interior`) holds and those to
   the world: one room is the empty space between doors.
2. An opening belongs to the room just inside it (a voxel or two along its inward normal).
3. The rooms **seen** are those holding the given points (the camera) or the empty voxels inside
   the given boxes (a collection's objects), and with ``reach`` the rooms up to that many doors
   beyond them.

:func:`openings_of_rooms` keeps the openings of the rooms seen and names the others.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cc3d
import numpy as np

from .frame import turn
from .portals import LightPortals

SEARCH = 3  # voxels around a point (a camera in a wall's voxel, an object's surface) to find its room


@dataclass(frozen=True)
class Rooms:
    """The openings of the rooms seen (:func:`openings_of_rooms`).

    Attributes
    ----------
    kept : :class:`LightPortals`, the openings to the world of the rooms seen (and those whose
        room could not be told), ``interior`` unchanged.
    skipped : tuple of :class:`LightPortal`, the openings to the world of the other rooms.
    seen : tuple of int, the rooms seen (labels of :func:`room_grid`).
    """

    kept: LightPortals
    skipped: tuple
    seen: tuple


def room_grid(analysis, portals: LightPortals) -> np.ndarray:
    """Per voxel of ``analysis``, its room (1, 2, ...; 0 for the scene, the world and the doors).

    The interior is the empty space of the regions that are not the world's
    (``portals.exterior_labels``); each of ``portals.interior`` (the doors) is closed by a slab two
    voxels thick over its rectangle, one voxel wider each side; a room is a 6-connected component
    of what is left. The regions' own portals cannot be the cut: the portals that an interior opening
    groups also join regions of one room around it (a door ajar, the leaf's gaps)."""
    labels, grid = analysis.labels, analysis.grid
    n = int(labels.max())
    world = np.zeros(n + 1, bool)
    world[[int(x) for x in portals.exterior_labels if 0 < int(x) <= n]] = True
    world[0] = True
    inside = ~world[labels]
    vs = grid.voxel_size
    centres = [grid.origin[k] + vs * (np.arange(m) + 0.5) for k, m in enumerate(labels.shape)]
    for door in portals.interior:
        c, half = _frame_points([door.centre], portals.frame)[0], np.abs(_frame_points([door.u], portals.frame)[0])
        half = half + np.abs(_frame_points([door.v], portals.frame)[0])
        half[door.axis] = 0.0
        near = [np.flatnonzero(np.abs(centres[k] - c[k]) <= half[k] + vs * (1.0 if k != door.axis else 1.01))
                for k in range(3)]
        if all(len(x) for x in near):
            inside[np.ix_(*near)] = False
    room = cc3d.connected_components(inside, connectivity=6)
    return np.asarray(room, dtype=np.int64)


def _frame_points(points, angle):
    """World points into the frame measured in (turned ``angle`` about z)."""
    p = np.asarray(points, float).reshape(-1, 3)
    return p @ turn(angle) if angle else p   # rows: turn(angle)^T x


def _room_at(room, grid, point, search=SEARCH):
    """The room of the nearest voxel within ``search`` voxels of ``point`` (frame units) that has
    one, or 0."""
    at = np.floor((np.asarray(point) - grid.origin) / grid.voxel_size).astype(int)
    lo = np.maximum(at - search, 0)
    hi = np.minimum(at + search + 1, room.shape)
    if np.any(hi <= lo):
        return 0
    block = room[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
    where = np.argwhere(block > 0)
    if not len(where):
        return 0
    d = np.linalg.norm(where + lo - at, axis=1)
    return int(block[tuple(where[int(np.argmin(d))])])


def _rooms_in_box(room, grid, box, angle):
    """The rooms of the empty voxels inside the world box ``(lo, hi)`` (its frame box)."""
    lo, hi = (np.asarray(b, float) for b in box)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    c = _frame_points(corners, angle)
    a = np.maximum(np.floor((c.min(0) - grid.origin) / grid.voxel_size).astype(int), 0)
    b = np.minimum(np.floor((c.max(0) - grid.origin) / grid.voxel_size).astype(int) + 1, room.shape)
    found = set() if np.any(b <= a) else set(np.unique(room[a[0]:b[0], a[1]:b[1], a[2]:b[2]]).tolist()) - {0}
    if not found:  # a box thinner than a voxel, in a wall: the room around its centre
        found = {_room_at(room, grid, c.mean(0))} - {0}
    return found


def _probe(room, grid, rect, angle, steps):
    """The first room met from ``rect``'s centre along its normal at ``steps`` (in voxels), or 0."""
    pts = [rect.centre + rect.normal * k * grid.voxel_size for k in steps]
    return next((x for x in (_room_at(room, grid, p, search=1) for p in _frame_points(pts, angle)) if x), 0)


def _beyond(seen, room, grid, portals, reach):
    """``seen`` and the rooms up to ``reach`` doors (``portals.interior``) beyond."""
    edges = []
    for door in portals.interior:
        ends = {_probe(room, grid, door, portals.frame, k * np.arange(1.5, 6.5)) for k in (1, -1)} - {0}
        if len(ends) > 1:
            edges.append(ends)
    seen = set(seen)
    for _ in range(reach):
        more = set().union(seen, *(e for e in edges if e & seen))
        if more == seen:
            break
        seen = more
    return seen


def openings_of_rooms(portals: LightPortals, *, points=(), boxes=(), reach=0, analysis=None) -> Rooms:
    """The openings to the world of the rooms that ``points`` stand in or ``boxes`` hold.

    Parameters
    ----------
    portals : :class:`LightPortals` of :func:`core.extract_light_portals` (or
        :func:`core.light_portals`), world units; its ``interior`` openings are the doors.
    points : (k, 3) world points (the camera); each picks the room of the nearest empty voxel
        within :data:`SEARCH` voxels.
    boxes : ``(lo, hi)`` world boxes (a collection's objects' bounds); each picks the rooms of the
        empty voxels inside it.
    reach : int >= 0, also the rooms up to this many doors beyond those.
    analysis : the :class:`core.AnalysisResult` the openings were measured on (unmerged regions),
        in the frame ``portals.frame``; default ``portals.analysis``.

    Returns
    -------
    Rooms
        ``kept``: the openings of the rooms seen, and any whose room could not be told;
        ``skipped``: the others. Raises ValueError when no point or box lies in a room.

    Examples
    --------
    >>> from core.scenes import daylit as sd
    >>> import core
    >>> s = sd.ajar_door_to_sky()     # the window is in the back room, the camera in the main one
    >>> lp = core.extract_light_portals(s.vertices, s.triangles, core.Settings(resolution=96))
    >>> r = openings_of_rooms(lp, points=[s.camera])
    >>> len(r.kept.exterior), len(r.skipped)
    (0, 1)
    >>> len(openings_of_rooms(lp, points=[s.camera], reach=1).kept.exterior)
    1
    """
    res = portals.analysis if analysis is None else analysis
    if res is None:
        raise ValueError("openings_of_rooms needs the analysis the openings were measured on "
                         "(core.extract_light_portals keeps it in .analysis)")
    if int(reach) < 0:
        raise ValueError(f"reach must be a number of doors >= 0; got {reach}")
    room, grid, a = room_grid(res, portals), res.grid, portals.frame
    seen = {_room_at(room, grid, p) for p in _frame_points(points, a)} - {0}
    for box in boxes:
        seen |= _rooms_in_box(room, grid, box, a)
    if not seen:
        raise ValueError("None of the points or objects given is inside a room of the scene (outside it, "
                         "or in a closed pocket): no room to keep the openings of")
    seen = _beyond(seen, room, grid, portals, int(reach))
    kept, skipped = [], []
    for r in portals.exterior:
        owner = _probe(room, grid, r, a, np.arange(0.5, 3.5))
        (kept if owner == 0 or owner in seen else skipped).append(r)
    return Rooms(replace(portals, exterior=tuple(kept)), tuple(skipped), tuple(sorted(seen)))
