"""Opening portals (Definitions 10-12) and the region adjacency graph."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._runtime.chunked import bincount, max_on_roots
from ..voxels.grid import face_voxels


@dataclass(frozen=True)
class Portal:
    """The opening portal between two neighbour regions (Definition 12).

    Attributes
    ----------
    regions : (a, b) with a < b, the two region labels.
    faces : (k, 4) int32 array of rows (i, j, k, axis): the 2-face between voxel (i, j, k)
        and its +axis neighbour (Definition 11), in voxel indices.
    area : float, in voxel-face units (one face = 1; multiply by voxel_size**2 for world units).
    passage_radius : int, the largest Ω found on both sides of one face, in voxels: the radius
        of the biggest ball that gets through (``core.passage_radius``); 0 when the portals
        were extracted without an opening map.
    centroid : (3,) float64, world: the mean of the faces' centres (in the grid's frame; voxel
        units for a bare array).
    normal : (3,) float64, unit: the mean of the faces' normals pointing from ``regions[0]`` to
        ``regions[1]`` (zero where they cancel, a portal folded back on itself).
    """

    regions: tuple
    faces: np.ndarray = field(repr=False)
    area: float
    passage_radius: int = 0
    centroid: np.ndarray = field(default=None, repr=False)
    normal: np.ndarray = field(default=None, repr=False)

    @property
    def face_count(self) -> int:
        return int(self.faces.shape[0])


@dataclass(frozen=True)
class Region:
    """One opening-forest region as a node of the region adjacency graph.

    Attributes
    ----------
    label : int, 1..m.
    voxel_count : int; volume in voxel units.
    root_opening : int, Ω of the region's root (radius in voxels; the largest of its roots'
        for a merged region).
    neighbours : dict {label: shared portal area in voxel-face units}.
    world_volume : float, ``voxel_count * voxel_size**3``, world units cubed.
    """

    label: int
    voxel_count: int
    root_opening: int
    neighbours: dict
    world_volume: float = 0.0

    @property
    def volume(self) -> float:
        return float(self.voxel_count)


def extract_portals(labels: np.ndarray, opening: np.ndarray | None = None, origin=(0.0, 0.0, 0.0),
                    voxel_size: float = 1.0) -> tuple:
    """All opening portals of a labeling, sorted by region pair.

    Parameters
    ----------
    labels : (nx, ny, nz) integer array, 0 on S, region labels on E.
    opening : optional (nx, ny, nz) array, Ω∞; when given, each portal's ``passage_radius``
        is filled in.
    origin, voxel_size : the grid's frame, for each portal's world ``centroid``.

    Returns
    -------
    tuple of :class:`Portal`, one per pair of 6-adjacent regions.

    Examples
    --------
    >>> import numpy as np
    >>> lab = np.array([[[1, 1, 2, 0, 3]]])
    >>> [(p.regions, p.faces.tolist(), p.area) for p in extract_portals(lab)]
    [((1, 2), [[0, 0, 1, 2]], 1.0)]
    """
    lab = np.asarray(labels)
    top = int(lab.max()) + 1 if lab.size else 1
    found = _boundary_faces(lab, top)
    if not found:
        return ()
    columns = [np.concatenate(x) for x in zip(*found)]
    del found
    return _portals(columns, top, lab.shape, opening, origin, voxel_size)


def merged_portals(portals, mapping: np.ndarray, labels: np.ndarray, opening: np.ndarray | None = None,
                   origin=(0.0, 0.0, 0.0), voxel_size: float = 1.0) -> tuple:
    """The portals of ``mapping[labels]`` from the portals of ``labels``, without scanning the grid.

    Parameters
    ----------
    portals : tuple of :class:`Portal`, ``extract_portals(labels, ...)``.
    mapping : (n + 1,) int array, label -> merged label (0 -> 0, others > 0), as
        :func:`core.cut_hierarchy` gives it.
    labels : (nx, ny, nz) int array, the labeling ``portals`` come from.
    opening, origin, voxel_size : as in :func:`extract_portals`.

    Returns
    -------
    tuple of :class:`Portal`, equal to ``extract_portals(mapping[labels], opening, origin,
    voxel_size)``: a face between two merged regions lies between two of ``labels``' regions,
    so the merged portals are the faces whose two sides map to different labels.

    Examples
    --------
    >>> import numpy as np
    >>> lab = np.array([[[1, 2, 3, 0, 4]]])
    >>> m = np.array([0, 1, 1, 2, 3])
    >>> [(p.regions, p.faces.tolist()) for p in merged_portals(extract_portals(lab), m, lab)]
    [((1, 2), [[0, 0, 1, 2]])]
    """
    mapping = np.asarray(mapping)
    pairs = np.array([p.regions for p in portals], np.int64).reshape(-1, 2)
    kept = np.flatnonzero(mapping[pairs[:, 0]] != mapping[pairs[:, 1]])  # all faces of a portal map alike
    if not kept.size:
        return ()
    faces = np.concatenate([portals[i].faces for i in kept])
    faces = faces[np.lexsort((faces[:, 2], faces[:, 1], faces[:, 0], faces[:, 3]))]  # extract_portals' order
    flat = np.asarray(labels).reshape(-1)
    lo, hi = face_voxels(np.shape(labels), faces)
    a, b = mapping[flat[lo]].astype(np.int64), mapping[flat[hi]].astype(np.int64)
    top = int(mapping.max()) + 1
    columns = [faces, *_key_sign(a, b, top)]
    del faces, lo, hi, a, b
    return _portals(columns, top, np.shape(labels), opening, origin, voxel_size)


_SLAB = 1 << 20  # voxels of a slab of planes scanned at once: masks of a few MB, not of the grid


def _key_sign(a, b, top):
    """A region pair's key ``min * top + max`` (int64) and the side its +axis runs from (int8:
    1 from regions[0] to regions[1], -1 back), for the labels ``a`` below and ``b`` above faces."""
    return np.minimum(a, b) * top + np.maximum(a, b), np.where(a < b, 1, -1).astype(np.int8)


def _boundary_faces(lab: np.ndarray, top: int) -> list:
    """The 2-faces between 6-adjacent voxels of two different regions, per axis in C order
    of their lower voxel: for each axis with faces, (k, 4) int32 rows (i, j, k, axis) with
    their pair keys and signs (:func:`_key_sign`).

    The grid is scanned by slabs of planes of axis 0, each compared with itself shifted by
    one voxel along each axis as one flat run (the pairs that wrap around a row or a plane
    are dropped); scene surfaces are dropped from the few faces where labels differ.
    """
    shape = lab.shape
    flat = np.ascontiguousarray(lab).reshape(-1)
    plane = shape[1] * shape[2]
    strides = (plane, shape[2], 1)
    step = max(1, _SLAB // max(1, plane))
    found = [([], [], []) for _ in range(3)]
    for i0 in range(0, shape[0], step):
        start, stop = i0 * plane, min(shape[0], i0 + step) * plane
        block = flat[start:stop + plane]  # the slab and the next plane
        for axis in range(3):
            if shape[axis] > 1:
                _slab_faces(block, stop - start, start, shape, axis, strides[axis], top, found[axis])
    return [tuple(np.concatenate(c) for c in cols) for cols in found if cols[0]]


def _slab_faces(block, n, start, shape, axis, stride, top, out) -> None:
    """:func:`_boundary_faces` in one slab (``n`` voxels from flat index ``start``) along one
    axis; appends rows, keys and signs to the lists ``out``."""
    count = min(n, block.size - stride)  # lower voxels whose +axis neighbour is in the block
    differ = np.empty(n, bool)
    np.not_equal(block[:count], block[stride:stride + count], out=differ[:count])
    differ[count:] = False
    if axis == 2:  # the last voxel of a row against the first of the next
        differ.reshape(-1, shape[2])[:, -1] = False
    elif axis == 1:  # the last row of a plane against the first of the next
        differ.reshape(-1, shape[1], shape[2])[:, -1] = False
    at = np.flatnonzero(differ)
    del differ
    lo, hi = block[at], block[at + stride]
    keep = (lo != 0) & (hi != 0)  # region boundaries, not scene surfaces
    at, lo, hi = at[keep], lo[keep], hi[keep]
    if not at.size:
        return
    key, sign = _key_sign(lo.astype(np.int64), hi.astype(np.int64), top)
    at += start
    rows = np.empty((at.size, 4), np.int32)
    rows[:, 0], rest = np.divmod(at, shape[1] * shape[2])
    rows[:, 1], rows[:, 2] = np.divmod(rest, shape[2])
    rows[:, 3] = axis
    for lst, arr in zip(out, (rows, key, sign)):
        lst.append(arr)


_RADIUS_CHUNK = 1 << 18  # faces whose voxels' openings are read at once


def _portals(columns, top, shape, opening, origin, voxel_size) -> tuple:
    """Group boundary faces into one :class:`Portal` per region pair, sorted by pair.

    ``columns`` = [faces, keys, signs] in scan order (:func:`_boundary_faces`); the list is
    emptied, so that each array is freed as soon as its sorted copy exists.
    """
    faces, key, sign = columns
    columns.clear()
    order = np.argsort(key, kind="stable")
    key = key[order]
    faces = faces[order]
    sign = sign[order]
    del order
    starts = np.concatenate([[0], np.flatnonzero(np.diff(key)) + 1])
    pairs = key[starts]
    del key
    centroids, normals = _frames(faces, sign, starts, origin, voxel_size)
    del sign
    if opening is not None:
        om = np.asarray(opening).reshape(-1)
        both = np.empty(len(faces), om.dtype)
        for lo in range(0, len(faces), _RADIUS_CHUNK):
            a, b = face_voxels(shape, faces[lo:lo + _RADIUS_CHUNK])
            np.minimum(om[a], om[b], out=both[lo:lo + _RADIUS_CHUNK])
        radii = np.maximum.reduceat(both, starts).tolist()
    else:
        radii = [0] * len(starts)
    out = []
    for k, f, rad, c, n in zip(pairs.tolist(), np.split(faces, starts[1:]), radii, centroids, normals):
        a, b = divmod(k, top)
        out.append(Portal(regions=(a, b), faces=f, area=float(len(f)), passage_radius=int(rad), centroid=c,
                          normal=n))
    return tuple(out)


def _frames(faces, sign, starts, origin, voxel_size):
    """World centroid and unit mean normal (from regions[0] to regions[1]) of each portal.

    A face's centre is ``ijk + 0.5``, plus 0.5 along its axis; the sums are of integers and
    halves, exact in float64, so summing integer columns gives the same bits as summing the
    centres and takes no (k, 3) float arrays.
    """
    counts = np.diff(np.r_[starts, len(faces)])[:, None]
    total = np.stack([np.add.reduceat(faces[:, j], starts, dtype=np.int64) for j in range(3)], 1) + 0.5 * counts
    n = np.zeros((len(starts), 3))
    for j in range(3):  # (int8 views: a reduceat of bool to int64 casts element by element, 3x slower)
        on = (faces[:, 3] == j).view(np.int8)
        total[:, j] += 0.5 * np.add.reduceat(on, starts, dtype=np.int64)
        n[:, j] = np.add.reduceat(sign * on, starts, dtype=np.int64)
    centroids = np.asarray(origin, float) + voxel_size * total / counts
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return centroids, np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def region_graph(labels: np.ndarray, portals, roots_labels: np.ndarray, opening: np.ndarray,
                 voxel_size: float = 1.0, *, root_opening=None) -> tuple:
    """The region adjacency graph: one :class:`Region` per label, in label order.

    ``root_opening``, if known, is the (m + 1,) int64 root opening of each label 1..m, m the
    largest label (index 0 unused): the regions' roots are then not looked up in the grid.
    """
    lab = labels.reshape(-1)
    if root_opening is not None:
        root_open = np.asarray(root_opening, np.int64)
        counts = bincount(lab, len(root_open))
    else:
        m = int(lab.max()) if lab.size else 0
        counts = bincount(lab, m + 1)
        root_open = np.zeros(m + 1, np.int64)
        max_on_roots(root_open, roots_labels, lab, opening)  # merged regions: the largest root opening
    return _graph(counts, root_open, portals, voxel_size)


def merged_regions(regions, mapping: np.ndarray, portals, voxel_size: float = 1.0) -> tuple:
    """The region graph of ``mapping[labels]`` from the graph of ``labels``, without a grid pass.

    Parameters
    ----------
    regions : tuple of :class:`Region`, ``region_graph(labels, ...)``.
    mapping : (n + 1,) int array, label -> merged label (0 -> 0), as :func:`core.cut_hierarchy`.
    portals : tuple of :class:`Portal` of the merged labels (:func:`merged_portals`).
    voxel_size : as in :func:`region_graph`.

    Returns
    -------
    tuple of :class:`Region`, equal to ``region_graph(mapping[labels], portals, roots_labels,
    opening, voxel_size)``: a merged region's volume is the sum of its parts' and its root
    opening the largest of theirs.

    Examples
    --------
    >>> import numpy as np
    >>> lab = np.array([[[1, 2, 3, 0, 3]]])
    >>> leaf = region_graph(lab, extract_portals(lab), lab, lab)
    >>> [(g.label, g.voxel_count, g.root_opening) for g in merged_regions(leaf, np.array([0, 1, 1, 2]), ())]
    [(1, 2, 2), (2, 2, 3)]
    """
    mapping = np.asarray(mapping)
    sizes = np.array([0] + [g.voxel_count for g in regions], np.int64)
    present = np.flatnonzero(sizes)  # labels the grid holds (its largest merged label ends the graph)
    m = int(mapping[present].max()) if present.size else 0
    counts = np.zeros(m + 1, np.int64)
    np.add.at(counts, mapping[present], sizes[present])
    root_open = np.zeros(m + 1, np.int64)
    tops = np.array([0] + [g.root_opening for g in regions], np.int64)
    np.maximum.at(root_open, mapping[present], tops[present])
    return _graph(counts, root_open, portals, voxel_size)


def _graph(counts, root_open, portals, voxel_size) -> tuple:
    m = len(counts) - 1
    neigh = {i: {} for i in range(1, m + 1)}
    for p in portals:
        a, b = p.regions
        neigh[a][b] = p.area
        neigh[b][a] = p.area
    return tuple(Region(label=i, voxel_count=int(counts[i]), root_opening=int(root_open[i]),
                        neighbours=dict(sorted(neigh[i].items())), world_volume=float(counts[i]) * voxel_size ** 3)
                 for i in range(1, m + 1))
