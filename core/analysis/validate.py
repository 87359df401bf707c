"""Input checks shared by the core stages: done once, where the input is first seen."""

from __future__ import annotations

import numpy as np

BORDERS = ("empty", "solid")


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


def check_border(border: str) -> str:
    if border not in BORDERS:
        raise ValueError(f"border must be one of {BORDERS}; got {border!r}")
    return border


def distance_dtype(shape) -> np.dtype:
    """Smallest unsigned dtype that holds any distance on this grid plus headroom for +1."""
    top = max(shape) + 2
    for dt in (np.uint8, np.uint16, np.uint32):
        if top <= np.iinfo(dt).max:
            return np.dtype(dt)
    raise ValueError(f"grid of shape {shape} is too large")
