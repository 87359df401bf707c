"""Whole-grid reductions done by chunks of voxels, so that no temporary the size of the grid
(an int64 index array, a cast copy) is made."""

from __future__ import annotations

import numpy as np

CHUNK = 1 << 20  # voxels per chunk: temporaries of a few MB


def max_on_roots(out: np.ndarray, roots_labels: np.ndarray, keys: np.ndarray, values: np.ndarray) -> None:
    """``out[k] = max(out[k], values[x])`` over the voxels x with ``keys[x] == k`` where
    ``roots_labels`` is not 0 (the largest root opening of each, possibly merged, region)."""
    rl, k, v = roots_labels.reshape(-1), keys.reshape(-1), values.reshape(-1)
    for lo in range(0, rl.size, CHUNK):
        sel = np.flatnonzero(rl[lo:lo + CHUNK])
        if sel.size:
            np.maximum.at(out, k[lo:lo + CHUNK][sel], v[lo:lo + CHUNK][sel])


def bincount(labels: np.ndarray, length: int) -> np.ndarray:
    """``np.bincount(labels.ravel(), minlength=length)`` without its int64 copy of the grid."""
    lab = labels.reshape(-1)
    counts = np.zeros(length, np.int64)
    step = CHUNK >> 2
    for lo in range(0, lab.size, step):
        part = lab[lo:lo + step]
        # Labels come in long runs along a row (a region, or a wall): count the runs, 3x faster
        # than voxel by voxel, whose increments of one counter wait on each other.
        starts = np.flatnonzero(part[1:] != part[:-1]) + 1
        if starts.size > part.size >> 3:
            counts += np.bincount(part, minlength=length)
            continue
        starts = np.concatenate([[0], starts])
        runs = np.diff(starts, append=part.size)  # exact in float64: at most ``step``
        counts += np.bincount(part[starts], weights=runs, minlength=length).astype(np.int64)
    return counts


def lookup(table: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """``table[keys]`` for a grid of integer ``keys`` that all index ``table``, without the
    int64 copy of ``keys`` that fancy indexing makes (and twice as fast)."""
    k = keys.reshape(-1)
    out = np.empty(k.size, table.dtype)
    step = CHUNK >> 4
    for lo in range(0, k.size, step):  # mode="clip": "raise" would buffer ``out``
        np.take(table, k[lo:lo + step], out=out[lo:lo + step], mode="clip")
    return out.reshape(keys.shape)
