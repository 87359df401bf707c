"""The portal tables a renderer samples, from an export or an extraction (NumPy only).

Each portal face is a square of side ``voxel_size``; a region's sampling set is the faces of the
portals it uses (:meth:`PortalData.route`), and a point is drawn uniformly by area on that set,
so its area density is ``1 / (count * voxel_size**2)`` on every face of the set.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..io.export import export_arrays, read_export
from ..io.polygons import merge_unit_squares


@dataclass(frozen=True)
class PortalData:
    """The region grid with its frame and the portals' faces (the arrays of :mod:`core.io.export`)."""

    labels: np.ndarray = field(repr=False)
    origin: np.ndarray
    voxel_size: float
    faces: np.ndarray = field(repr=False)
    face_portal: np.ndarray = field(repr=False)
    portal_regions: np.ndarray = field(repr=False)

    @classmethod
    def from_arrays(cls, a: dict) -> "PortalData":
        return cls(np.asarray(a["labels"], np.int32), np.asarray(a["origin"], np.float64).reshape(3),
                   float(a["voxel_size"]), np.asarray(a["portal_faces"], np.int32).reshape(-1, 4),
                   np.asarray(a["portal_face_portal"], np.int32),
                   np.asarray(a["portal_regions"], np.int32).reshape(-1, 2))

    @classmethod
    def from_extraction(cls, extraction) -> "PortalData":
        return cls.from_arrays(export_arrays(extraction))

    @classmethod
    def from_directory(cls, directory, stem: str = "portals") -> "PortalData":
        return cls.from_arrays(read_export(directory, stem))

    @property
    def region_count(self) -> int:
        """The largest label (regions are 1..region_count)."""
        top = int(self.labels.max()) if self.labels.size else 0
        return max(top, int(self.portal_regions.max()) if self.portal_regions.size else 0)

    def face_quads(self):
        """World corner, first and second edge of every face: three (n, 3) float64 arrays."""
        f = self.faces
        axis = f[:, 3].astype(np.int64)
        eye = np.eye(3)
        corner = self.origin + self.voxel_size * (f[:, :3] + eye[axis])
        e1 = self.voxel_size * eye[(axis + 1) % 3]
        e2 = self.voxel_size * eye[(axis + 2) % 3]
        return corner, e1, e2

    def region_at(self, points, normals=None, incoming=None, lengths=None) -> np.ndarray:
        """Label of the region holding each world point (0: none found), looked up as the
        integrator does: one voxel off the surface along ``normals`` (:data:`LOOKUP_NORMAL`); then,
        given the ``incoming`` unit ray directions and the rays' ``lengths``, two voxels back along
        each ray (:data:`LOOKUP_BACK`, at most 0.9 of the ray's length)."""
        p = np.asarray(points, np.float64).reshape(-1, 3)
        n = np.zeros_like(p) if normals is None else np.asarray(normals, np.float64).reshape(-1, 3)
        offsets = [n * step * self.voxel_size for step in LOOKUP_NORMAL]
        if incoming is not None:
            d = np.asarray(incoming, np.float64).reshape(-1, 3)
            t = np.full(len(p), np.inf) if lengths is None else np.asarray(lengths, np.float64).reshape(-1)
            offsets += [-d * np.minimum(step * self.voxel_size, 0.9 * t)[:, None] for step in LOOKUP_BACK]
        out = np.zeros(len(p), np.int32)
        for off in offsets:
            ijk = np.floor((p + off - self.origin) / self.voxel_size).astype(np.int64)
            inside = ((ijk >= 0) & (ijk < np.asarray(self.labels.shape))).all(axis=1)
            lab = np.zeros(len(p), np.int32)
            lab[inside] = self.labels[tuple(ijk[inside].T)]
            out = np.where(out == 0, lab, out)
        return out

    def emitter_regions(self, points, reach: int = 2) -> set:
        """Regions holding the given emitter positions: the label at each point, or the most
        common label within ``reach`` voxels when the point lies in a scene voxel."""
        found = set()
        for p in np.asarray(points, np.float64).reshape(-1, 3):
            ijk = np.floor((p - self.origin) / self.voxel_size).astype(np.int64)
            lo = np.clip(ijk - reach, 0, None)
            hi = np.clip(ijk + reach + 1, 0, np.asarray(self.labels.shape))
            block = self.labels[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
            inside = ((ijk >= 0) & (ijk < np.asarray(self.labels.shape))).all()
            lab = int(self.labels[tuple(ijk)]) if inside else 0
            if lab == 0 and (block > 0).any():
                vals, counts = np.unique(block[block > 0], return_counts=True)
                lab = int(vals[np.argmax(counts)])
            if lab:
                found.add(lab)
        return found

    def route(self, emitter_regions=()) -> np.ndarray:
        """(p, 2) bool: whether region ``portal_regions[i, s]`` samples portal i. With emitter
        regions, a region samples the portals that lead one step closer to the nearest emitter
        region in the region graph (all its portals when none does or none is reachable); an
        emitter region samples none. Without emitter regions every region samples all its portals."""
        pr = self.portal_regions
        use = np.ones(pr.shape, bool)
        targets = {int(r) for r in emitter_regions}
        if not targets or not len(pr):
            return use
        dist = _graph_distance(pr, self.region_count, targets)
        for side in (0, 1):
            me, other = pr[:, side], pr[:, 1 - side]
            use[:, side] = dist[other] < dist[me]
        for r in np.unique(pr):
            mine = pr == r
            if r in targets:
                use[mine] = False
            elif not use[mine].any():
                use[mine] = True
        return use

    def rectangles(self):
        """The faces of each portal merged into axis-aligned rectangles that cover every face
        exactly once: ``portal``, ``axis`` (int64), ``plane`` (world coordinate along the axis),
        ``lo``, ``hi`` ((m, 2) world bounds along the axes ``axis+1`` and ``axis+2``, mod 3)."""
        f = self.faces.astype(np.int64)
        axis = f[:, 3]
        rows = np.arange(len(f))
        plane = f[rows, axis] + 1
        u, v = f[rows, (axis + 1) % 3], f[rows, (axis + 2) % 3]
        top = int(plane.max()) + 1 if len(f) else 1
        key = (self.face_portal.astype(np.int64) * 3 + axis) * top + plane
        k, u0, v0, u1, v1 = merge_unit_squares(key, u, v)
        rect_plane, rest = k % top, k // top
        rect_axis, rect_portal = rest % 3, rest // 3
        o, vs = self.origin, self.voxel_size
        ou, ov = o[(rect_axis + 1) % 3], o[(rect_axis + 2) % 3]
        return {"portal": rect_portal, "axis": rect_axis, "plane": o[rect_axis] + vs * rect_plane,
                "lo": np.stack([ou + vs * u0, ov + vs * v0], axis=1),
                "hi": np.stack([ou + vs * u1, ov + vs * v1], axis=1)}

    def tables(self, emitter_regions=(), alpha: float = 0.5, margin: float = 4.0) -> dict:
        """What the integrator gathers from: per region (index = label) ``alpha``, ``offset`` and
        ``count`` into ``entry_face`` (face indices sorted by region), ``box_lo``, ``box_hi`` (the
        box of the region's faces; the rectangles ``rect_*`` cover them); per face ``corner``,
        ``e1``, ``e2``, ``normal`` and ``side`` (n, 2), the labels that sample it (0 = none).
        For the passage sampler: per region ``pbox_offset``, ``pbox_count`` into ``pbox_lo``,
        ``pbox_hi``, the box of each sampled portal's faces grown by ``margin`` voxels on every
        side (the passage: the opening and the walls beside it)."""
        use = self.route(emitter_regions)
        fp = self.face_portal
        side = np.where(use[fp], self.portal_regions[fp], 0).astype(np.int32)
        m = self.region_count + 1
        region = side.reshape(-1)
        face = np.repeat(np.arange(len(fp)), 2)
        keep = region > 0
        order = np.argsort(region[keep], kind="stable")
        entry_face, entry_region = face[keep][order], region[keep][order]
        count = np.bincount(entry_region, minlength=m).astype(np.int64)
        offset = np.concatenate([[0], np.cumsum(count)[:-1]])
        a = np.where(count > 0, float(alpha), 0.0)
        for r in emitter_regions:
            a[int(r)] = 0.0
        a[0] = 0.0
        corner, e1, e2 = self.face_quads()
        normal = np.eye(3)[self.faces[:, 3]] if len(self.faces) else np.zeros((0, 3))
        rect = self.rectangles()
        owner = np.where(use[rect["portal"]], self.portal_regions[rect["portal"]], 0).reshape(-1)
        which = np.repeat(np.arange(len(rect["portal"])), 2)
        keep = owner > 0
        order = np.argsort(owner[keep], kind="stable")
        rect_index, rect_region = which[keep][order], owner[keep][order]
        rect_count = np.bincount(rect_region, minlength=m).astype(np.int64)
        rect_offset = np.concatenate([[0], np.cumsum(rect_count)[:-1]])
        lo, hi = np.zeros((m, 3)), np.zeros((m, 3))
        for r in np.flatnonzero(count):
            pts = corner[entry_face[offset[r]:offset[r] + count[r]]]
            lo[r], hi[r] = pts.min(axis=0), pts.max(axis=0) + self.voxel_size
        pb_lo, pb_hi, pb_region = [], [], []
        grow = float(margin) * self.voxel_size
        for i, (ra, rb) in enumerate(self.portal_regions):
            mine = fp == i
            if not mine.any():
                continue
            pts = corner[mine]
            in_plane = (1 - np.eye(3)[self.faces[mine, 3]]).max(axis=0)  # a face spans one voxel there
            lo_i, hi_i = pts.min(axis=0) - grow, pts.max(axis=0) + self.voxel_size * in_plane + grow
            for side_r, used in ((ra, use[i, 0]), (rb, use[i, 1])):
                if used:
                    pb_lo.append(lo_i), pb_hi.append(hi_i), pb_region.append(int(side_r))
        pb_region = np.asarray(pb_region, np.int64)
        order = np.argsort(pb_region, kind="stable")
        pbox_count = np.bincount(pb_region, minlength=m).astype(np.int64) if len(pb_region) else np.zeros(m, np.int64)
        pbox_offset = np.concatenate([[0], np.cumsum(pbox_count)[:-1]])
        pb_lo = np.asarray(pb_lo, np.float64).reshape(-1, 3)[order]
        pb_hi = np.asarray(pb_hi, np.float64).reshape(-1, 3)[order]
        return {"alpha": a, "offset": offset, "pbox_offset": pbox_offset, "pbox_count": pbox_count,
                "pbox_lo": pb_lo, "pbox_hi": pb_hi, "count": count, "entry_face": entry_face.astype(np.int64),
                "box_lo": lo, "box_hi": hi,
                "corner": corner, "e1": e1, "e2": e2, "normal": normal, "side": side,
                "face_area": self.voxel_size ** 2, "rect_offset": rect_offset, "rect_count": rect_count,
                "rect_axis": rect["axis"][rect_index], "rect_plane": rect["plane"][rect_index],
                "rect_lo": rect["lo"][rect_index], "rect_hi": rect["hi"][rect_index]}


# Where a vertex's region is looked up, in voxels: off the surface on the side the ray came from,
# then back along the incoming ray (which crossed empty space). On 20 000 random rays in the ajar
# door at resolution 64, these two probes find a region for 97.4 % of the hits; the earlier six
# (0.5, 1.5, 2.5 along each) for 98.2 % (docs/rendering.md, "The estimator").
LOOKUP_NORMAL = (1.0,)
LOOKUP_BACK = (2.0,)


def _graph_distance(portal_regions, top, targets) -> np.ndarray:
    """Hops from each region to the nearest target region (a large number when unreachable)."""
    far = np.iinfo(np.int32).max
    dist = np.full(top + 1, far, np.int64)
    nbrs = [[] for _ in range(top + 1)]
    for a, b in portal_regions:
        nbrs[a].append(int(b))
        nbrs[b].append(int(a))
    queue = deque()
    for t in targets:
        if 0 < t <= top:
            dist[t] = 0
            queue.append(t)
    while queue:
        r = queue.popleft()
        for s in nbrs[r]:
            if dist[s] == far:
                dist[s] = dist[r] + 1
                queue.append(s)
    return dist
