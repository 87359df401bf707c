"""A generated family of interiors whose openings are not all on the world's axes.

Rooms lit only by the sky, each with its exact openings to the world, for the light portals:

- :func:`bay_room` - a room square to the axes but for one wall turned ``angle`` degrees
  about z (a bay), a window in it and one in the south wall; optionally mullions and a glass
  pane in the bay's window and a skylight at the top of a shaft.
- :func:`apse_room` - a room ending in a polygonal apse of four facets, a window in each.
- :func:`pitched_room` - a room under a roof pitched ``pitch`` degrees about a horizontal
  axis, with a roof window in it and a window in the south wall.
- :func:`storeys_room` - rooms stacked in ``storeys`` storeys, joined by a stairwell through
  each floor, the bay of :func:`bay_room` on every storey, windows on each storey.
- :func:`row_room` - a long room square to the axes with a row of small windows in one wall
  and, if asked, one large window in the opposite wall.

Every scene is built of closed convex prisms (they may overlap, as a mullion's two bars do).
Its ``openings`` are the exact rectangles on the inner face of their walls: (centre, unit
normal into the room, half-extent vectors u, v), world metres, Z up. The glass panes are a
separate part, left out of ``solid`` as the add-on leaves out see-through objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Interior:
    """One generated room: named parts (v (n, 3), t (m, 3)) and its openings to the sky."""

    name: str
    parts: dict = field(repr=False)
    openings: dict = field(repr=False)

    def mesh(self, names=None):
        """(vertices, triangles) of the parts ``names`` (default: all but the glass)."""
        names = [n for n in self.parts if n != "glass"] if names is None else names
        vs, ts, base = [], [], 0
        for n in names:
            for v, t in self.parts[n]:
                vs.append(v)
                ts.append(t + base)
                base += len(v)
        return np.concatenate(vs), np.concatenate(ts).astype(np.int32)

    @property
    def solid(self):
        """(vertices, triangles) of everything that stops light: all but the glass."""
        return self.mesh()


def prism(plan, z0, z1, axes=(0, 1, 2)):
    """Vertices and outward triangles of a convex polygon ``plan`` (k, 2) extruded over [z0, z1].

    ``axes``: the world axes of the plan's two coordinates and of the extrusion.
    """
    p = np.asarray(plan, float)
    area = np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
    if area < 0:
        p = p[::-1]
    k = len(p)
    local = np.concatenate([np.c_[p, np.full(k, z0)], np.c_[p, np.full(k, z1)]])
    tris = [[0, j + 1, j] for j in range(1, k - 1)] + [[k, k + j, k + j + 1] for j in range(1, k - 1)]
    for j in range(k):
        a, b = j, (j + 1) % k
        tris += [[a, b, k + b], [a, k + b, k + a]]
    tris = np.array(tris, np.int32)
    v = np.zeros_like(local)
    v[:, list(axes)] = local
    if np.linalg.det(np.eye(3)[:, list(axes)]) < 0:
        tris = tris[:, [0, 2, 1]]
    return v, tris


def _offset(corners, t):
    """The convex plan ``corners`` (CCW) grown outward by ``t``: the outer corners."""
    p = np.asarray(corners, float)
    k = len(p)
    e = np.roll(p, -1, 0) - p
    e /= np.linalg.norm(e, axis=1)[:, None]
    n = np.c_[e[:, 1], -e[:, 0]]
    out = []
    for j in range(k):
        i = j - 1  # the edges i (ending at corner j) and j (starting there), each moved out by t
        a, d1, b, d2 = p[i] + t * n[i], e[i], p[j] + t * n[j], e[j]
        det = d1[0] * -d2[1] + d2[0] * d1[1]
        if abs(det) < 1e-12:
            out.append(p[j] + t * n[j])
            continue
        s = ((b - a)[0] * -d2[1] + d2[0] * (b - a)[1]) / det
        out.append(a + s * d1)
    return np.array(out), e, n


def _clip(poly, axis, value, keep_below):
    """Sutherland-Hodgman: the part of convex ``poly`` with coordinate ``axis`` below (or above) ``value``."""
    out = []
    inside = (lambda q: q[axis] <= value) if keep_below else (lambda q: q[axis] >= value)
    for a, b in zip(poly, np.roll(poly, -1, 0)):
        if inside(a):
            out.append(a)
        if inside(a) != inside(b):
            out.append(a + (value - a[axis]) / (b[axis] - a[axis]) * (b - a))
    return np.array(out)


def _slab_with_hole(outer, z0, z1, hole):
    """A horizontal slab over the convex plan ``outer`` with the rectangular hole (x0, x1, y0, y1)."""
    if hole is None:
        return [prism(outer, z0, z1)]
    x0, x1, y0, y1 = hole
    mid = _clip(_clip(outer, 0, x0, False), 0, x1, True)
    pieces = [_clip(outer, 0, x0, True), _clip(outer, 0, x1, False), _clip(mid, 1, y0, True), _clip(mid, 1, y1, False)]
    return [prism(q, z0, z1) for q in pieces if len(q) >= 3]


@dataclass
class _Window:
    name: str
    s0: float
    s1: float
    z0: float
    z1: float
    mullions: bool = False
    glass: bool = False


def _walls(corners, t, height, windows, parts, openings):
    """The walls of the convex plan ``corners`` over [0, height], holes per edge, into ``parts``."""
    p = np.asarray(corners, float)
    outer, e, n = _offset(p, t)
    k = len(p)
    for j in range(k):
        a, b, ao, bo = p[j], p[(j + 1) % k], outer[j], outer[(j + 1) % k]
        length = float(np.linalg.norm(b - a))

        def inner(s, j=j):
            return p[j] + s * e[j]

        def out(s, j=j):
            return p[j] + s * e[j] + t * n[j]
        holes = sorted(windows.get(j, []), key=lambda w: w.s0)
        starts = [0.0] + [w.s1 for w in holes]
        ends = [w.s0 for w in holes] + [length]
        for s0, s1 in zip(starts, ends):
            q = [inner(s0) if s0 else a, inner(s1) if s1 < length else b,
                 out(s1) if s1 < length else bo, out(s0) if s0 else ao]
            parts["walls"].append(prism(q, 0.0, height))
        for w in holes:
            q = [inner(w.s0), inner(w.s1), out(w.s1), out(w.s0)]
            parts["walls"] += [prism(q, 0.0, w.z0), prism(q, w.z1, height)]
            half_s, half_z = (w.s1 - w.s0) / 2, (w.z1 - w.z0) / 2
            c = inner((w.s0 + w.s1) / 2)
            openings[w.name] = (np.array([c[0], c[1], (w.z0 + w.z1) / 2]), np.r_[-n[j], 0.0],
                                np.r_[half_s * e[j], 0.0], np.array([0.0, 0.0, half_z]))
            _features(w, inner, e[j], n[j], t, parts)


def _features(w, inner, e, n, t, parts, bar=0.06, pane=0.02):
    """A cross of mullions in the middle of the wall, and a glass pane outside them."""
    def band(s0, s1, d0, d1):
        return [inner(s0) + d0 * n, inner(s1) + d0 * n, inner(s1) + d1 * n, inner(s0) + d1 * n]
    sm, zm = (w.s0 + w.s1) / 2, (w.z0 + w.z1) / 2
    if w.mullions:
        d0, d1 = t / 2 - bar / 2, t / 2 + bar / 2
        parts["mullions"] += [prism(band(sm - bar / 2, sm + bar / 2, d0, d1), w.z0, w.z1),
                              prism(band(w.s0, w.s1, d0, d1), zm - bar / 2, zm + bar / 2)]
    if w.glass:
        d0 = t / 2 + bar / 2 + 0.01
        parts["glass"].append(prism(band(w.s0, w.s1, d0, d0 + pane), w.z0, w.z1))


def _room(name, corners, windows, *, height, wall, skylight=None, shaft=0.4):
    """Floor, walls, ceiling (with ``skylight`` (x0, x1, y0, y1) and its shaft) of a convex plan."""
    parts, openings = {"walls": [], "mullions": [], "glass": []}, {}
    outer, _, _ = _offset(corners, wall)
    parts["walls"].append(prism(outer, -wall, 0.0))
    _walls(corners, wall, height, windows, parts, openings)
    parts["walls"] += _slab_with_hole(outer, height, height + wall, skylight)
    if skylight is not None:
        x0, x1, y0, y1 = skylight
        top, t = height + wall + shaft, wall
        parts["walls"] += [prism(q, height + wall, top) for q in (
            [(x0 - t, y0 - t), (x1 + t, y0 - t), (x1 + t, y0), (x0 - t, y0)],
            [(x0 - t, y1), (x1 + t, y1), (x1 + t, y1 + t), (x0 - t, y1 + t)],
            [(x0 - t, y0), (x0, y0), (x0, y1), (x0 - t, y1)],
            [(x1, y0), (x1 + t, y0), (x1 + t, y1), (x1, y1)])]
        openings["skylight"] = (np.array([(x0 + x1) / 2, (y0 + y1) / 2, height]), np.array([0.0, 0.0, -1.0]),
                                np.array([(x1 - x0) / 2, 0, 0]), np.array([0, (y1 - y0) / 2, 0]))
    return Interior(name, {k: v for k, v in parts.items() if v}, openings)


def bay_room(angle=20.0, *, room=(4.0, 4.0, 2.8, 0.2), bay=2.0, window=1.2, mullions=False, glass=False,
             skylight=False, bay_window=True) -> Interior:
    """A room with one wall, ``bay`` metres long at its south-east corner, turned ``angle`` degrees.

    ``room`` is ``(length, depth, height, wall)`` in metres. Windows ``window`` metres square: one
    in the south wall, one in the middle of the bay wall (with ``mullions`` and a ``glass`` pane if
    asked); with ``skylight`` a 1 x 1 m skylight at the top of a 0.4 m shaft in the flat ceiling.
    ``bay_window=False``: the bay wall is left whole.
    """
    length, depth, height, wall = room
    a = math.radians(angle)
    corners = [(0, 0), (length, 0), (length + bay * math.sin(a), bay * math.cos(a)),
               (length + bay * math.sin(a), depth), (0, depth)]
    za, zb = 1.0, 1.0 + window
    s0 = (bay - window) / 2
    windows = {0: [_Window("south", (length - window) / 2, (length + window) / 2, za, zb)],
               1: [_Window("bay", s0, s0 + window, za, zb, mullions, glass)] if bay_window else []}
    sky = (1.0, 2.0, 2.0, 3.0) if skylight else None
    return _room(f"bay_{angle:g}", corners, windows, height=height, wall=wall, skylight=sky)


def apse_room(*, length=4.0, depth=4.0, height=2.8, wall=0.2, window=0.9) -> Interior:
    """A room whose east end is a half polygon of four facets (normals 22.5 and 67.5 degrees off
    the axes), a ``window`` wide window in each facet and one in the south wall."""
    r = depth / 2
    arc = [(length + r * math.cos(math.radians(d)), r + r * math.sin(math.radians(d))) for d in (-90, -45, 0, 45, 90)]
    corners = [(0, 0)] + arc + [(0, depth)]
    facet = 2 * r * math.sin(math.radians(22.5))
    s0 = (facet - window) / 2
    windows = {0: [_Window("south", 1.0, 2.0, 1.0, 2.2)]}
    for j in range(1, 5):
        windows[j] = [_Window(f"apse_{j}", s0, s0 + window, 1.0, 2.2)]
    return _room("apse", corners, windows, height=height, wall=wall)


def pitched_room(pitch=30.0, *, length=4.0, depth=4.0, eaves=2.4, wall=0.2, roof_window=(1.5, 2.7, 1.2, 2.4),
                 south=(1.5, 2.7, 0.9, 2.1)) -> Interior:
    """A room under a roof pitched ``pitch`` degrees, rising from the south wall (``eaves`` high)
    to the north one, with a roof window (x0, x1 across, b0, b1 up the slope from the south wall's
    inner face, metres) and a window (x0, x1, z0, z1) in the south wall."""
    t, k = wall, math.tan(math.radians(pitch))
    c, s = math.cos(math.radians(pitch)), math.sin(math.radians(pitch))
    delta = 0.25 * t * (1 / c - k)         # how far the walls reach into the roof's slab
    zu = (lambda y: eaves + y * k)          # the roof's underside over y
    x0, x1, z0, z1 = south
    parts = {"walls": [prism([(-t, -t), (length + t, -t), (length + t, depth + t), (-t, depth + t)], -t, 0.0)]}
    sw = [(-t, x0), (x1, length + t)]
    parts["walls"] += [prism([(a, -t), (b, -t), (b, 0), (a, 0)], 0.0, zu(0) + delta) for a, b in sw]
    parts["walls"] += [prism([(x0, -t), (x1, -t), (x1, 0), (x0, 0)], 0.0, z0),
                       prism([(x0, -t), (x1, -t), (x1, 0), (x0, 0)], z1, zu(0) + delta)]
    parts["walls"].append(prism([(-t, depth), (length + t, depth), (length + t, depth + t), (-t, depth + t)],
                                0.0, zu(depth + t) + delta))
    side = [(0, 0), (depth, 0), (depth, zu(depth) + delta), (0, zu(0) + delta)]
    parts["walls"] += [prism(side, xa, xb, axes=(1, 2, 0)) for xa, xb in ((-t, 0.0), (length, length + t))]
    # the roof: a slab in the frame (across, up the slope, out), its underside through the eaves
    m = 0.05
    origin = np.array([-t, -t - m, zu(-t - m)])
    frame = np.array([[1.0, 0, 0], [0, c, s], [0, -s, c]])   # rows: across, up the slope, out
    ra, rb = roof_window[0] + t, roof_window[1] + t
    b_in = (t + m) / c                       # up the slope from the slab's edge to the south wall's inner face
    ba, bb = roof_window[2] + b_in, roof_window[3] + b_in
    span_a, span_b = length + 2 * t, (depth + 2 * t + 2 * m) / c
    rects = [(0, ra, 0, span_b), (rb, span_a, 0, span_b), (ra, rb, 0, ba), (ra, rb, bb, span_b)]
    roof = []
    for a0, a1, b0, b1 in rects:
        v, tr = prism([(a0, b0), (a1, b0), (a1, b1), (a0, b1)], 0.0, t)
        roof.append((origin + v @ frame, tr))
    parts["walls"] += roof
    centre = origin + frame.T @ np.array([(ra + rb) / 2, (ba + bb) / 2, 0.0])
    openings = {"roof_window": (centre, -frame[2], (rb - ra) / 2 * frame[0], (bb - ba) / 2 * frame[1]),
                "south": (np.array([(x0 + x1) / 2, 0.0, (z0 + z1) / 2]), np.array([0.0, 1, 0]),
                          np.array([(x1 - x0) / 2, 0, 0]), np.array([0, 0, (z1 - z0) / 2]))}
    return Interior(f"pitched_{pitch:g}", parts, openings)


def storeys_room(storeys=2, angle=20.0, *, room=(4.4, 4.0, 2.6, 0.2), bay=2.0, window=1.0,
                 stair=(0.4, 1.4, 2.4, 3.6)) -> Interior:
    """``storeys`` rooms stacked, each ``room[2]`` high with floors ``room[3]`` thick between them,
    joined by a stairwell (x0, x1, y0, y1) through each floor: an opening inside the house, not
    to the sky. Plan and bay as in :func:`bay_room`. Windows ``window`` metres square: one in
    the south wall on each storey, each further east than the one below (two holes never share
    a stretch of wall), one in the bay wall on the top storey and one in the
    north wall on the ground storey."""
    length, depth, height, wall = room
    a = math.radians(angle)
    corners = [(0, 0), (length, 0), (length + bay * math.sin(a), bay * math.cos(a)),
               (length + bay * math.sin(a), depth), (0, depth)]
    top = storeys * height + (storeys - 1) * wall
    windows = {0: [], 1: [], 3: []}
    step = (length - 0.8 - window) / max(1, storeys - 1)
    if storeys > 1 and step < window + 0.1:
        raise ValueError(f"{storeys} storeys' south windows do not fit side by side in {length} m")
    for k in range(storeys):
        z, s = k * (height + wall) + 1.0, 0.4 + k * step
        windows[0].append(_Window(f"south_{k}", s, s + window, z, z + window))
    b0, z = (bay - window) / 2, (storeys - 1) * (height + wall) + 1.0
    windows[1].append(_Window(f"bay_{storeys - 1}", b0, b0 + window, z, z + window))
    windows[3].append(_Window("north_0", 1.2, 1.2 + window, 1.0, 1.0 + window))
    parts, openings = {"walls": [], "mullions": [], "glass": []}, {}
    outer, _, _ = _offset(corners, wall)
    parts["walls"].append(prism(outer, -wall, 0.0))
    _walls(corners, wall, top, windows, parts, openings)
    for k in range(1, storeys):
        z = k * (height + wall) - wall
        parts["walls"] += _slab_with_hole(outer, z, z + wall, stair)
    parts["walls"] += _slab_with_hole(outer, top, top + wall, None)
    return Interior(f"storeys_{storeys}", {k: v for k, v in parts.items() if v}, openings)


def row_room(count=6, *, room=(8.0, 4.0, 2.8, 0.2), window=(0.6, 0.9), sill=1.0, large=None) -> Interior:
    """A ``room`` (length, depth, height, wall) with ``count`` windows of ``window`` (width, height)
    metres spaced evenly along its south wall, all at ``sill``; with ``large`` (width, height) one
    more window centred in the north wall at the same sill."""
    length, depth, height, wall = room
    w, h = window
    gap = (length - count * w) / (count + 1)
    if gap < 0.1:
        raise ValueError(f"{count} windows {w} m wide do not fit side by side in {length} m")
    windows = {0: [_Window(f"row_{k}", gap + k * (w + gap), gap + k * (w + gap) + w, sill, sill + h)
                   for k in range(count)]}
    if large is not None:
        lw, lh = large
        windows[2] = [_Window("large", (length - lw) / 2, (length + lw) / 2, sill, sill + lh)]
    corners = [(0, 0), (length, 0), (length, depth), (0, depth)]
    return _room(f"row_{count}", corners, windows, height=height, wall=wall)
