"""Opening portals (Definitions 10-12) and the region adjacency graph."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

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
    """

    regions: tuple
    faces: np.ndarray = field(repr=False)
    area: float
    passage_radius: int = 0

    @property
    def face_count(self) -> int:
        return int(self.faces.shape[0])


@dataclass(frozen=True)
class Region:
    """One opening-forest region as a node of the region adjacency graph.

    Attributes
    ----------
    label : int, 1..m.
    voxel_count : int; volume in voxel units (multiply by voxel_size**3 for world units).
    root_opening : int, Ω of the region's root (radius in voxels).
    neighbours : dict {label: shared portal area in voxel-face units}.
    """

    label: int
    voxel_count: int
    root_opening: int
    neighbours: dict

    @property
    def volume(self) -> float:
        return float(self.voxel_count)


def extract_portals(labels: np.ndarray, opening: np.ndarray | None = None) -> tuple:
    """All opening portals of a labeling, sorted by region pair.

    Parameters
    ----------
    labels : (nx, ny, nz) integer array, 0 on S, region labels on E.
    opening : optional (nx, ny, nz) array, Ω∞; when given, each portal's ``passage_radius``
        is filled in.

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
    rows, keys = [], []
    top = int(lab.max()) + 1 if lab.size else 1
    for axis in range(3):
        if lab.shape[axis] < 2:
            continue
        lo = lab[tuple(slice(None, -1) if a == axis else slice(None) for a in range(3))]
        hi = lab[tuple(slice(1, None) if a == axis else slice(None) for a in range(3))]
        m = lo != hi  # region boundaries and scene surfaces; keep the former
        flat = np.flatnonzero(m)
        a = lo[m].astype(np.int64)
        b = hi[m].astype(np.int64)
        keep = (a > 0) & (b > 0)
        flat, a, b = flat[keep], a[keep], b[keep]
        if not flat.size:
            continue
        ijk = np.stack(np.unravel_index(flat, m.shape), 1)
        keys.append(np.minimum(a, b) * top + np.maximum(a, b))
        rows.append(np.column_stack([ijk, np.full(len(ijk), axis)]).astype(np.int32))
    if not rows:
        return ()
    key = np.concatenate(keys)
    faces = np.concatenate(rows)
    order = np.argsort(key, kind="stable")
    key, faces = key[order], faces[order]
    cut = np.flatnonzero(np.diff(key)) + 1
    out = []
    if opening is not None:
        lo, hi = _face_voxels(lab.shape, faces)
        om = np.asarray(opening).reshape(-1)
        both = np.minimum(om[lo], om[hi]).astype(np.int64)
        radii = np.maximum.reduceat(both, np.concatenate([[0], cut])).tolist()
    else:
        radii = [0] * (len(cut) + 1)
    for k, f, rad in zip(np.split(key, cut), np.split(faces, cut), radii):
        a, b = divmod(int(k[0]), top)
        out.append(Portal(regions=(a, b), faces=f, area=float(len(f)), passage_radius=int(rad)))
    return tuple(out)


def region_graph(labels: np.ndarray, portals, roots_labels: np.ndarray, opening: np.ndarray) -> tuple:
    """The region adjacency graph: one :class:`Region` per label, in label order."""
    lab = labels.reshape(-1)
    m = int(lab.max()) if lab.size else 0
    counts = np.bincount(lab, minlength=m + 1)
    root_open = np.zeros(m + 1, np.int64)
    sel = roots_labels.reshape(-1) > 0
    np.maximum.at(root_open, lab[sel], opening.reshape(-1)[sel])  # merged regions: the largest
    neigh = {i: {} for i in range(1, m + 1)}
    for p in portals:
        a, b = p.regions
        neigh[a][b] = p.area
        neigh[b][a] = p.area
    return tuple(Region(label=i, voxel_count=int(counts[i]), root_opening=int(root_open[i]),
                        neighbours=dict(sorted(neigh[i].items()))) for i in range(1, m + 1))
