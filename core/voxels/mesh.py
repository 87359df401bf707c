"""The one triangle policy: what a mesh must be, and which triangles are skipped (and counted).

Done once, where a mesh is first seen (the voxelizer and the ray scene both call
:func:`clean_mesh`); the errors speak of meshes, vertices and faces, the words a Blender user
knows. Refused: arrays of the wrong shape or type, no triangles, vertex indices out of range
(the face list does not match the vertex list: a bug, not data). Skipped and counted: triangles
with a NaN or infinite corner, and triangles of (numerically) zero area; they cover nothing.
Nothing is dropped silently: :class:`Mesh` says how many of each.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# A triangle whose area is below this fraction of its longest edge squared is a sliver
# with (numerically) collinear corners: it covers nothing, so it is skipped and counted.
DEGENERATE_RELATIVE_AREA = 1e-12


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh after the triangle policy.

    Attributes
    ----------
    vertices : (n, 3) float64, world units (all of the caller's vertices, unchanged).
    triangles : (k, 3) int64, the triangles kept.
    kept : (k,) int64, index of each kept triangle in the caller's list.
    non_finite : int, triangles skipped because a corner is NaN or infinite.
    degenerate : int, triangles skipped because their area is (numerically) zero.
    """

    vertices: np.ndarray = field(repr=False)
    triangles: np.ndarray = field(repr=False)
    kept: np.ndarray = field(repr=False)
    non_finite: int = 0
    degenerate: int = 0

    @property
    def skipped(self) -> int:
        """Triangles left out, for either reason."""
        return self.non_finite + self.degenerate

    def skipped_message(self) -> str:
        """'' when nothing was skipped, else a sentence for the user (report, panel, JSON)."""
        parts = []
        if self.non_finite:
            parts.append(f"{self.non_finite} with NaN or infinite vertex positions")
        if self.degenerate:
            parts.append(f"{self.degenerate} of zero area")
        return f"skipped {self.skipped} triangle(s): " + ", ".join(parts) if parts else ""


def _arrays(vertices, triangles) -> tuple[np.ndarray, np.ndarray]:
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
    return v, t


def clean_mesh(vertices, triangles) -> Mesh:
    """Apply the triangle policy: refuse what is not a mesh, skip and count what covers nothing.

    Raises
    ------
    ValueError
        Wrong shapes or types, no triangles, indices out of range, or no triangle left.

    Examples
    --------
    >>> m = clean_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [float("nan"), 0, 0]],
    ...                [[0, 1, 2], [0, 1, 3], [0, 1, 4]])
    >>> m.triangles.tolist(), m.degenerate, m.non_finite
    ([[0, 1, 2]], 1, 1)
    >>> m.skipped_message()
    'skipped 2 triangle(s): 1 with NaN or infinite vertex positions, 1 of zero area'
    """
    v, t = _arrays(vertices, triangles)
    keep = np.ones(len(t), bool)
    non_finite = 0
    if not np.isfinite(v).all():
        keep = np.isfinite(v).all(axis=1)[t].all(axis=1)
        non_finite = int((~keep).sum())
        if not keep.any():
            raise ValueError(f"all {len(t)} triangles use NaN or infinite vertex positions: there is no "
                             "surface to use; fix or delete them (in Blender: Mesh > Clean Up)")
    flat = np.zeros(len(t), bool)
    flat[keep] = degenerate(v, t[keep])
    if flat.sum() == keep.sum():
        raise ValueError(f"all {int(keep.sum())} usable triangles of the mesh have zero area (their corners "
                         "are on one line or one point): there is no surface to voxelize or to hit")
    keep &= ~flat
    kept = np.flatnonzero(keep)
    return Mesh(vertices=v, triangles=t[kept], kept=kept, non_finite=non_finite, degenerate=int(flat.sum()))


def corner_columns(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Triangle corners as a C-contiguous (3 coordinates, 3 corners, m) array: every
    ``[coordinate, corner]`` column is contiguous, which keeps per-triangle arithmetic fast."""
    return np.take(np.ascontiguousarray(vertices.T), np.ascontiguousarray(triangles.T), axis=1)


def degenerate(vertices: np.ndarray, triangles: np.ndarray, corners=None) -> np.ndarray:
    """Bool (m,): triangles with (numerically) zero area, which cover nothing."""
    c = corner_columns(vertices, triangles) if corners is None else corners
    corner = c.transpose(1, 0, 2)  # [corner, coordinate, triangle]; columns stay contiguous
    e1, e2, e3 = corner[1] - corner[0], corner[2] - corner[0], corner[2] - corner[1]
    # Scale each triangle to unit size first: the test compares fourth powers of lengths, which
    # overflow for coordinates near 1e77 (and underflow near 1e-77) although the triangle is fine.
    scale = np.maximum(np.abs(e1).max(0), np.abs(e2).max(0))
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(scale > 0, 1.0 / scale, 0.0)
    e1, e2, e3 = e1 * inv, e2 * inv, e3 * inv
    area2 = np.zeros(e1.shape[1])  # |e1 x e2|^2, (twice the area)^2
    for i, j in ((1, 2), (2, 0), (0, 1)):
        area2 += (e1[i] * e2[j] - e1[j] * e2[i]) ** 2
    longest2 = np.maximum(np.maximum((e1 * e1).sum(0), (e2 * e2).sum(0)), (e3 * e3).sum(0))
    return ~(area2 > (DEGENERATE_RELATIVE_AREA * longest2) ** 2)
