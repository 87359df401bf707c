"""Ω∞, the opening map (paper Definition 4), and an opening forest Ωf (Definition 7)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_POS_BITS = 16  # a key is (radius << 16) | position along the swept axis
_POS_MASK = (1 << _POS_BITS) - 1


@dataclass(frozen=True)
class OpeningForest:
    """The opening map and the opening forest of a distance map.

    Attributes
    ----------
    opening : (nx, ny, nz) unsigned integer array, voxels
        Ω∞(x): the radius of the largest maximal ball containing x; 0 on S.
    forest : (nx, ny, nz) int64 array
        Flat C-order index of the parent Ωf(x). ``forest[x] == x`` for roots
        (Ω∞(x) = D∞(x)) and for scene voxels.
    """

    opening: np.ndarray
    forest: np.ndarray


def opening_forest(distance: np.ndarray) -> OpeningForest:
    """Opening map and opening forest of a chessboard distance map.

    Parameters
    ----------
    distance : (nx, ny, nz) unsigned integer array
        D∞ as returned by :func:`core.chessboard_distance` (0 on S).

    Returns
    -------
    OpeningForest
        ``opening`` (Definition 4) and ``forest`` (Definition 7).

    Notes
    -----
    The maximal ball of ``y`` is the cube ``B(y) = {x : d∞(x, y) < D(y)}`` and
    ``Ω(x) = max {D(y) : x ∈ B(y)}``. A cube is a product of intervals, so the maximum
    separates into three 1-D passes, as in the paper's Algorithm 1: after the pass along
    one axis every voxel holds the largest ball that covers it along that axis; a larger
    ball covers at least as far along the remaining axes, so keeping only the largest
    loses nothing.

    Each 1-D pass solves ``out[i] = max {r[j] : |i - j| < r[j]}``. The paper's Algorithm 2
    does this with a per-line deque; here the same maximum is found with plane sweeps of
    constant state, which vectorise over all lines at once. They rely on one property,
    proved in the README and checked by the tests: the input of every pass is
    1-Lipschitz along the swept axis (D is, and so is the result of a pass along the
    other axes). Then ball ends ``j + r[j]`` never decrease along a line, the balls
    alive at ``i`` are a contiguous run ``[lo(i), i]``, and the line splits into blocks,
    each starting where the previous block's first ball ends. Inside a block a running
    maximum is exact; the balls of the previous block that are still alive are added by
    one scatter (each lands where it dies) and a backward running maximum.

    The forest is fixed by the definition alone, independent of the scan order: the
    parent of a non-root ``x`` is, among the centres of maximal balls of radius Ω(x)
    that contain ``x``, the one with the largest flat index. Each pass carries
    ``(radius, position)`` keys, so the maximum key selects that centre; the centres are
    then recovered through the three passes.

    Examples
    --------
    >>> import numpy as np
    >>> from core.distance import chessboard_distance
    >>> s = np.ones((7, 3, 1), bool); s[1:6, 1, 0] = False
    >>> s[3, 0, 0] = False  # a side niche of width 1
    >>> of = opening_forest(chessboard_distance(s))
    >>> of.opening[:, :, 0].T
    array([[0, 0, 0, 1, 0, 0, 0],
           [0, 1, 1, 1, 1, 1, 0],
           [0, 0, 0, 0, 0, 0, 0]], dtype=uint8)
    """
    dist = np.asarray(distance)
    if dist.ndim != 3:
        raise ValueError(f"distance must be 3-D; got shape {dist.shape}")
    if max(dist.shape) > _POS_MASK:
        raise ValueError(f"grid axis longer than {_POS_MASK} voxels: {dist.shape}")
    rad = dist
    src = {}
    for axis in (2, 1, 0):
        rad_t, src_t = _dilate_axis(rad, axis)
        rad = np.moveaxis(rad_t, 0, axis)
        src[axis] = np.moveaxis(src_t, 0, axis)
    opening = np.ascontiguousarray(rad).astype(dist.dtype, copy=False)
    forest = _centres(src, opening, dist)
    return OpeningForest(opening=opening, forest=forest)


def _dilate_axis(rad: np.ndarray, axis: int):
    """One separable pass: the largest ball covering each voxel along ``axis``.

    Returns the new radii and, for each voxel, the position along ``axis`` of the voxel
    that holds the winning ball, both with ``axis`` moved first.
    """
    r = np.ascontiguousarray(np.moveaxis(rad, axis, 0), dtype=np.int32)
    n = r.shape[0]
    r2 = r.reshape(n, -1)
    keys = (r2.astype(np.uint32) << _POS_BITS) | np.arange(n, dtype=np.uint32)[:, None]
    fwd = _half_pass(keys, r2)
    bwd = _half_pass(keys[::-1], r2[::-1])[::-1]
    np.maximum(fwd, bwd, out=fwd)
    shape = r.shape
    out_r = (fwd >> _POS_BITS).astype(np.uint16).reshape(shape)
    out_src = (fwd & _POS_MASK).astype(np.uint16).reshape(shape)
    return out_r, out_src


def _half_pass(keys: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``out[i] = max {keys[j] : j <= i < j + r[j]}`` along axis 0 of (n, P) arrays.

    ``r`` must be 1-Lipschitz along axis 0. Returns a new C-ordered (n, P) array in the
    order of the input views (which may run backwards).
    """
    n, p = keys.shape
    best = np.empty((n, p), np.uint32)
    block_start = np.empty((n, p), bool)
    outlives = np.empty((n, p), bool)
    block_end = np.zeros(p, np.int32)  # where the ball that opened the current block ends
    end_prev = np.full(p, -1, np.int32)
    run = np.zeros(p, np.uint32)
    end = np.empty(p, np.int32)
    nxt = np.empty(p, np.int32)
    tmp = np.empty(p, bool)
    for k in range(n):
        rk = r[k]
        np.add(rk, k, out=end)
        new = block_start[k]
        np.less_equal(block_end, k, out=new)
        np.maximum(end, k + 1, out=nxt)
        np.copyto(block_end, nxt, where=new)
        np.maximum(run, keys[k], out=run)
        np.copyto(run, keys[k], where=new)
        best[k] = run
        # A ball outlives its block when it ends after the next block starts; of a run of
        # balls with the same end only the first (the largest) matters.
        o = outlives[k]
        np.greater(end, block_end, out=o)
        np.not_equal(end, end_prev, out=tmp)
        o &= tmp
        end_prev, end = end, end_prev
    # Each outliving ball is dropped where it dies, inside the next block.
    kk, pp = np.nonzero(outlives)
    dies = kk + r[kk, pp] - 1
    late = np.zeros((n, p), np.uint32)
    inside = dies < n  # distinct ends give distinct places
    late[dies[inside], pp[inside]] = keys[kk[inside], pp[inside]]
    off = ~inside  # balls that run off the end of the line: the last voxel is where they die
    if off.any():
        np.maximum.at(late, (np.full(int(off.sum()), n - 1), pp[off]), keys[kk[off], pp[off]])
    # Backward running maximum of the late balls, restarting at each block start.
    run[...] = 0
    for k in range(n - 1, -1, -1):
        np.maximum(run, late[k], out=run)
        np.maximum(best[k], run, out=best[k])
        if k:
            run[block_start[k]] = 0
    return best


def _centres(src: dict, opening: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Compose the per-pass source positions into the flat index of each voxel's parent."""
    n0, n1, n2 = opening.shape
    i1 = np.arange(n1).reshape(1, n1, 1)
    i2 = np.arange(n2).reshape(1, 1, n2)
    c0 = src[0].astype(np.intp)
    c1 = src[1][c0, i1, i2].astype(np.intp)
    c2 = src[2][c0, c1, i2].astype(np.intp)
    forest = (c0 * n1 + c1) * n2 + c2
    forest = forest.astype(np.int64, copy=False)
    own = np.arange(opening.size, dtype=np.int64).reshape(opening.shape)
    root = opening == dist  # includes S, where both are 0
    forest[root] = own[root]
    return forest
