"""Triangle-mesh input checks shared by the ray engine and the voxelizer.

Done once, where a mesh is first seen; the errors speak of meshes, vertices and faces,
the words a Blender user knows.
"""

from __future__ import annotations

import numpy as np

# A triangle whose area is below this fraction of its longest edge squared is a sliver
# with (numerically) collinear corners: it covers nothing, so it is skipped and counted.
DEGENERATE_RELATIVE_AREA = 1e-12


def as_mesh(vertices, triangles) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(vertices float64 (n, 3), triangles int64 (m, 3))`` or raise a clear ValueError."""
    v = np.asarray(vertices)
    t = np.asarray(triangles)
    if v.dtype.kind not in "iuf" or v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must be an (n, 3) array of numbers (x, y, z); got shape {v.shape}, dtype {v.dtype}")
    if t.ndim != 2 or t.shape[1] != 3:
        raise ValueError(f"triangles must be an (m, 3) array of vertex indices; got shape {t.shape}")
    if t.shape[0] == 0:
        raise ValueError("the mesh has no triangles: nothing to voxelize or to hit")
    if t.dtype.kind not in "iu":
        if t.dtype.kind == "f" and np.isfinite(t).all() and (t == np.round(t)).all():
            t = t.astype(np.int64)
        else:
            raise ValueError(f"triangles must hold integer vertex indices; got dtype {t.dtype}")
    v = np.ascontiguousarray(v, dtype=np.float64)
    t = np.ascontiguousarray(t, dtype=np.int64)
    if v.shape[0] == 0:
        raise ValueError("the mesh has triangles but no vertices")
    lo, hi = int(t.min()), int(t.max())
    if lo < 0 or hi >= v.shape[0]:
        bad = int(((t < 0) | (t >= v.shape[0])).any(axis=1).sum())
        raise ValueError(
            f"{bad} triangle(s) use vertex indices outside 0..{v.shape[0] - 1} "
            f"(found {lo if lo < 0 else hi}); the face list does not match the vertex list"
        )
    if np.isfinite(v).all():
        return v, t
    finite = np.isfinite(v[np.unique(t)]).all(axis=1)  # unused bad vertices do no harm
    if not finite.all():
        raise ValueError(
            f"{int((~finite).sum())} vertex position(s) used by the triangles are NaN or infinite; "
            "fix or delete them (in Blender: Mesh > Clean Up)"
        )
    return v, t


def corner_columns(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Triangle corners as a C-contiguous (3 coordinates, 3 corners, m) array: every
    ``[coordinate, corner]`` column is contiguous, which keeps per-triangle arithmetic fast."""
    return np.take(np.ascontiguousarray(vertices.T), np.ascontiguousarray(triangles.T), axis=1)


def degenerate(vertices: np.ndarray, triangles: np.ndarray, corners=None) -> np.ndarray:
    """Bool (m,): triangles with (numerically) zero area, which cover nothing."""
    c = corner_columns(vertices, triangles) if corners is None else corners
    corner = c.transpose(1, 0, 2)  # [corner, coordinate, triangle]; columns stay contiguous
    e1, e2, e3 = corner[1] - corner[0], corner[2] - corner[0], corner[2] - corner[1]
    area2 = np.zeros(e1.shape[1])  # |e1 x e2|^2, (twice the area)^2
    for i, j in ((1, 2), (2, 0), (0, 1)):
        area2 += (e1[i] * e2[j] - e1[j] * e2[i]) ** 2
    longest2 = np.maximum(np.maximum((e1 * e1).sum(0), (e2 * e2).sum(0)), (e3 * e3).sum(0))
    return ~(area2 > (DEGENERATE_RELATIVE_AREA * longest2) ** 2)
