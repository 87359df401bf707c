"""Measuring openings in a voxel grid: the narrowest cross-section of a hole and its tunnel.

The machinery behind :func:`core.light_portals.light_portals` (see its module docstring):
slices of the empty space, their 4-connected sections, the walk through a wall's hole until the
section widens, and the rectangle fitted to the hole. Voxel indices in, world units out.
"""

from __future__ import annotations

from dataclasses import dataclass

import cc3d
import numpy as np

WIDENS = 2.0  # a section this many times the opening's area is a room (or the world), not the hole
RING, WALLED = 2, 0.8  # an opening is in a wall: this share of the RING voxels around it are wall
AROUND = 4  # ... and its two sides do not meet within this many voxels around it


class _Slices:
    """4-connected components of the empty pixels of grid slices, computed when first asked."""

    def __init__(self, empty, lab=None):
        self.empty, self.lab = empty, lab
        self._cache, self._regions = {}, {}

    def get(self, axis, s):
        """(labels 2-D, area per label, touches the grid's border per label) of slice ``s`` across ``axis``."""
        key = (axis, s)
        if key not in self._cache:
            sl = np.ascontiguousarray(np.take(self.empty, s, axis=axis))
            lab = cc3d.connected_components(sl, connectivity=4).astype(np.int32)
            area = np.bincount(lab.ravel())
            edge = np.zeros(len(area), bool)
            edge[np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]])] = True
            if s in (0, self.empty.shape[axis] - 1):
                edge[:] = True  # the grid's first or last slice: all of it is on the grid's border
            edge[0] = False
            self._cache[key] = (lab, area, edge)
        return self._cache[key]

    def mask(self, axis, s, ids):
        """Bool 2-D: the pixels of slice ``s`` in its components ``ids``."""
        lab = self.get(axis, s)[0]
        ids = np.atleast_1d(ids)
        return lab == ids[0] if len(ids) == 1 else np.isin(lab, ids)

    def regions(self, axis, s):
        """Region label of each component of slice ``s`` (one pixel's; 0 for the scene)."""
        key = (axis, s)
        if key not in self._regions:
            lab2, area, _ = self.get(axis, s)
            rep = np.zeros(len(area), self.lab.dtype)
            rep[lab2.ravel()] = np.take(self.lab, s, axis=axis).ravel()
            rep[0] = 0
            self._regions[key] = rep
        return self._regions[key]

    def section(self, axis, s, pix, keep=None):
        """Components of slice ``s`` meeting pixels ``pix`` (2, n): (ids, area, touches border);
        with ``keep`` (bool per region label) only those in the regions it marks."""
        lab, area, edge = self.get(axis, s)
        ids = np.unique(lab[pix[0], pix[1]])
        ids = ids[ids > 0]
        if keep is not None:
            ids = ids[keep[self.regions(axis, s)[ids]]]
        return ids, int(area[ids].sum()), bool(edge[ids].any())


def lateral(axis):
    """The two axes other than ``axis``, in order."""
    return [b for b in range(3) if b != axis]


def _sections(slices, vox, shape, keep=None):
    """Sections near a cluster, narrowest first: (area, axis, slice, component ids).

    Only sections that meet the cluster's footprint and do not touch the grid's border count,
    and with ``keep`` (bool per region label) only components in those regions: the empty
    space the cluster is in, not a sealed hollow inside a wall that the footprint crosses.
    """
    lo, hi = vox.min(0), vox.max(0)
    margin = int((hi - lo).max()) + 2
    out = []
    for axis in range(3):
        b, c = lateral(axis)
        pix = np.unique(vox[:, [b, c]], axis=0).T
        for s in range(max(0, lo[axis] - margin), min(shape[axis], hi[axis] + margin + 1)):
            ids, area, edge = slices.section(axis, s, pix, keep)
            if area and not edge:
                out.append((area, axis, s, ids))
    out.sort(key=lambda x: x[:3])
    return out


class OpeningScene:
    """What measuring an opening needs: labels, slices, which labels and voxels are the world."""

    def __init__(self, lab, empty, is_ext, outside, origin, vs, space=None):
        self.lab, self.slices, self.is_ext, self.outside = lab, _Slices(empty, lab), is_ext, outside
        self.space = space  # per region label: its connected empty space (None: all one)
        self.origin, self.vs = origin, vs

    def meets_world(self, axis, t, ids, edge):
        """Whether the section ``ids`` of slice ``t`` is the world's side."""
        if self.outside is None:
            return edge
        return bool(np.take(self.outside, t, axis=axis)[self.slices.mask(axis, t, ids)].any())

    def labels_at(self, axis, t, pix):
        sl = np.take(self.lab, t, axis=axis)[pix[0], pix[1]]
        return sl[sl > 0]


@dataclass
class _Side:
    last: int            # the last slice of the tunnel on this side
    pix: tuple           # the pixels of that slice's section
    open: bool = False   # the section widened, or reached the world
    world: bool = False  # ... on the world's side
    wide: int = -1       # the first wide slice (-1: the grid's edge)


def _walk(sc, axis, s, pix, n):
    """Follow the tunnel of section ``pix`` from slice ``s``, ``n`` slices at most (sign: way)."""
    area0 = len(pix[0])
    side = _Side(s, pix)
    step = 1 if n > 0 else -1
    for k in range(1, abs(n) + 1):
        t = s + step * k
        if t < 0 or t >= sc.lab.shape[axis]:
            side.open, side.world = True, sc.outside is None
            return side
        ids, area, edge = sc.slices.section(axis, t, side.pix)
        if not area:
            return side  # blocked: a dead end, not an opening
        if area >= WIDENS * area0:
            side.open, side.wide = True, t
            side.world = _is_world(sc, axis, t, ids, edge, side.pix)
            if not side.world:  # a wall's face on a voxel boundary (a tie) widens the hole one
                u = t + step    # slice early, into its ragged voxels: the world may be the next
                if u < 0 or u >= sc.lab.shape[axis]:
                    side.world = sc.outside is None
                else:
                    nxt = sc.slices.section(axis, u, side.pix)
                    side.world = bool(nxt[1]) and _is_world(sc, axis, u, nxt[0], nxt[2], side.pix)
            return side
        side.last, side.pix = t, np.nonzero(sc.slices.mask(axis, t, ids))
    return side


def _is_world(sc, axis, t, ids, edge, pix):
    """Whether the section ``ids`` of slice ``t`` (seen from pixels ``pix``) is the world."""
    return sc.meets_world(axis, t, ids, edge) and (sc.outside is not None or _world_share(sc, axis, t, pix) > 0.5)


def _world_share(sc, axis, t, pix):
    """Share of the voxels of slice ``t`` at pixels ``pix`` in exterior regions."""
    lab = sc.labels_at(axis, t, pix)
    return float(sc.is_ext[lab].mean()) if lab.size else 0.0


def _world_votes(sc, axis, side):
    """How many voxels beyond a tunnel side carry an exterior label (the grid's edge: all)."""
    if side.wide < 0:
        return 1 << 30
    return int(sc.is_ext[sc.labels_at(axis, side.wide, side.pix)].sum())


def _majority(values):
    return int(np.bincount(values).argmax()) if values.size else 0


def _rectangle(axis, plane, pix, origin, vs, inward):
    """Centre, normal, u, v of the opening whose section is ``pix``, on plane ``plane`` (voxels).

    A voxel is scene where the one-voxel segment through its centre meets a surface, so a
    jamb's surface lies inside the scene voxel next to the hole: each edge is put half a
    voxel beyond the section's pixels (the error is then at most half a voxel).
    """
    b, c = lateral(axis)
    lo = np.array([pix[0].min(), pix[1].min()], float) - 0.5
    hi = np.array([pix[0].max(), pix[1].max()], float) + 1.5
    centre = np.empty(3)
    centre[axis] = origin[axis] + vs * plane
    centre[[b, c]] = origin[[b, c]] + vs * (lo + hi) / 2
    normal = np.zeros(3)
    normal[axis] = inward
    u, v = np.zeros(3), np.zeros(3)
    u[b] = vs * (hi[0] - lo[0]) / 2
    v[c] = vs * (hi[1] - lo[1]) / 2
    if np.dot(np.cross(u, v), normal) < 0:
        u, v = v, u
    return centre, normal, u, v


def _walled(empty2, sec):
    """Share of scene pixels in the RING-pixel band around section ``sec`` of a slice.

    Beyond the grid counts as air.
    """
    i0, i1, j0, j1 = _box(sec)
    crop = (slice(max(0, i0 - RING), i1 + RING), slice(max(0, j0 - RING), j1 + RING))
    pad = np.pad(sec[crop], RING)
    grown = _grown(pad, RING)
    band = grown & ~pad
    solid = np.pad(~empty2[crop], RING)
    return float(solid[band].sum()) / max(1, int(band.sum()))


def _box(sec):
    """(first row, last row + 1, first column, last column + 1) of the True pixels of ``sec``."""
    rows, cols = np.flatnonzero(sec.any(axis=1)), np.flatnonzero(sec.any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


def _grown(a, r):
    """``a`` (bool 2-D) dilated by the (2r + 1)-pixel square, zero beyond its edges (row then column)."""
    rows = a.copy()
    for d in range(1, r + 1):
        rows[d:] |= a[:-d]
        rows[:-d] |= a[d:]
    out = rows.copy()
    for d in range(1, r + 1):
        out[:, d:] |= rows[:, :-d]
        out[:, :-d] |= rows[:, d:]
    return out


def _walled_near(sc, axis, s, sec):
    """:func:`_walled` of the section on slice ``s`` or, where higher, of its continuation on
    the slices either side: a wall's face on a voxel boundary (a tie) leaves gaps in its slice
    of voxels, which read as air around the hole."""
    best = _walled(np.take(sc.slices.empty, s, axis=axis), sec)
    if best >= WALLED:
        return best
    pix = np.nonzero(sec)
    for t in (s - 1, s + 1):
        if 0 <= t < sc.lab.shape[axis]:
            ids, area, _ = sc.slices.section(axis, t, pix)
            if area and area < WIDENS * len(pix[0]):
                best = max(best, _walled(np.take(sc.slices.empty, t, axis=axis), sc.slices.mask(axis, t, ids)))
    return best


def _separates(sc, axis, s, sec, hi, lo):
    """Whether closing section ``sec`` parts its two sides within a box around the tunnel.

    The box spans the tunnel and its first wide slices along ``axis`` and the section plus
    AROUND pixels on each side across it: a hole in a wall parts them there, the gap under a
    table does not (the room goes round it, past its thin top and legs); a neighbouring window
    farther than AROUND pixels away cannot join them.
    """
    if hi.wide < 0 or lo.wide < 0:
        return True  # one side is the grid's edge: the world
    i0, i1, j0, j1 = _box(sec)
    m = AROUND
    box = [slice(None)] * 3
    b, c = lateral(axis)
    box[axis] = slice(lo.wide, hi.wide + 1)
    box[b] = slice(max(0, i0 - m), i1 + m)
    box[c] = slice(max(0, j0 - m), j1 + m)
    local = np.array(sc.slices.empty[tuple(box)])
    cut = [slice(None)] * 3
    cut[axis] = s - lo.wide
    local[tuple(cut)] &= ~sec[box[b], box[c]]
    parts = cc3d.connected_components(local, connectivity=6)
    sides = []
    for side, t in ((hi, hi.wide - lo.wide), (lo, 0)):
        sl = np.take(parts, t, axis=axis)
        pi, pj = side.pix[0] - box[b].start, side.pix[1] - box[c].start
        keep = (pi >= 0) & (pi < sl.shape[0]) & (pj >= 0) & (pj < sl.shape[1])
        ids = sl[pi[keep], pj[keep]]
        sides.append(set(ids[ids > 0].tolist()))
    return not (sides[0] & sides[1])


def _opening(sc, axis, s, ids):
    """Measure the opening found at section ``ids`` of slice ``s``, or None.

    Returns (kind, rect, regions, (tunnel, face)): the tunnel's extent along ``axis`` and the
    side the wall's face at the rectangle's plane looks to, for :mod:`core.lights.snap`.
    """
    sec = sc.slices.mask(axis, s, ids)
    if _walled_near(sc, axis, s, sec) < WALLED:
        return None  # a gap between objects standing in a room (table legs), not a hole in a wall
    pix = np.nonzero(sec)
    reach = max(8, int(max(np.ptp(pix[0]), np.ptp(pix[1]))) + 2)
    hi, lo = _walk(sc, axis, s, pix, reach), _walk(sc, axis, s, pix, -reach)
    if not (hi.open and lo.open):
        return None  # a dead end, or no widening: not a passage between two spaces
    if not _separates(sc, axis, s, sec, hi, lo):
        return None  # the two sides meet around it nearby: a frame standing in a room
    if hi.world and lo.world:  # both reach the world's border: the side with more exterior labels
        vh, vl = _world_votes(sc, axis, hi), _world_votes(sc, axis, lo)
        if vh == vl:
            return None
        hi.world, lo.world = vh > vl, vl > vh
    label = (lambda sd: _majority(sc.labels_at(axis, sd.wide, sd.pix)) if sd.wide >= 0 else 0)
    if hi.world != lo.world:
        inner, outer, inward = (hi, lo, 1) if lo.world else (lo, hi, -1)
        # A window: on the wall's inner face (it lies in the wall's last voxel, as a jamb's
        # does), sized by the narrowest section (the least leaky). A shaft deeper than it is
        # wide (a court open to the sky): at its mouth, where the world comes in, sized there.
        end, sec_pix = inner, _tightest(sc, axis, lo, hi, pix)
        if abs(hi.last - lo.last) + 1 > min(np.ptp(pix[0]), np.ptp(pix[1])) + 1:
            end, sec_pix = outer, outer.pix
        rect = _rectangle(axis, end.last + 0.5, sec_pix, sc.origin, sc.vs, inward)
        face = inward if end is inner else -inward  # the side the wall's face at the plane looks to
        tunnel = _tunnel(sc, axis, lo, hi) if end is inner else _mouth(sc, axis, end)
        return "exterior", rect, (label(inner), label(outer)), (tunnel, face)
    rect = _rectangle(axis, (hi.last + lo.last + 1) / 2, _tightest(sc, axis, lo, hi, pix), sc.origin, sc.vs, 1)
    return "interior", rect, (label(lo), label(hi)), (_tunnel(sc, axis, lo, hi), 0)


def _tightest(sc, axis, lo, hi, pix):
    """Of the tunnel's slices, the section (pixels) with the smallest bounding box.

    Where a wall's face lies on a voxel boundary (a tie), its slice of voxels is ragged and its
    section reaches into the gaps; the slices inside the wall are clean.
    """
    best, best_area = pix, np.inf
    for t in range(min(lo.last, hi.last), max(lo.last, hi.last) + 1):
        ids, area, _ = sc.slices.section(axis, t, pix)
        if not area:
            continue
        sec = np.nonzero(sc.slices.mask(axis, t, ids))
        box = (np.ptp(sec[0]) + 1) * (np.ptp(sec[1]) + 1)
        if box < best_area:
            best, best_area = sec, box
    return best


def _slice_centre(sc, axis, k):
    """World coordinate along ``axis`` of the centre of slice ``k``."""
    return float(sc.origin[axis] + sc.vs * (k + 0.5))


def _tunnel(sc, axis, lo, hi):
    """World coordinates along ``axis`` of the centres of the tunnel's first and last slices."""
    return _slice_centre(sc, axis, lo.last), _slice_centre(sc, axis, hi.last)


def _mouth(sc, axis, end):
    """A shaft's mouth, where its rectangle is sized: the centre of its last slice (a roof that
    slopes into a court narrows below it, so no deeper slice counts)."""
    x = _slice_centre(sc, axis, end.last)
    return x, x


def gather_openings(sc, clusters, shape, centres, tries=64):
    """Openings found from the clusters, one per (axis, slice, section).

    For each cluster, the narrowest section whose components measure as openings (both sides
    widen); each portal goes to the opening of its cluster nearest to its faces' centre
    (``centres``: portal index -> world point).
    """
    found = {}
    for vox, pidx in clusters:
        keys = []
        keep = None
        if sc.space is not None:
            keep = np.isin(sc.space, np.unique(sc.space[sc.lab[vox[:, 0], vox[:, 1], vox[:, 2]]]))
            keep[0] = False
        for _, axis, s, ids in _sections(sc.slices, vox, shape, keep)[:tries]:
            for i in ids:  # each component of the section is one opening
                key = (axis, s, int(i))
                if key not in found:
                    found[key] = [_opening(sc, axis, s, np.array([i])), set()]
                if found[key][0] is not None:
                    keys.append(key)
            if keys:
                break
        for p in pidx:
            if keys:
                found[keys[0] if len(keys) == 1 else _nearest(found, keys, centres[p])][1].add(p)
    return found


def _nearest(found, keys, c):
    return min(keys, key=lambda k: np.inf if found[k][0] is None else
               float(np.linalg.norm(found[k][0][1][0] - c)))
