"""Opening portals (Definitions 10-12) and the region adjacency graph."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .chunked import bincount, max_on_roots
from .hierarchy import _face_voxels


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
    rows, keys, signs = [], [], []
    top = int(lab.max()) + 1 if lab.size else 1
    for axis in range(3):
        if lab.shape[axis] < 2:
            continue
        lo = lab[tuple(slice(None, -1) if a == axis else slice(None) for a in range(3))]
        hi = lab[tuple(slice(1, None) if a == axis else slice(None) for a in range(3))]
        # region boundaries, not scene surfaces: filtered before any index array is made
        m = lo != hi
        m &= lo > 0
        m &= hi > 0
        flat = np.flatnonzero(m)
        a = lo[m].astype(np.int64)
        b = hi[m].astype(np.int64)
        if not flat.size:
            continue
        ijk = np.stack(np.unravel_index(flat, m.shape), 1)
        keys.append(np.minimum(a, b) * top + np.maximum(a, b))
        signs.append(np.where(a < b, 1, -1).astype(np.int8))  # +axis runs from regions[0] to [1]
        rows.append(np.column_stack([ijk, np.full(len(ijk), axis)]).astype(np.int32))
    if not rows:
        return ()
    key = np.concatenate(keys)
    faces = np.concatenate(rows)
    order = np.argsort(key, kind="stable")
    key, faces, sign = key[order], faces[order], np.concatenate(signs)[order]
    cut = np.flatnonzero(np.diff(key)) + 1
    centroids, normals = _frames(faces, sign, np.concatenate([[0], cut]), origin, voxel_size)
    out = []
    if opening is not None:
        lo, hi = _face_voxels(lab.shape, faces)
        om = np.asarray(opening).reshape(-1)
        both = np.minimum(om[lo], om[hi]).astype(np.int64)
        radii = np.maximum.reduceat(both, np.concatenate([[0], cut])).tolist()
    else:
        radii = [0] * (len(cut) + 1)
    for k, f, rad, c, n in zip(np.split(key, cut), np.split(faces, cut), radii, centroids, normals):
        a, b = divmod(int(k[0]), top)
        out.append(Portal(regions=(a, b), faces=f, area=float(len(f)), passage_radius=int(rad), centroid=c,
                          normal=n))
    return tuple(out)


def _frames(faces, sign, starts, origin, voxel_size):
    """World centroid and unit mean normal (from regions[0] to regions[1]) of each portal."""
    centre = faces[:, :3] + 0.5
    centre[np.arange(len(faces)), faces[:, 3]] += 0.5  # the face lies between ijk and ijk + e_axis
    counts = np.diff(np.r_[starts, len(faces)])[:, None]
    centroids = np.asarray(origin, float) + voxel_size * np.add.reduceat(centre, starts, axis=0) / counts
    e = np.zeros((len(faces), 3))
    e[np.arange(len(faces)), faces[:, 3]] = sign
    n = np.add.reduceat(e, starts, axis=0)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return centroids, np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def region_graph(labels: np.ndarray, portals, roots_labels: np.ndarray, opening: np.ndarray,
                 voxel_size: float = 1.0) -> tuple:
    """The region adjacency graph: one :class:`Region` per label, in label order."""
    lab = labels.reshape(-1)
    m = int(lab.max()) if lab.size else 0
    counts = bincount(lab, m + 1)
    root_open = np.zeros(m + 1, np.int64)
    max_on_roots(root_open, roots_labels, lab, opening)  # merged regions: the largest root opening
    neigh = {i: {} for i in range(1, m + 1)}
    for p in portals:
        a, b = p.regions
        neigh[a][b] = p.area
        neigh[b][a] = p.area
    return tuple(Region(label=i, voxel_count=int(counts[i]), root_opening=int(root_open[i]),
                        neighbours=dict(sorted(neigh[i].items())), world_volume=float(counts[i]) * voxel_size ** 3)
                 for i in range(1, m + 1))
