"""The voxel grid and its frame in the world: the one grid type of the product."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np


@dataclass(frozen=True)
class VoxelGrid:
    """A voxelized scene.

    Attributes
    ----------
    solid : (nx, ny, nz) bool ndarray
        True = scene voxel (S), False = empty space (E). Indexed ``[x, y, z]`` like the world.
    origin : (3,) float64
        World position (metres, or the scene's units) of the *min corner* of voxel (0, 0, 0).
    voxel_size : float
        Edge length of the cubic voxels, world units.
    skipped_triangles : int
        Triangles left out by the triangle policy (:func:`core.voxels.mesh.clean_mesh`): zero
        area, or a NaN / infinite corner; ``non_finite_triangles`` of them for the latter.
    non_finite_triangles : int
    filled_voxels : int
        Voxels made scene by the solid fill (0 unless ``fill=True``).
    unreachable_voxels : int
        Empty voxels made scene by :func:`core.keep_reachable` or
        :func:`core.voxels.reachable.keep_space` (0 unless one was applied): the sealed air.
    sealed_spaces : int
        The 6-connected empty spaces :func:`core.voxels.reachable.keep_space` made scene.

    Notes
    -----
    Voxel ``(i, j, k)`` is the half-open cube ``origin + voxel_size * ([i, i+1) x [j, j+1) x
    [k, k+1))``; its centre is ``origin + voxel_size * (ijk + 0.5)``. A bare boolean array
    analysed with :func:`core.analyze` gets the unit frame (origin 0, voxel size 1).
    """

    solid: np.ndarray = field(repr=False)
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    voxel_size: float = 1.0
    skipped_triangles: int = 0
    non_finite_triangles: int = 0
    filled_voxels: int = 0
    unreachable_voxels: int = 0
    sealed_spaces: int = 0

    def __post_init__(self):
        object.__setattr__(self, "origin", np.asarray(self.origin, np.float64).reshape(3))
        object.__setattr__(self, "voxel_size", float(self.voxel_size))

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(int(n) for n in self.solid.shape)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) world min and max corners of the whole grid."""
        return np.stack([self.origin, self.origin + self.voxel_size * np.asarray(self.shape)])

    def to_world(self, ijk) -> np.ndarray:
        """World position of voxel *centres*: ``origin + voxel_size * (ijk + 0.5)``.

        ``ijk`` may be fractional (continuous voxel coordinates); shape (..., 3).
        """
        return self.origin + self.voxel_size * (np.asarray(ijk, dtype=np.float64) + 0.5)

    def to_voxel(self, xyz) -> np.ndarray:
        """Index (int64, shape (..., 3)) of the voxel whose half-open cube holds each point:
        ``floor((xyz - origin) / voxel_size)``. Not clipped: points outside the grid give
        indices outside ``0..shape-1``. ``to_voxel(to_world(ijk)) == ijk`` for integer ``ijk``.
        """
        return np.floor((np.asarray(xyz, dtype=np.float64) - self.origin) / self.voxel_size).astype(np.int64)

    def contains(self, ijk) -> np.ndarray:
        """Bool (...,): which voxel indices lie inside the grid."""
        ijk = np.asarray(ijk)
        return ((ijk >= 0) & (ijk < np.asarray(self.shape))).all(axis=-1)

    def voxel_of(self, point) -> tuple[int, int, int]:
        """The voxel holding one world point, or a clear ValueError if the point is not a
        finite point inside the grid."""
        p = np.asarray(point, np.float64).reshape(-1)
        if p.shape != (3,) or not np.isfinite(p).all():
            raise ValueError(f"a point must be three finite world coordinates; got {point!r}")
        ijk = self.to_voxel(p)
        if not self.contains(ijk):
            lo, hi = self.bounds
            raise ValueError(f"point {p.tolist()} is outside the voxel grid (world box {lo.tolist()} - "
                             f"{hi.tolist()})")
        return tuple(int(i) for i in ijk)

    def with_solid(self, solid, **counts) -> "VoxelGrid":
        """The same frame with another occupancy (and updated counts)."""
        return replace(self, solid=solid, **counts)


def border_values(array: np.ndarray) -> np.ndarray:
    """Sorted distinct non-zero values on the six faces of a 3-D array (the labels of the
    regions or components that touch the grid's border)."""
    faces = [np.take(array, i, axis=a).ravel() for a in range(3) for i in (0, -1)]
    return np.setdiff1d(np.unique(np.concatenate(faces)), [0])


def as_solid(solid) -> np.ndarray:
    """Return ``solid`` as a C-contiguous 3-D boolean array, or raise a clear error.

    Accepts booleans, or integers / floats that hold only 0 and 1. A non-contiguous
    view is copied. Zero-size axes, other ranks, NaNs and other values are refused.
    """
    arr = np.asarray(solid)
    if arr.ndim != 3:
        raise ValueError(f"the voxel grid must be 3-D (x, y, z); got {arr.ndim}-D of shape {arr.shape}")
    if min(arr.shape) == 0:
        raise ValueError(f"the voxel grid has an empty axis: shape {arr.shape}; every axis needs at least one voxel")
    if arr.dtype != np.bool_:
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"the voxel grid must be boolean (True = scene voxel); got dtype {arr.dtype}")
        if arr.dtype.kind == "f" and not np.isfinite(arr).all():
            raise ValueError("the voxel grid holds NaN or infinite values; it must be boolean (True = scene voxel)")
        bad = (arr != 0) & (arr != 1)
        if bad.any():
            raise ValueError(
                f"the voxel grid must be boolean; dtype {arr.dtype} holds values other than 0 and 1 "
                f"(for example {arr[bad].flat[0]!r})"
            )
        arr = arr != 0
    return np.ascontiguousarray(arr)


def face_voxels(shape, faces):
    """Flat C-order indices of the two voxels on each side of each face row (i, j, k, axis)."""
    strides = np.array([shape[1] * shape[2], shape[2], 1], np.int64)
    lo = faces[:, 0].astype(np.int64)  # column by column: an integer matmul is 2x slower
    lo *= strides[0]
    lo += faces[:, 1].astype(np.int64) * strides[1]
    lo += faces[:, 2]
    return lo, lo + strides[faces[:, 3]]
