"""Light portals: one world rectangle per opening of the interior to the world (issue 9).

A renderer's light portal (Cycles: an area light with ``is_portal``) guides the world's light
through a window or a door. The opening portals of the labeling (Definition 12) say where the
exterior meets the interior, but not where the opening is: the regions' boundary may bulge
into the padding air outside a window, lie inside the room, or split one window into several
portals. So the portals only *find* the openings; each opening is then measured in the grid:

1. The exterior is the empty space of the regions that touch the grid's border (the open
   world around the scene, ``border="empty"``), or ``exterior`` given explicitly.
2. The faces of the portals between an exterior and an interior region (and, separately,
   between two interior regions) are grouped into 26-connected clusters.
3. For each cluster, the opening is its **narrowest cross-section**: over the three axes and
   the slices near the cluster, the 4-connected components of empty pixels of the slice that
   meet the cluster's footprint, not touching the grid's border, with the smallest area.
   A wall's hole is much smaller than the room or the air either side of it.
4. From that slice the tunnel through the wall is followed both ways until the section widens
   (twice the area) or reaches the world; a side that reaches the world is the outside. The
   rectangle is the bounding box of the tunnel's innermost section, on the wall's inner face,
   its normal pointing into the interior.

Every rectangle is in world units: ``origin`` is the min corner of voxel (0, 0, 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cc3d
import numpy as np

WIDENS = 2.0  # a section this many times the opening's area is a room (or the world), not the hole
RING, WALLED = 2, 0.8  # an opening is in a wall: this share of the RING voxels around it are wall


@dataclass(frozen=True)
class LightPortal:
    """One opening as a rectangle, world units.

    Attributes
    ----------
    centre : (3,) the rectangle's centre.
    normal : (3,) unit normal; into the interior for an opening to the world, along +axis
        for an interior opening.
    u, v : (3,) half-extent vectors along the two other axes, ``u x v`` along ``normal``.
    area : float, ``4 |u| |v|``.
    axis : int, the axis of ``normal``.
    portals : tuple of int, indices into the analysis' portals that this opening groups.
    regions : (inner, outer) region labels most voxels either side of the opening carry
        (for an interior opening, the -axis side first).
    """

    centre: np.ndarray
    normal: np.ndarray
    u: np.ndarray
    v: np.ndarray
    area: float
    axis: int
    portals: tuple
    regions: tuple

    @property
    def size(self) -> tuple:
        """Full side lengths (2|u|, 2|v|)."""
        return float(2 * np.linalg.norm(self.u)), float(2 * np.linalg.norm(self.v))


@dataclass(frozen=True)
class LightPortals:
    """The openings of a scene, as rectangles.

    Attributes
    ----------
    exterior : tuple of :class:`LightPortal`, the openings between the world and the interior,
        largest first: where a renderer's light portals go.
    interior : tuple of :class:`LightPortal`, openings between two interior rooms.
    exterior_labels : tuple of int, the region labels counted as the world.
    skipped : int, openings smaller than ``min_size``.
    """

    exterior: tuple
    interior: tuple = ()
    exterior_labels: tuple = field(default=(), repr=False)
    skipped: int = 0


class _Slices:
    """4-connected components of the empty pixels of grid slices, computed when first asked."""

    def __init__(self, empty):
        self.empty = empty
        self._cache = {}

    def get(self, axis, s):
        """(labels 2-D, area per label, touches-border per label) of slice ``s`` across ``axis``."""
        key = (axis, s)
        if key not in self._cache:
            sl = np.ascontiguousarray(np.take(self.empty, s, axis=axis))
            lab = cc3d.connected_components(sl, connectivity=4).astype(np.int32)
            area = np.bincount(lab.ravel())
            edge = np.zeros(len(area), bool)
            edge[np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]])] = True
            edge[0] = False
            self._cache[key] = (lab, area, edge)
        return self._cache[key]

    def section(self, axis, s, pix):
        """Components of slice ``s`` meeting pixels ``pix`` (2, n): (ids, area, touches border)."""
        lab, area, edge = self.get(axis, s)
        ids = np.unique(lab[pix[0], pix[1]])
        ids = ids[ids > 0]
        return ids, int(area[ids].sum()), bool(edge[ids].any())


def _lateral(axis):
    return [b for b in range(3) if b != axis]


def _check(labels, solid, origin, voxel_size, min_size):
    lab = np.asarray(labels)
    sol = np.asarray(solid, bool)
    if lab.ndim != 3 or lab.shape != sol.shape:
        raise ValueError(f"labels {lab.shape} and the voxel grid {sol.shape} must be 3-D arrays of the "
                         "same shape (run the analysis on this grid)")
    origin = np.asarray(origin, float).reshape(-1)
    if origin.shape != (3,) or not np.isfinite(origin).all():
        raise ValueError(f"origin must be a finite 3-D point (the grid's min corner); got {origin}")
    if not np.isfinite(voxel_size) or voxel_size <= 0:
        raise ValueError(f"voxel size must be a positive length; got {voxel_size}")
    size = 2.0 * voxel_size if min_size is None else float(min_size)
    if not np.isfinite(size) or size < 0:
        raise ValueError(f"the smallest opening (min_size) must be a length >= 0; got {min_size}")
    return lab, sol, origin, float(voxel_size), size


def _exterior(lab, exterior):
    """(is_ext per label value, explicit outside mask or None)."""
    top = int(lab.max()) + 1
    if exterior is None:
        border = np.concatenate([lab[[0, -1]].ravel(), lab[:, [0, -1]].ravel(), lab[:, :, [0, -1]].ravel()])
        is_ext = np.zeros(top, bool)
        is_ext[border] = True
        is_ext[0] = False
        return is_ext, None
    ext = np.asarray(exterior)
    if ext.dtype == np.bool_ and ext.shape == lab.shape:
        mask = ext & (lab > 0)
        is_ext = np.zeros(top, bool)
        is_ext[lab[mask]] = True
        return is_ext, mask
    ids = ext.astype(np.int64).ravel()
    if ids.size and (ids.min() < 1 or ids.max() >= top):
        raise ValueError(f"exterior region labels must be between 1 and {top - 1}; got {sorted(set(ids.tolist()))}")
    is_ext = np.zeros(top, bool)
    is_ext[ids] = True
    return is_ext, is_ext[lab]


def _clusters(shape, portals, chosen):
    """26-connected clusters of the voxels either side of the chosen portals' faces.

    Returns a list of (voxels (n, 3), portal indices).
    """
    if not chosen:
        return []
    mask = np.zeros(shape, bool)
    for i in chosen:
        f = portals[i].faces
        mask[f[:, 0], f[:, 1], f[:, 2]] = True
        step = np.eye(3, dtype=f.dtype)[f[:, 3]]
        hi = f[:, :3] + step
        mask[hi[:, 0], hi[:, 1], hi[:, 2]] = True
    cl = cc3d.connected_components(mask, connectivity=26)
    out = {}
    for i in chosen:
        f = portals[i].faces
        for c in np.unique(cl[f[:, 0], f[:, 1], f[:, 2]]):
            out.setdefault(int(c), set()).add(i)
    vox = np.argwhere(mask)
    ids = cl[mask]
    return [(vox[ids == c], sorted(p)) for c, p in sorted(out.items())]


def _sections(slices, vox, shape):
    """Sections near a cluster, narrowest first: (area, axis, slice, component ids).

    Only sections that meet the cluster's footprint and do not touch the grid's border count.
    """
    lo, hi = vox.min(0), vox.max(0)
    margin = int((hi - lo).max()) + 2
    out = []
    for axis in range(3):
        b, c = _lateral(axis)
        pix = np.unique(vox[:, [b, c]], axis=0).T
        for s in range(max(0, lo[axis] - margin), min(shape[axis], hi[axis] + margin + 1)):
            ids, area, edge = slices.section(axis, s, pix)
            if area and not edge:
                out.append((area, axis, s, ids))
    out.sort(key=lambda x: x[:3])
    return out


class _Scene:
    """What measuring an opening needs: labels, slices, which labels and voxels are the world."""

    def __init__(self, lab, empty, is_ext, outside, origin, vs):
        self.lab, self.slices, self.is_ext, self.outside = lab, _Slices(empty), is_ext, outside
        self.origin, self.vs = origin, vs

    def meets_world(self, axis, t, ids, edge):
        """Whether the section ``ids`` of slice ``t`` is the world's side."""
        if self.outside is None:
            return edge
        lab = self.slices.get(axis, t)[0]
        return bool(np.take(self.outside, t, axis=axis)[np.isin(lab, ids)].any())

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
            side.world = sc.meets_world(axis, t, ids, edge) and (
                sc.outside is not None or _world_share(sc, axis, t, side.pix) > 0.5)
            return side
        side.last, side.pix = t, np.nonzero(np.isin(sc.slices.get(axis, t)[0], ids))
    return side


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
    b, c = _lateral(axis)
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
    (i0, j0), (i1, j1) = np.argwhere(sec).min(0), np.argwhere(sec).max(0) + 1
    crop = (slice(max(0, i0 - RING), i1 + RING), slice(max(0, j0 - RING), j1 + RING))
    pad = np.pad(sec[crop], RING)
    grown = np.zeros_like(pad)
    for di in range(-RING, RING + 1):
        for dj in range(-RING, RING + 1):
            grown |= np.roll(np.roll(pad, di, 0), dj, 1)
    band = grown & ~pad
    solid = np.pad(~empty2[crop], RING)
    return float(solid[band].sum()) / max(1, int(band.sum()))


def _opening(sc, axis, s, ids):
    """Measure the opening found at section ``ids`` of slice ``s``: (kind, rect, regions) or None."""
    sec = np.isin(sc.slices.get(axis, s)[0], ids)
    if _walled(np.take(sc.slices.empty, s, axis=axis), sec) < WALLED:
        return None  # a gap between objects standing in a room (table legs), not a hole in a wall
    pix = np.nonzero(sec)
    reach = max(8, int(max(np.ptp(pix[0]), np.ptp(pix[1]))) + 2)
    hi, lo = _walk(sc, axis, s, pix, reach), _walk(sc, axis, s, pix, -reach)
    if not (hi.open and lo.open):
        return None  # a dead end, or no widening: not a passage between two spaces
    if hi.world and lo.world:  # both reach the world's border: the side with more exterior labels
        vh, vl = _world_votes(sc, axis, hi), _world_votes(sc, axis, lo)
        if vh == vl:
            return None
        hi.world, lo.world = vh > vl, vl > vh
    label = (lambda sd: _majority(sc.labels_at(axis, sd.wide, sd.pix)) if sd.wide >= 0 else 0)
    if hi.world != lo.world:
        inner, outer, inward = (hi, lo, 1) if lo.world else (lo, hi, -1)
        plane = inner.last + 0.5  # the inner face lies in the wall's last voxel, as a jamb's does
        rect = _rectangle(axis, plane, inner.pix, sc.origin, sc.vs, inward)
        return "exterior", rect, (label(inner), label(outer))
    rect = _rectangle(axis, (hi.last + lo.last + 1) / 2, pix, sc.origin, sc.vs, 1)
    return "interior", rect, (label(lo), label(hi))


def _gather(sc, clusters, shape, centres, tries=64):
    """Openings found from the clusters, one per (axis, slice, section).

    For each cluster, the narrowest section whose components measure as openings (both sides
    widen); each portal goes to the opening of its cluster nearest to its faces' centre
    (``centres``: portal index -> world point).
    """
    found = {}
    for vox, pidx in clusters:
        keys = []
        for _, axis, s, ids in _sections(sc.slices, vox, shape)[:tries]:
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


def light_portals(labels, solid, portals, origin, voxel_size, *, min_size=None, exterior=None) -> LightPortals:
    """One rectangle per opening of the interior to the world, and per opening between rooms.

    Parameters
    ----------
    labels : (nx, ny, nz) int array, the regions (``core.analyze(...).labels``), 0 on S.
    solid : (nx, ny, nz) bool, the scene voxels S the analysis ran on.
    portals : sequence of :class:`core.Portal` of that labeling (``res.portals``).
    origin : (3,) world min corner of voxel (0, 0, 0); ``voxel_size`` its edge (world units).
    min_size : openings whose shorter side is below this (world units) are skipped;
        default two voxels.
    exterior : None (the regions touching the grid's border are the world: ``border="empty"``
        with padding air around the scene), a collection of region labels, or a boolean
        array like ``solid`` that is True in the world outside.

    Returns
    -------
    LightPortals
        ``exterior``: the openings to the world, largest first, each normal pointing into the
        interior; ``interior``: openings between two interior spaces.

    Notes
    -----
    The portals of Definition 12 locate the openings; the rectangle is the opening's
    narrowest cross-section (module docstring), so it lies in the wall, not where the
    labeling happens to put the regions' boundary.
    """
    lab, sol, origin, vs, size = _check(labels, solid, origin, voxel_size, min_size)
    is_ext, outside = _exterior(lab, exterior)
    sc = _Scene(lab, ~sol & (lab > 0), is_ext, outside, origin, vs)
    ext_int, int_int, centres = [], [], {}
    for i, p in enumerate(portals):
        a, b = (int(r) for r in p.regions)
        if a >= len(is_ext) or b >= len(is_ext):
            raise ValueError(f"portal {i} joins regions {p.regions} that are not in the labels; "
                             "pass the labels and portals of the same analysis")
        (ext_int if is_ext[a] != is_ext[b] else int_int if not is_ext[a] else []).append(i)
        centres[i] = origin + vs * (p.faces[:, :3].mean(0) + 0.5)
    found = _gather(sc, _clusters(lab.shape, portals, ext_int) + _clusters(lab.shape, portals, int_int),
                    lab.shape, centres)
    out = {"exterior": [], "interior": []}
    skipped = 0
    for key, (hit, pidx) in sorted(found.items()):
        if hit is None:
            continue
        kind, (centre, normal, u, v), regions = hit
        lp = LightPortal(centre, normal, u, v, float(4 * np.linalg.norm(u) * np.linalg.norm(v)),
                         key[0], tuple(sorted(pidx)), regions)
        if min(lp.size) < size - 1e-9:
            skipped += 1
            continue
        out[kind].append(lp)
    return LightPortals(tuple(_dedupe(out["exterior"])), tuple(_dedupe(out["interior"])),
                        tuple(int(x) for x in np.flatnonzero(is_ext)), skipped)


def _dedupe(rects):
    """Merge rectangles found twice (from two clusters, on two slices of one tunnel)."""
    kept = []
    for r in sorted(rects, key=lambda r: -r.area):
        twin = next((j for j, k in enumerate(kept) if k.axis == r.axis and np.allclose(k.normal, r.normal)
                     and np.allclose(k.centre, r.centre, atol=1e-9)), None)
        if twin is None:
            kept.append(r)
        else:
            k = kept[twin]
            kept[twin] = LightPortal(k.centre, k.normal, k.u, k.v, k.area, k.axis,
                                     tuple(sorted(set(k.portals) | set(r.portals))), k.regions)
    return kept


def light_portals_of(res, grid, **kw) -> LightPortals:
    """:func:`light_portals` of an analysis result and the :class:`core.VoxelGrid` it ran on."""
    return light_portals(res.labels, grid.solid, res.portals, grid.origin, grid.voxel_size, **kw)
